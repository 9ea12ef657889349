//! Everything about one pixel: the ray, the hit, and every light's vectors and terms.

use glam::{DVec3, Vec3};
use lumen_geometry::Ray;
use lumen_shading::Material;

pub mod json;

use crate::SceneView;
use crate::{trace_observed, LightEval, PixelTrace, RenderStats};

/// One light at the probed point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightProbe {
    /// The evaluation the renderer made (vectors, factors, terms, occlusion).
    pub eval: LightEval,
    /// What blocks the light, when it is occluded.
    pub occluder: Option<Occluder>,
}

/// The object that blocks a light at the probed point, and where the shadow ray meets it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Occluder {
    /// The object's index in scene order.
    pub object: u32,
    /// Where the shadow ray from `P` towards the light first meets it, in world coordinates.
    pub point: DVec3,
}

/// The probe of one pixel: what the renderer computed there, in full.
#[derive(Clone, Debug, PartialEq)]
pub struct Probe {
    /// Column and row.
    pub pixel: (u32, u32),
    /// The camera ray through the pixel's centre, in the render's coordinates (relative to
    /// the anchor, see [`crate::systems::anchor`]; [`Probe::origin`] is where it starts in the world).
    pub ray: Ray,
    /// The ray's origin in world coordinates, as the scene gives it: the camera's eye.
    pub origin: DVec3,
    /// The hit point `P` in world coordinates: the anchor plus the render's point, added in f64.
    pub point: Option<DVec3>,
    /// The hit, the normal, the five terms and the value, exactly as the render has them.
    pub trace: PixelTrace,
    /// The material at the hit.
    pub material: Option<Material>,
    /// Every light, in scene order.
    pub lights: Vec<LightProbe>,
}

/// Probes pixel `(i, j)` with the renderer's own shading routine, so that
/// `probe(..).trace.value` is the rendered pixel, bit for bit.
pub fn probe(view: &SceneView<'_>, i: u32, j: u32) -> Probe {
    let ray = view.camera.camera.pixel_ray(i, j);
    let mut evals = Vec::with_capacity(view.lights.len());
    let trace = trace_observed(view, &ray, &mut RenderStats::default(), |e| evals.push(*e));
    let lights = evals
        .into_iter()
        .map(|eval| LightProbe {
            occluder: if eval.occluded {
                find_occluder(view, &trace, &eval)
            } else {
                None
            },
            eval,
        })
        .collect();
    let origin = view.camera.anchor + ray.origin.as_dvec3();
    Probe {
        pixel: (i, j),
        origin,
        point: trace.hit.map(|h| view.camera.anchor + h.point.as_dvec3()),
        ray,
        material: trace.object.map(|o| view.materials[o as usize]),
        trace,
        lights,
    }
}

/// The nearest object on the segment towards the light (diagnostics only: the verdict
/// "occluded" itself comes from the renderer's shadow test).
fn find_occluder(view: &SceneView<'_>, trace: &PixelTrace, eval: &LightEval) -> Option<Occluder> {
    let hit = trace.hit?;
    let sample = eval.sample?;
    let dir = -sample.ld;
    // Leave the surface on the light's side by a few times the point's error bound.
    let side = if dir.dot(hit.geometric_normal) >= 0.0 {
        1.0
    } else {
        -1.0
    };
    let offset = 4.0 * hit.geometric_normal.abs().dot(hit.error) + f32::MIN_POSITIVE;
    let origin = hit.point + side * offset * hit.geometric_normal;
    let found = view.geometry.geometry.intersect(&Ray { origin, dir })?;
    (found.t < sample.distance || sample.distance.is_infinite()).then(|| Occluder {
        object: view.geometry.object_of(found.prim),
        point: view.camera.anchor + found.point.as_dvec3(),
    })
}

impl Probe {
    /// The luminance the probe found; equal to the rendered pixel.
    pub fn value(&self) -> Vec3 {
        self.trace.value
    }
}
