#![doc = include_str!("../README.md")]
//!
//! # Design
//!
//! The render side of lumen: from an ECS world to an image.
//!
//! Systems in [`systems`] flatten the world into plain render data ([`RenderGeometry`],
//! [`RenderMaterials`], [`RenderLights`], [`RenderCamera`]) when, and only when, their inputs
//! changed; [`render_frame`] then runs the per-pixel luminance pass over that data alone, never
//! touching the world; [`output`] writes the result as PNG or EXR, atomically.
#![forbid(unsafe_code)]
#![warn(missing_docs)]
// `single` and `double` compile the same kernel files, once per precision: that is the point.
#![allow(clippy::duplicate_mod)]

/// The pass's modules and what they export, declared in `single` and again in `double`: the
/// same files compiled once per precision, with `Real`, `Vec3`, the conversions and the matching
/// instantiations of `lumen-geometry` and `lumen-shading` that each module sets.
macro_rules! kernel {
    () => {
        #[path = "kernel/data.rs"]
        mod data;
        #[path = "kernel/tile.rs"]
        mod tile;
        #[path = "kernel/trace.rs"]
        mod trace;

        pub use data::{RenderCamera, RenderGeometry, SceneView};
        pub use trace::{
            render_frame, render_pass, render_rows, shade_pixel, trace, trace_observed, LightEval,
            PixelTrace,
        };
    };
}
pub(crate) use kernel;

mod anchor;
pub mod aov;
pub mod double;
mod error;
mod frame;
pub mod layer;
mod materials;
pub mod output;
pub mod overlay;
mod pass;
pub mod preview;
pub mod probe;
pub mod request;
pub mod sampling;
pub mod shard;
// Hidden: its items are re-exported at the crate root, which is the stable path; the module
// only exists to compile the shared source once in f32 (beside `double`).
#[doc(hidden)]
pub mod single;
pub mod systems;

pub use error::RenderError;
pub use frame::{Frame, RowFrame};
pub use layer::{LayerName, UnknownLayer};
pub use materials::{RenderLights, RenderMaterials};
pub use pass::{
    run_pass, run_pass_rows, set_camera_binning, set_packet_tiles, CameraBinning, Precision,
    RenderOptions, RenderStats,
};
pub use probe::{probe, LightProbe, Occluder, Probe};
pub use request::{RenderPlan, RenderRequest, RequestError};
pub use single::{
    render_frame, render_pass, render_rows, shade_pixel, trace, trace_observed, LightEval,
    PixelTrace, RenderCamera, RenderGeometry, SceneView,
};
pub use systems::{
    run, schedule, view, Progress, RebuildCounts, RenderRows, RenderSchedule, RenderSettings,
    StepTimes,
};
