//! The ECS vocabulary of a lumen scene: components on entities and world resources.
//!
//! Objects are entities with a [`Shape`] and a [`SurfaceMaterial`] (and for meshes a
//! [`Placement`]); lights are entities with one of [`DirectionalLight`], [`PointLight`] or
//! [`SpotLight`]; the camera, ambient light and background are resources. Any entity may
//! carry a [`Label`] with its name from the scene file.
//!
//! Every value is f64, as the scene file wrote it (world coordinates, colours, coefficients):
//! the render systems subtract a point near the camera in f64 before they round anything to the f32
//! of the fast path, so a scene far from the origin renders as it does at the origin. Mesh
//! vertices are the exception: they are object-space data, f32 in [`TriangleMesh`].

use std::sync::Arc;

use bevy_ecs::prelude::{Component, Resource};
use glam::{DAffine3, DQuat, DVec3, EulerRot};
use lumen_geometry::double::{Plane, Sphere, Triangle};
use lumen_geometry::TriangleMesh;
use lumen_shading::double::Material;

/// The name an entity has in the scene file (`name: "..."`), for tools and messages.
#[derive(Component, Clone, Debug, PartialEq, Eq)]
pub struct Label(pub String);

/// The geometry of a scene object.
#[derive(Component, Clone, Debug, PartialEq)]
pub enum Shape {
    /// A sphere.
    Sphere(Sphere),
    /// An infinite plane.
    Plane(Plane),
    /// A single triangle (flat normal).
    Triangle(Triangle),
    /// A triangle mesh in its own coordinates, placed by the entity's [`Placement`].
    Mesh(Arc<TriangleMesh>),
}

/// Where a mesh's own coordinates sit in the world: `translate + Rz·Ry·Rx·(scale·(origin + p))`
/// for a vertex `p` of the [`TriangleMesh`].
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// Offset added last.
    pub translate: DVec3,
    /// Rotation about the world x, y and z axes, in degrees, applied x first.
    pub rotate_degrees: DVec3,
    /// Uniform scale, applied first.
    pub scale: f64,
    /// Where the mesh's stored vertices are relative to in its file's coordinates: zero, or
    /// a point near a mesh written in large coordinates, whose vertices are then stored
    /// relative to it so that f32 keeps their shape.
    pub origin: DVec3,
}

impl Default for Placement {
    fn default() -> Self {
        Placement {
            translate: DVec3::ZERO,
            rotate_degrees: DVec3::ZERO,
            scale: 1.0,
            origin: DVec3::ZERO,
        }
    }
}

impl Placement {
    /// The affine map `p ↦ translate + Rz·Ry·Rx·(scale·(origin + p))`.
    pub fn to_affine(&self) -> DAffine3 {
        let r = self.rotate_degrees;
        // Extrinsic x-then-y-then-z about world axes is the intrinsic ZYX product Rz·Ry·Rx.
        let rotation = DQuat::from_euler(
            EulerRot::ZYX,
            r.z.to_radians(),
            r.y.to_radians(),
            r.x.to_radians(),
        );
        let placed = DAffine3::from_scale_rotation_translation(
            DVec3::splat(self.scale),
            rotation,
            self.translate,
        );
        if self.origin == DVec3::ZERO {
            placed
        } else {
            placed * DAffine3::from_translation(self.origin)
        }
    }
}

/// A general affine transform of an object, applied after its own coordinates (and after
/// a mesh's [`Placement`]): spheres become ellipsoids under a non-uniform scale, normals
/// follow by the inverse transpose. Always invertible when it comes from a checked scene.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Affine(pub DAffine3);

/// The material of an object, with the name it has in the scene file.
#[derive(Component, Clone, Debug, PartialEq)]
pub struct SurfaceMaterial {
    /// Key of the material in the scene file's `materials`.
    pub name: String,
    /// The material's parameters.
    pub material: Material,
}

/// A directional light entity.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct DirectionalLight(pub lumen_shading::double::DirectionalLight);

/// A point light entity.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct PointLight(pub lumen_shading::double::PointLight);

/// A spot light entity.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct SpotLight(pub lumen_shading::double::SpotLight);

/// The pinhole camera of the scene, as the scene file gives it.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Where the camera is.
    pub eye: DVec3,
    /// The point it looks at.
    pub look_at: DVec3,
    /// Which way is up (not parallel to the view direction).
    pub up: DVec3,
    /// Vertical field of view in degrees, in (0, 180).
    pub fov_y: f64,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
}

/// The ambient light intensity `a` (per channel).
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct Ambient(pub DVec3);

/// The colour of rays that hit nothing.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct Background(pub DVec3);
