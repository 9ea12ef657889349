//! The f32 material table and light list, which both precisions read (the f64 pass widens them).

use bevy_ecs::prelude::{Entity, Resource};
use lumen_shading::{Light, Material};

/// The material of each object, indexed like [`RenderGeometry::objects`](crate::RenderGeometry::objects).
///
/// Kept apart from the geometry so that editing a material never rebuilds the BVH.
#[derive(Resource, Default)]
pub struct RenderMaterials {
    /// One material per object.
    pub materials: Vec<Material>,
}

/// Every light of the scene, flattened, with the entity each came from.
#[derive(Resource, Default)]
pub struct RenderLights {
    /// The lights, in scene-file order (by entity index).
    pub lights: Vec<Light>,
    /// The entity of each light.
    pub entities: Vec<Entity>,
}
