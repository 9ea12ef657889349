//! Render a world built in code, without a scene file:
//! `cargo run -p lumen-render --example render_world -- out.png`.
//!
//! Spawns a camera, lights and a few objects as ECS entities and resources, runs the
//! render schedule, then moves one sphere and renders again: the geometry is rebuilt, the
//! lights and the camera are not (see the printed `RebuildCounts`).

use std::path::PathBuf;

use bevy_ecs::prelude::*;
use glam::DVec3 as Vec3;
use lumen_geometry::double::{Plane, Sphere};
use lumen_render::{Frame, RebuildCounts};
use lumen_scene::{Ambient, Background, Camera, DirectionalLight, Label, Shape, SurfaceMaterial};
use lumen_shading::double::Material;

fn material(name: &str, colour: Vec3) -> SurfaceMaterial {
    SurfaceMaterial {
        name: name.to_string(),
        material: Material {
            ambient: colour,
            diffuse: colour,
            specular: Vec3::splat(0.5),
            k_spec: 0.2,
            ..Material::default()
        },
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let output = std::env::args()
        .nth(1)
        .map_or_else(|| PathBuf::from("render_world.png"), PathBuf::from);
    let mut world = World::new();
    world.insert_resource(Camera {
        eye: Vec3::new(0.0, 2.0, 6.0),
        look_at: Vec3::new(0.0, 0.5, 0.0),
        up: Vec3::Y,
        fov_y: 40.0,
        width: 320,
        height: 200,
    });
    world.insert_resource(Ambient(Vec3::splat(0.1)));
    world.insert_resource(Background(Vec3::new(0.1, 0.1, 0.2)));
    world.spawn(DirectionalLight(lumen_shading::double::DirectionalLight {
        direction: Vec3::new(-1.0, -2.0, -1.0).normalize(),
        color: Vec3::ONE,
    }));
    world.spawn((
        Shape::Plane(Plane {
            point: Vec3::ZERO,
            normal: Vec3::Y,
        }),
        material("floor", Vec3::splat(0.7)),
    ));
    let ball = world
        .spawn((
            Shape::Sphere(Sphere {
                center: Vec3::new(-1.0, 0.5, 0.0),
                radius: 0.5,
            }),
            material("red", Vec3::new(0.8, 0.1, 0.1)),
            Label("ball".into()),
        ))
        .id();
    world.spawn((
        Shape::Sphere(Sphere {
            center: Vec3::new(1.0, 0.7, -0.5),
            radius: 0.7,
        }),
        material("blue", Vec3::new(0.1, 0.2, 0.8)),
    ));

    lumen_render::run(&mut world);
    // Move the ball and render again: the change is picked up by change detection.
    if let Some(mut shape) = world.get_mut::<Shape>(ball) {
        *shape = Shape::Sphere(Sphere {
            center: Vec3::new(-1.2, 0.5, 0.8),
            radius: 0.5,
        });
    }
    lumen_render::run(&mut world);
    let counts = *world.resource::<RebuildCounts>();
    println!("rebuilds: {counts:?}");
    let frame = world.resource::<Frame>();
    lumen_render::output::write(frame, &output)?;
    println!(
        "wrote {} ({}x{})",
        output.display(),
        frame.width,
        frame.height
    );
    Ok(())
}
