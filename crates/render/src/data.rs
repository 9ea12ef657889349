//! Flat render data: what the per-pixel pass reads instead of the world.

use bevy_ecs::prelude::{Entity, Resource};
use glam::Vec3;
use lumen_geometry::{Geometry, GeometryBuilder, PinholeCamera, PrimId};
use lumen_shading::{Light, Material};

/// The intersection data: every primitive of every object, and which object each belongs to.
#[derive(Resource)]
pub struct RenderGeometry {
    /// Primitives and their BVH.
    pub geometry: Geometry,
    /// For each primitive, the index of its object in [`RenderGeometry::objects`].
    pub prim_object: Vec<u32>,
    /// The entity of each object, in object-index order.
    pub objects: Vec<Entity>,
}

impl RenderGeometry {
    /// Geometry with no objects at all.
    pub fn empty() -> Self {
        RenderGeometry {
            geometry: GeometryBuilder::new().build(),
            prim_object: Vec::new(),
            objects: Vec::new(),
        }
    }

    /// The object index of a primitive.
    pub fn object_of(&self, prim: PrimId) -> u32 {
        self.prim_object[prim as usize]
    }
}

/// The material of each object, indexed like [`RenderGeometry::objects`].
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

/// The camera and the world-wide light and colour settings.
#[derive(Resource)]
pub struct RenderCamera {
    /// The pinhole camera rays come from.
    pub camera: PinholeCamera,
    /// The ambient light intensity `a`.
    pub ambient: Vec3,
    /// The colour of rays that hit nothing.
    pub background: Vec3,
}

/// Borrowed view of all render data: the only input of the per-pixel pass.
#[derive(Clone, Copy)]
pub struct SceneView<'a> {
    /// Intersection data.
    pub geometry: &'a RenderGeometry,
    /// Materials by object.
    pub materials: &'a [Material],
    /// Lights.
    pub lights: &'a [Light],
    /// Camera, ambient and background.
    pub camera: &'a RenderCamera,
}
