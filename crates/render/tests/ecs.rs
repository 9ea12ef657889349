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
        .ambient = glam::DVec3::new(0.0, 1.0, 0.0);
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
    world.get_mut::<PointLight>(e).unwrap().0.color = glam::DVec3::ONE;
    render(&mut world);
    let c = counts(&world);
    assert_eq!(
        (c.geometry, c.materials, c.lights, c.camera, c.frames),
        (1, 1, 2, 1, 2)
    );
    world.resource_mut::<Ambient>().0 = glam::DVec3::splat(0.5);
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

/// A primitive's object is found from the objects' first PrimIds, also across objects that
/// add no primitive at all (an empty mesh) and a degenerate one that keeps its PrimIds, with
/// few objects (binary search) and with many (a table).
#[test]
fn every_primitive_maps_to_its_own_object() {
    use glam::DVec3;
    use lumen_geometry::double::{Sphere, Triangle};
    use lumen_geometry::TriangleMesh;
    use lumen_render::RenderGeometry;
    use std::sync::Arc;
    let mut world = World::new();
    let quad = TriangleMesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
        normals: None,
        indices: vec![[0, 1, 2], [0, 2, 3]],
    };
    let shapes = [
        Shape::Sphere(Sphere::new(DVec3::ZERO, 1.0)),
        Shape::Mesh(Arc::new(TriangleMesh::default())),
        Shape::Mesh(Arc::new(quad)),
        Shape::Triangle(Triangle::new(DVec3::ZERO, DVec3::X, DVec3::X * 2.0)),
        Shape::Mesh(Arc::new(TriangleMesh::default())),
        Shape::Sphere(Sphere::new(DVec3::X * 3.0, 1.0)),
    ];
    // Worked by hand: sphere, no faces, two faces, one (degenerate) triangle, none, sphere.
    let per_object = [1, 0, 2, 1, 0, 1];
    // Six objects, and the six repeated 20 times: 120 objects.
    for repeats in [1, 20] {
        let all: Vec<Shape> = (0..repeats).flat_map(|_| shapes.clone()).collect();
        let entities: Vec<Entity> = all.iter().map(|s| world.spawn(s.clone()).id()).collect();
        let objects = entities.iter().zip(&all).map(|(e, s)| (*e, s, None, None));
        let g = RenderGeometry::extract(objects, DVec3::ZERO);
        let mut prim = 0;
        for (object, &count) in per_object.iter().cycle().take(all.len()).enumerate() {
            assert_eq!(g.prims_of(object as u32), prim..prim + count);
            for p in prim..prim + count {
                assert_eq!(g.object_of(p), object as u32, "prim {p}, {repeats} repeats");
            }
            prim += count;
        }
        assert_eq!(g.geometry.prim_count(), prim as usize);
    }
}
