//! lumen's test kit for the tests that render: scene files loaded into worlds, the render
//! schedule run on them and their render data looked into, with everything of
//! `lumen-testkit-base` (the random generator, the repository's paths) re-exported.
//!
//! Only the integration tests of lumen-render and above use it: it depends on lumen-render,
//! and an integration test (`tests/`) links the one copy of its own crate that this crate
//! links too. lumen-geometry, lumen-shading and lumen-scene, which lie below it, use
//! `lumen-testkit-base`, which depends on no lumen crate (see its documentation for why).
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod reference;

use std::path::Path;

use bevy_ecs::world::World;
use glam::Vec3;
use lumen_render::{
    Frame, Precision, RenderCamera, RenderGeometry, RenderLights, RenderMaterials, RenderOptions,
    RenderSettings, SceneView,
};

pub use lumen_testkit_base::*;

/// Loads a scene file into a world, panicking with the error if it is invalid.
pub fn world_of(path: &Path) -> World {
    match lumen_scene::load(path) {
        Ok(desc) => desc.to_world(),
        Err(e) => panic!("{e}"),
    }
}

/// Loads a scene from RON text (meshes relative to the repository's `tests` folder).
pub fn world_from_text(text: &str) -> World {
    match lumen_scene::parse(text, &root().join("tests").join("inline.ron")) {
        Ok(desc) => desc.to_world(),
        Err(e) => panic!("{e}"),
    }
}

/// Runs the render schedule on `world` and returns the frame.
pub fn render(world: &mut World) -> Frame {
    lumen_render::run(world);
    world.resource::<Frame>().clone()
}

/// Makes the next render of `world` run in `precision` (the other options at their defaults).
pub fn set_precision(world: &mut World, precision: Precision) {
    world.insert_resource(RenderSettings {
        options: RenderOptions {
            precision,
            ..Default::default()
        },
    });
}

/// Calls `f` with the render data of a world the schedule has run on.
pub fn with_view<R>(world: &World, f: impl FnOnce(&SceneView<'_>) -> R) -> R {
    let view = SceneView {
        geometry: world.resource::<RenderGeometry>(),
        materials: &world.resource::<RenderMaterials>().materials,
        lights: &world.resource::<RenderLights>().lights,
        camera: world.resource::<RenderCamera>(),
    };
    f(&view)
}

/// The pixel whose centre is nearest to the projection of world point `p`.
pub fn pixel_of(world: &World, p: Vec3) -> (u32, u32) {
    let (x, y) =
        project(world.resource::<RenderCamera>(), p).expect("point in front of the camera");
    (x.floor() as u32, y.floor() as u32)
}

/// Projects world point `p` to image coordinates with the render's camera, whose data are
/// relative to the eye.
pub fn project(camera: &RenderCamera, p: Vec3) -> Option<(f32, f32)> {
    camera
        .camera
        .project((p.as_dvec3() - camera.anchor).as_vec3())
}

/// A world point in the render's eye-relative coordinates.
pub fn relative(camera: &RenderCamera, p: glam::DVec3) -> Vec3 {
    (p - camera.anchor).as_vec3()
}

/// Asserts that two colours agree to `tol` per channel.
#[track_caller]
pub fn assert_close(got: Vec3, want: Vec3, tol: f32) {
    let err = (got - want).abs().max_element();
    assert!(err <= tol, "got {got}, want {want} (error {err} > {tol})");
}
