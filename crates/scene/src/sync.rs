//! Bringing an existing world up to date with a new [`SceneDesc`], touching only what changed.
//!
//! A render crate that watches change detection (`Changed<T>`, `Res::is_changed`) rebuilds
//! whatever it sees touched, and a mutable dereference counts as a touch even when the value
//! stays the same. [`SyncedScene::sync`] therefore compares every resource and component with
//! `PartialEq` and writes only those that differ: a material edit touches `SurfaceMaterial`
//! alone (no BVH rebuild), a light edit one light component.
//!
//! Objects and lights are numbered by entity index (the order the render data lists them
//! in, which must be the file order). bevy reuses the indices of despawned entities, in no
//! order we control, so when a group (objects or lights) changes length the whole group is
//! respawned and its new entities are handed out to the file's items in index order.

use bevy_ecs::component::Component;
use bevy_ecs::entity::Entity;
use bevy_ecs::world::World;
use lumen_shading::double::Light;

use crate::components::{
    Affine, Ambient, Background, DirectionalLight, Label, Placement, PointLight, SpotLight,
};
use crate::desc::{LightDesc, ObjectDesc, SceneDesc};

/// A scene spawned into a world, with the entities of its objects and lights in file order.
#[derive(Clone, Debug)]
pub struct SyncedScene {
    desc: SceneDesc,
    objects: Vec<Entity>,
    lights: Vec<Entity>,
}

/// What one [`SyncedScene::sync`] wrote into the world.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SyncReport {
    /// The camera, ambient or background resource was replaced.
    pub resources: bool,
    /// Objects whose components were written (all of them when the group was respawned).
    pub objects: usize,
    /// Lights whose components were written (likewise).
    pub lights: usize,
    /// The objects were despawned and spawned anew (their count changed).
    pub objects_respawned: bool,
    /// The lights were despawned and spawned anew.
    pub lights_respawned: bool,
}

impl SyncReport {
    /// Whether nothing was written.
    pub fn is_empty(&self) -> bool {
        *self == SyncReport::default()
    }
}

impl SyncedScene {
    /// Spawns `desc` into `world` as [`SceneDesc::spawn`] does, remembering its entities.
    pub fn spawn(desc: SceneDesc, world: &mut World) -> SyncedScene {
        write_resources(world, &desc, None);
        let objects = spawn_group(world, &desc.objects, |w, e, o| write_object(w, e, o, None));
        let lights = spawn_group(world, &desc.lights, |w, e, l| write_light(w, e, l, None));
        SyncedScene {
            desc,
            objects,
            lights,
        }
    }

    /// The scene the world holds now.
    pub fn desc(&self) -> &SceneDesc {
        &self.desc
    }

    /// The entity of each object, in file order.
    pub fn objects(&self) -> &[Entity] {
        &self.objects
    }

    /// The entity of each light, in file order.
    pub fn lights(&self) -> &[Entity] {
        &self.lights
    }

    /// Makes `world` hold `new`, writing only the resources and components whose values
    /// differ from the current scene's.
    pub fn sync(&mut self, world: &mut World, new: SceneDesc) -> SyncReport {
        let mut report = SyncReport {
            resources: write_resources(world, &new, Some(&self.desc)),
            ..SyncReport::default()
        };
        if new.objects.len() == self.objects.len() {
            for ((e, o), old) in self
                .objects
                .iter()
                .zip(&new.objects)
                .zip(&self.desc.objects)
            {
                report.objects += usize::from(write_object(world, *e, o, Some(old)));
            }
        } else {
            despawn(world, &self.objects);
            self.objects = spawn_group(world, &new.objects, |w, e, o| write_object(w, e, o, None));
            report.objects = new.objects.len();
            report.objects_respawned = true;
        }
        if new.lights.len() == self.lights.len() {
            for ((e, l), old) in self.lights.iter().zip(&new.lights).zip(&self.desc.lights) {
                report.lights += usize::from(write_light(world, *e, l, Some(old)));
            }
        } else {
            despawn(world, &self.lights);
            self.lights = spawn_group(world, &new.lights, |w, e, l| write_light(w, e, l, None));
            report.lights = new.lights.len();
            report.lights_respawned = true;
        }
        self.desc = new;
        report
    }
}

/// Inserts the camera, ambient and background resources that differ from `old`'s.
fn write_resources(world: &mut World, new: &SceneDesc, old: Option<&SceneDesc>) -> bool {
    let mut wrote = false;
    if old.is_none_or(|o| o.camera != new.camera) {
        world.insert_resource(new.camera);
        wrote = true;
    }
    if old.is_none_or(|o| o.ambient != new.ambient) {
        world.insert_resource(Ambient(new.ambient));
        wrote = true;
    }
    if old.is_none_or(|o| o.background != new.background) {
        world.insert_resource(Background(new.background));
        wrote = true;
    }
    wrote
}

/// Spawns one entity per item, then hands the entities to the items in index order, so
/// that index order is item order whatever indices bevy reused.
fn spawn_group<T>(
    world: &mut World,
    items: &[T],
    mut write: impl FnMut(&mut World, Entity, &T) -> bool,
) -> Vec<Entity> {
    let mut entities: Vec<Entity> = items.iter().map(|_| world.spawn_empty().id()).collect();
    entities.sort_by_key(|e| e.index_u32());
    for (e, item) in entities.iter().zip(items) {
        write(world, *e, item);
    }
    entities
}

fn despawn(world: &mut World, entities: &[Entity]) {
    for e in entities {
        world.despawn(*e);
    }
}

/// Writes the object's components that differ from `old`'s (all of them without `old`).
fn write_object(world: &mut World, e: Entity, new: &ObjectDesc, old: Option<&ObjectDesc>) -> bool {
    let mut wrote = false;
    if old.is_none_or(|o| o.shape != new.shape) {
        wrote |= put(world, e, Some(new.shape.clone()));
    }
    if old.is_none_or(|o| o.material != new.material) {
        wrote |= put(world, e, Some(new.material.clone()));
    }
    if old.is_none_or(|o| o.placement != new.placement) {
        wrote |= put::<Placement>(world, e, new.placement);
    }
    if old.is_none_or(|o| o.transform != new.transform) {
        wrote |= put::<Affine>(world, e, new.transform);
    }
    if old.is_none_or(|o| o.name != new.name) {
        wrote |= put(world, e, new.name.clone().map(Label));
    }
    wrote
}

/// Writes the light's component (and label) when they differ from `old`'s.
fn write_light(world: &mut World, e: Entity, new: &LightDesc, old: Option<&LightDesc>) -> bool {
    let mut wrote = false;
    if old.is_none_or(|o| o.light != new.light) {
        let (d, p, s) = match new.light {
            Light::Directional(l) => (Some(DirectionalLight(l)), None, None),
            Light::Point(l) => (None, Some(PointLight(l)), None),
            Light::Spot(l) => (None, None, Some(SpotLight(l))),
        };
        // Only the kind present is inserted; the others are removed if an edit changed kind.
        put(world, e, d);
        put(world, e, p);
        put(world, e, s);
        wrote = true;
    }
    if old.is_none_or(|o| o.name != new.name) {
        wrote |= put(world, e, new.name.clone().map(Label));
    }
    wrote
}

/// Inserts `value` on `e`, or removes the component when `None` (only if it is there, so
/// that no removal is reported for a component that never existed).
fn put<C: Component>(world: &mut World, e: Entity, value: Option<C>) -> bool {
    let Ok(mut entity) = world.get_entity_mut(e) else {
        return false;
    };
    match value {
        Some(v) => {
            entity.insert(v);
            true
        }
        None if entity.contains::<C>() => {
            entity.remove::<C>();
            true
        }
        None => false,
    }
}
