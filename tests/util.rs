//! Helpers shared by the integration tests.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use bevy_ecs::world::World;
use glam::Vec3;
use lumen_render::{Frame, RenderCamera, RenderGeometry, RenderLights, RenderMaterials, SceneView};

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The RON scenes shipped in `scenes/` (`scenes::every_shipped_scene_renders` checks that
/// this list is all of them).
pub const SHIPPED_RON: [&str; 6] = [
    "showcase.ron",
    "directional.ron",
    "point.ron",
    "spot.ron",
    "transmission.ron",
    "mesh.ron",
];

/// A shipped scene's path.
pub fn scene(name: &str) -> PathBuf {
    root().join("scenes").join(name)
}

/// Runs the real `lumen` binary.
pub fn lumen(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lumen"))
        .args(args)
        .output()
        .expect("the lumen binary runs")
}

/// Starts `lumen render SCENE -o OUT --watch` with `extra` arguments, stdout piped.
pub fn spawn_watch(scene: &Path, out: &Path, extra: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_lumen"))
        .args(["render", scene.to_str().unwrap(), "-o"])
        .args([out.to_str().unwrap(), "--watch"])
        .args(extra)
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("the lumen binary starts")
}

/// Runs `lumen render SCENE -o OUT` with `extra` arguments.
pub fn render_cli(scene: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    lumen(&args)
}

/// Loads a scene file into a world, panicking with the error if it is invalid.
pub fn world_of(path: &Path) -> World {
    match lumen_scene::load(path) {
        Ok(desc) => desc.to_world(),
        Err(e) => panic!("{e}"),
    }
}

/// Loads a scene from RON text (meshes relative to the tests folder).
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

/// A fresh temporary folder.
pub fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().expect("a temporary folder")
}
