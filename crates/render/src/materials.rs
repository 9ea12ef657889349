//! The material table and light list, in f64 as the scene gives them and rounded to f32 for the
//! fast path; each precision's pass reads its own.

use bevy_ecs::prelude::{Entity, Resource};
use glam::DVec3;
use lumen_shading::{double, Light, Material};

/// The material of each object, indexed like [`RenderGeometry::objects`](crate::RenderGeometry::objects).
///
/// Kept apart from the geometry so that editing a material never rebuilds the BVH.
#[derive(Resource, Default)]
pub struct RenderMaterials {
    /// One material per object, rounded to f32.
    pub materials: Vec<Material>,
    /// The same materials in f64, for the reference pass.
    pub wide: Vec<double::Material>,
}

impl RenderMaterials {
    /// The table of `materials`, in both precisions.
    pub fn new(wide: Vec<double::Material>) -> Self {
        RenderMaterials {
            materials: wide.iter().map(|&m| m.into()).collect(),
            wide,
        }
    }
}

/// Every light of the scene, flattened, with the entity each came from, in coordinates
/// relative to the point near the camera that [`crate::systems::anchor`] gives.
#[derive(Resource, Default)]
pub struct RenderLights {
    /// The lights, in scene-file order (by entity index), rounded to f32.
    pub lights: Vec<Light>,
    /// The same lights in f64, for the reference pass.
    pub wide: Vec<double::Light>,
    /// The entity of each light.
    pub entities: Vec<Entity>,
    /// The world point the positions are relative to.
    pub anchor: DVec3,
}

impl RenderLights {
    /// The lights of `found` (entity and world-space light, in order), relative to `anchor`.
    pub fn new(found: Vec<(Entity, double::Light)>, anchor: DVec3) -> Self {
        let wide: Vec<double::Light> = found.iter().map(|(_, l)| l.relative_to(anchor)).collect();
        RenderLights {
            lights: wide.iter().map(|&l| l.into()).collect(),
            wide,
            entities: found.into_iter().map(|(e, _)| e).collect(),
            anchor,
        }
    }
}
