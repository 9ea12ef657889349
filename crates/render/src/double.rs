//! The pass in f64: the reference path behind `--precision f64`.
//!
//! Not part of the stable API: it follows what lumen's reference path needs.
//!
//! The same source as the f32 items at the crate root, over `lumen_geometry::double` and
//! `lumen_shading::double`. The scene's values are f64 as the file gives them (mesh vertices,
//! object-space f32 data, are widened exactly); everything computed from them — camera rays,
//! intersections, shadows, the five terms, sample averages — is f64, relative to the camera's
//! eye like the f32 path, and the pixel is rounded to f32 only at the end. So the f32 and f64
//! images differ by the f32 path's rounding alone, which is what a reference has to measure.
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

/// An f64 scene value in this precision (the identity here).
#[inline(always)]
fn real(x: f64) -> Real {
    x
}

/// An f64 scene vector in this precision (the identity here).
#[inline(always)]
fn real3(v: glam::DVec3) -> Vec3 {
    v
}

/// An f64 affine map in this precision (the identity here).
#[inline(always)]
fn affine(m: glam::DAffine3) -> geometry::Affine {
    m
}

crate::kernel!();

use crate::error::RenderError;

/// The f64 tables, camera and colours of a world: everything of a [`SceneView`] but the
/// geometry, all relative to the anchor as the f32 data are.
pub struct Widened<'a> {
    /// Materials by object.
    pub materials: &'a [shading::Material],
    /// Lights, in scene order.
    pub lights: &'a [shading::Light],
    /// The f64 camera, ambient and background.
    pub camera: RenderCamera,
}

impl<'a> Widened<'a> {
    /// The f64 view of the world's tables; `camera` is the scene's camera and `colours` its
    /// ambient light and background.
    pub fn new(
        materials: &'a crate::RenderMaterials,
        lights: &'a crate::RenderLights,
        camera: &lumen_scene::Camera,
        colours: (
            Option<&lumen_scene::Ambient>,
            Option<&lumen_scene::Background>,
        ),
    ) -> Result<Self, RenderError> {
        let ambient = colours.0.map_or(Vec3::ZERO, |a| a.0);
        let background = colours.1.map_or(Vec3::ZERO, |b| b.0);
        Ok(Widened {
            materials: &materials.wide,
            lights: &lights.wide,
            camera: RenderCamera::of(camera, ambient, background)?,
        })
    }

    /// The view of these data over `geometry`.
    pub fn view(&'a self, geometry: &'a RenderGeometry) -> SceneView<'a> {
        SceneView {
            geometry,
            materials: self.materials,
            lights: self.lights,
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
    let colours = (world.get_resource(), world.get_resource());
    let widened = Widened::new(
        world.get_resource()?,
        world.get_resource()?,
        world.get_resource()?,
        colours,
    )
    .ok()?;
    Some(f(&widened.view(world.get_resource()?)))
}

/// For each pixel, row-major: whether the object hit and every light's occlusion are the same
/// at the pixel centre and at its four `jitter`-pixel offsets (in f64). Image comparisons
/// leave out the other pixels, whose outcome rounding may flip (edges, shadow boundaries).
pub fn stable_pixels(view: &SceneView<'_>, jitter: f64) -> Vec<bool> {
    let cam = &view.camera.camera;
    let outcome = |x: f64, y: f64| {
        let mut occluded = Vec::new();
        let ray = cam.ray_at(x, y);
        let trace = trace_observed(view, &ray, &mut crate::RenderStats::default(), |e| {
            occluded.push(e.occluded)
        });
        (trace.object, occluded)
    };
    let (w, h) = (cam.width(), cam.height());
    let offsets = [(jitter, 0.0), (-jitter, 0.0), (0.0, jitter), (0.0, -jitter)];
    let mut stable = Vec::with_capacity(w as usize * h as usize);
    for j in 0..h {
        for i in 0..w {
            let (x, y) = (f64::from(i) + 0.5, f64::from(j) + 0.5);
            let centre = outcome(x, y);
            stable.push(
                offsets
                    .iter()
                    .all(|(dx, dy)| outcome(x + dx, y + dy) == centre),
            );
        }
    }
    stable
}

impl RenderCamera {
    /// The f64 camera of the scene's camera, ambient light and background, relative to
    /// [`anchor`](crate::systems::anchor).
    pub fn of(
        c: &lumen_scene::Camera,
        ambient: Vec3,
        background: Vec3,
    ) -> Result<Self, RenderError> {
        let at = crate::anchor::anchor(c);
        let (eye, target) = (c.eye - at, c.look_at - at);
        let camera = geometry::PinholeCamera::new(eye, target, c.up, c.fov_y, c.width, c.height)
            .map_err(RenderError::CameraF64)?;
        Ok(RenderCamera {
            camera,
            ambient,
            background,
            anchor: at,
        })
    }
}
