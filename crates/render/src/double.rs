//! The pass in f64: the reference path behind `--precision f64`.
//!
//! The same source as [`crate::single`], over `lumen_geometry::double` and
//! `lumen_shading::double`. The scene's f32 values (positions, colours, coefficients, and
//! derived ones such as a spot light's cutoff cosine) are widened exactly; everything computed
//! from them — camera rays, intersections, shadows, the five terms, sample averages — is f64,
//! and the pixel is rounded to f32 only at the end. So the f32 and f64 images differ by the
//! computation's rounding alone, which is what a reference has to measure.
#![allow(clippy::useless_conversion, clippy::unnecessary_cast)]

use lumen_geometry::double as geometry;
use lumen_shading::double as shading;

/// The working float type of this instantiation.
pub type Real = f64;
/// 3-vector of [`Real`].
pub type Vec3 = glam::DVec3;

/// The image's f32 value: rounded once, at the end.
#[inline(always)]
fn to_f32(v: Vec3) -> glam::Vec3 {
    v.as_vec3()
}

/// The scene's f32 vector, widened exactly.
#[inline(always)]
fn real3(v: glam::Vec3) -> Vec3 {
    v.as_dvec3()
}

/// The scene's f32 affine map, widened exactly.
#[inline(always)]
fn affine(m: glam::Affine3A) -> geometry::Affine {
    geometry::affine(m)
}

#[path = "kernel/data.rs"]
mod data;
#[path = "kernel/trace.rs"]
mod trace;

pub use data::{RenderCamera, RenderGeometry, SceneView};
pub use trace::{
    render_frame, render_pass, shade_pixel, trace, trace_observed, LightEval, PixelTrace,
};

use crate::RenderError;

/// The f32 tables, camera and colours of a world, widened to f64: everything of a
/// [`SceneView`] but the geometry.
pub struct Widened {
    /// Materials by object.
    pub materials: Vec<shading::Material>,
    /// Lights, in scene order.
    pub lights: Vec<shading::Light>,
    /// The f64 camera, ambient and background.
    pub camera: RenderCamera,
}

impl Widened {
    /// Widens the flat f32 data (a handful of values per object and light); `camera` gives
    /// the scene's camera, `colours` the f32 [`crate::RenderCamera`] for ambient and background.
    pub fn new(
        materials: &crate::RenderMaterials,
        lights: &crate::RenderLights,
        camera: &lumen_scene::Camera,
        colours: &crate::RenderCamera,
    ) -> Result<Self, RenderError> {
        Ok(Widened {
            materials: materials.materials.iter().map(|&m| m.into()).collect(),
            lights: lights.lights.iter().map(|&l| l.into()).collect(),
            camera: RenderCamera::widen(camera, colours.ambient, colours.background)?,
        })
    }

    /// The view of these data over `geometry`.
    pub fn view<'a>(&'a self, geometry: &'a RenderGeometry) -> SceneView<'a> {
        SceneView {
            geometry,
            materials: &self.materials,
            lights: &self.lights,
            camera: &self.camera,
        }
    }
}

/// Calls `f` with the f64 view of a world whose render schedule ran with
/// [`Precision::F64`](crate::Precision::F64); `None` when the world lacks its f64 render data.
pub fn with_view<R>(
    world: &bevy_ecs::world::World,
    f: impl FnOnce(&SceneView<'_>) -> R,
) -> Option<R> {
    let widened = Widened::new(
        world.get_resource()?,
        world.get_resource()?,
        world.get_resource()?,
        world.get_resource()?,
    )
    .ok()?;
    Some(f(&widened.view(world.get_resource()?)))
}

impl RenderCamera {
    /// The f64 camera of the scene's camera, ambient light and background.
    pub fn widen(
        c: &lumen_scene::Camera,
        ambient: glam::Vec3,
        background: glam::Vec3,
    ) -> Result<Self, RenderError> {
        let camera = geometry::PinholeCamera::new(
            real3(c.eye),
            real3(c.look_at),
            real3(c.up),
            f64::from(c.fov_y),
            c.width,
            c.height,
        )
        .map_err(|e| RenderError::Camera(e.to_string()))?;
        Ok(RenderCamera {
            camera,
            ambient: real3(ambient),
            background: real3(background),
        })
    }
}
