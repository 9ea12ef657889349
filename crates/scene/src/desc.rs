//! The checked scene description and how it becomes an ECS world.

use bevy_ecs::entity::Entity;
use bevy_ecs::world::World;
use glam::DVec3;
use lumen_shading::double::{Light, Material};

use crate::components::{
    Affine, Ambient, Background, Camera, DirectionalLight, Label, Placement, PointLight, Shape,
    SpotLight, SurfaceMaterial,
};

/// A scene that passed every check: ready to render or to spawn into a [`World`].
#[derive(Clone, Debug, PartialEq)]
pub struct SceneDesc {
    /// The camera.
    pub camera: Camera,
    /// Colour of rays that hit nothing.
    pub background: DVec3,
    /// Ambient light intensity.
    pub ambient: DVec3,
    /// The materials by name, in file order.
    pub materials: Vec<(String, Material)>,
    /// The lights, in file order.
    pub lights: Vec<LightDesc>,
    /// The objects, in file order.
    pub objects: Vec<ObjectDesc>,
}

/// One checked light; direction vectors are unit length.
#[derive(Clone, Debug, PartialEq)]
pub struct LightDesc {
    /// The light's `name`, if it has one.
    pub name: Option<String>,
    /// The light.
    pub light: Light,
}

/// One checked object; plane normals are unit length, meshes are loaded.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectDesc {
    /// The object's `name`, if it has one.
    pub name: Option<String>,
    /// Its geometry.
    pub shape: Shape,
    /// For meshes, where the mesh sits in the world.
    pub placement: Option<Placement>,
    /// A general affine transform applied after everything else (`matrix:` in the file).
    pub transform: Option<Affine>,
    /// Its material.
    pub material: SurfaceMaterial,
}

impl SceneDesc {
    /// Adds the scene to `world`: the [`Camera`], [`Ambient`] and [`Background`] resources,
    /// one entity per object and one per light.
    pub fn spawn(&self, world: &mut World) {
        world.insert_resource(self.camera);
        world.insert_resource(Ambient(self.ambient));
        world.insert_resource(Background(self.background));
        for object in &self.objects {
            object.spawn(world);
        }
        for light in &self.lights {
            light.spawn(world);
        }
    }

    /// A new world holding just this scene.
    pub fn to_world(&self) -> World {
        let mut world = World::new();
        self.spawn(&mut world);
        world
    }
}

impl ObjectDesc {
    /// Spawns the object: [`Shape`], [`SurfaceMaterial`], and [`Placement`], [`Affine`]
    /// and [`Label`] when it has them.
    pub fn spawn(&self, world: &mut World) -> Entity {
        let mut entity = world.spawn((self.shape.clone(), self.material.clone()));
        if let Some(placement) = self.placement {
            entity.insert(placement);
        }
        if let Some(transform) = self.transform {
            entity.insert(transform);
        }
        if let Some(name) = &self.name {
            entity.insert(Label(name.clone()));
        }
        entity.id()
    }
}

impl LightDesc {
    /// Spawns the light: one of [`DirectionalLight`], [`PointLight`] or [`SpotLight`], and
    /// [`Label`] when it has a name.
    pub fn spawn(&self, world: &mut World) -> Entity {
        let mut entity = match self.light {
            Light::Directional(l) => world.spawn(DirectionalLight(l)),
            Light::Point(l) => world.spawn(PointLight(l)),
            Light::Spot(l) => world.spawn(SpotLight(l)),
        };
        if let Some(name) = &self.name {
            entity.insert(Label(name.clone()));
        }
        entity.id()
    }
}
