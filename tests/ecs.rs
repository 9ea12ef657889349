//! The ECS schedule rebuilds only what changed.

use bevy_ecs::prelude::*;
use glam::Vec3;
use lumen_render::{Frame, RebuildCounts};
use lumen_scene::{Ambient, Camera, PointLight, Shape, SurfaceMaterial};

use crate::util::{render, scene, world_of};

fn counts(world: &World) -> RebuildCounts {
    *world.resource::<RebuildCounts>()
}

fn first<T: Component>(world: &mut World) -> Entity {
    let mut q = world.query_filtered::<Entity, With<T>>();
    q.iter(world).next().expect("an entity with the component")
}

#[test]
fn first_run_builds_everything_once() {
    let mut world = world_of(&scene("point.ron"));
    render(&mut world);
    let c = counts(&world);
    assert_eq!(
        (c.geometry, c.materials, c.lights, c.camera, c.frames),
        (1, 1, 1, 1, 1)
    );
}

#[test]
fn running_again_without_edits_rebuilds_nothing() {
    let mut world = world_of(&scene("point.ron"));
    render(&mut world);
    let before = counts(&world);
    render(&mut world);
    render(&mut world);
    assert_eq!(counts(&world), before);
}

#[test]
fn editing_a_material_rebuilds_materials_only() {
    let mut world = world_of(&scene("point.ron"));
    let before_frame = render(&mut world);
    let e = first::<SurfaceMaterial>(&mut world);
    world
        .get_mut::<SurfaceMaterial>(e)
        .unwrap()
        .material
        .ambient = Vec3::new(0.0, 1.0, 0.0);
    let after_frame = render(&mut world);
    let c = counts(&world);
    assert_eq!(
        (c.geometry, c.materials, c.lights, c.camera, c.frames),
        (1, 2, 1, 1, 2)
    );
    assert_ne!(before_frame, after_frame);
}

#[test]
fn moving_a_sphere_rebuilds_geometry_and_materials_table() {
    let mut world = world_of(&scene("point.ron"));
    render(&mut world);
    let mut q = world.query::<(Entity, &Shape)>();
    let ball = q
        .iter(&world)
        .find(|(_, s)| matches!(s, Shape::Sphere(_)))
        .map(|(e, _)| e)
        .unwrap();
    if let Some(mut shape) = world.get_mut::<Shape>(ball) {
        if let Shape::Sphere(s) = shape.as_mut() {
            s.center.x -= 1.0;
        }
    }
    render(&mut world);
    let c = counts(&world);
    // The object table is rebuilt with the BVH, the lights and camera are untouched.
    assert_eq!((c.geometry, c.lights, c.camera, c.frames), (2, 1, 1, 2));
}

#[test]
fn editing_a_light_or_the_ambient_rebuilds_only_that() {
    let mut world = world_of(&scene("point.ron"));
    render(&mut world);
    let e = first::<PointLight>(&mut world);
    world.get_mut::<PointLight>(e).unwrap().0.color = Vec3::ONE;
    render(&mut world);
    let c = counts(&world);
    assert_eq!(
        (c.geometry, c.materials, c.lights, c.camera, c.frames),
        (1, 1, 2, 1, 2)
    );
    world.resource_mut::<Ambient>().0 = Vec3::splat(0.5);
    render(&mut world);
    let c = counts(&world);
    assert_eq!(
        (c.geometry, c.materials, c.lights, c.camera, c.frames),
        (1, 1, 2, 2, 3)
    );
}

#[test]
fn despawning_a_light_rebuilds_lights_and_darkens_the_image() {
    let mut world = world_of(&scene("point.ron"));
    let lit = render(&mut world);
    let e = first::<PointLight>(&mut world);
    world.despawn(e);
    let dark = render(&mut world);
    assert_eq!(counts(&world).lights, 2);
    assert_eq!(counts(&world).geometry, 1);
    let sum = |f: &Frame| f.pixels.iter().map(|p| p.x as f64).sum::<f64>();
    assert!(sum(&dark) < 0.5 * sum(&lit));
}

#[test]
fn resizing_the_camera_renders_a_new_size() {
    let mut world = world_of(&scene("point.ron"));
    render(&mut world);
    world.resource_mut::<Camera>().width = 17;
    let frame = render(&mut world);
    assert_eq!(frame.width, 17);
    assert_eq!(frame.pixels.len(), 17 * frame.height as usize);
    assert_eq!(counts(&world).geometry, 1);
}
