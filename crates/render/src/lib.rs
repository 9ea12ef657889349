//! The render side of lumen: from an ECS world to an image.
//!
//! Systems in [`systems`] flatten the world into plain render data ([`RenderGeometry`],
//! [`RenderMaterials`], [`RenderLights`], [`RenderCamera`]) when, and only when, their inputs
//! changed; [`render_frame`] then runs the per-pixel luminance pass over that data alone, never
//! touching the world; [`output`] writes the result as PNG or EXR, atomically.
//!
//! ```
//! use bevy_ecs::prelude::*;
//! use glam::{DVec3, Vec3};
//! use lumen_render::Frame;
//! use lumen_scene::{Ambient, Background, Camera, Shape, SurfaceMaterial};
//! use lumen_shading::double::Material;
//! use lumen_geometry::double::Sphere;
//!
//! // Scene values are f64, as a scene file gives them.
//! let mut world = World::new();
//! world.insert_resource(Camera {
//!     eye: DVec3::new(0.0, 0.0, 5.0), look_at: DVec3::ZERO, up: DVec3::Y,
//!     fov_y: 30.0, width: 9, height: 9,
//! });
//! world.insert_resource(Ambient(DVec3::ONE));
//! world.insert_resource(Background(DVec3::ZERO));
//! world.spawn((
//!     Shape::Sphere(Sphere { center: DVec3::ZERO, radius: 1.0 }),
//!     SurfaceMaterial { name: "grey".into(), material: Material { ambient: DVec3::splat(0.5), ..Default::default() } },
//! ));
//! lumen_render::run(&mut world);
//! let frame = world.resource::<Frame>();
//! assert_eq!(frame.pixel(4, 4), Vec3::splat(0.5)); // ambient 1 · response 0.5 at the centre
//! assert_eq!(frame.pixel(0, 0), Vec3::ZERO);       // the corner sees the background
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]
// `single` and `double` compile the same kernel files, once per precision: that is the point.
#![allow(clippy::duplicate_mod)]

pub mod aov;
pub mod double;
mod frame;
mod materials;
pub mod output;
pub mod overlay;
mod pass;
mod probe;
pub mod sampling;
pub mod shard;
pub mod single;
pub mod systems;

pub use frame::{Frame, RowFrame};
pub use materials::{RenderLights, RenderMaterials};
pub use pass::{run_pass, run_pass_rows, Precision, RenderOptions, RenderStats};
pub use probe::{probe, LightProbe, Probe};
pub use single::{
    render_frame, render_pass, render_rows, shade_pixel, trace, trace_observed, LightEval,
    PixelTrace, RenderCamera, RenderGeometry, SceneView,
};
pub use systems::{
    run, schedule, Progress, RebuildCounts, RenderError, RenderRows, RenderSchedule, RenderSettings,
    StepTimes,
};
