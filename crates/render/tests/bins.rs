//! Camera rays answered by screen binning give the image the tree gives, bit for bit: on the
//! shipped and hard scenes, and on random scenes and cameras (eyes inside a mesh, triangles
//! crossing the eye plane, a ground wider than the image, far from the origin), in every
//! sampling mode, both precisions, one and two threads, and for row ranges.
//!
//! The per-ray identity (same primitive, same bits of t and barycentrics) is tested in
//! lumen-geometry (`tests/screen.rs`); this checks the wiring of the render pass.

use std::sync::Mutex;

use bevy_ecs::world::World;
use lumen_render::sampling::Sampling;
use lumen_render::{
    set_camera_binning, CameraBinning, Frame, Precision, RenderOptions, RenderRows, RenderSettings,
    RowFrame,
};
use lumen_scene::format::{Object, Scene, Transform, Triple};

use lumen_tools::far::{moved, random_scene};

use crate::util::{root, SplitMix};

/// The binning mode is process-wide: the tests here switch it one at a time (every other test
/// gets the same images whichever mode is set).
static MODE: Mutex<()> = Mutex::new(());

/// The sampling modes the pass has.
const SAMPLINGS: [Sampling; 3] = [
    Sampling::Center,
    Sampling::Stratified(4),
    Sampling::Adaptive {
        max_spp: 9,
        threshold: 0.02,
    },
];

fn bits(pixels: &[glam::Vec3]) -> Vec<u32> {
    pixels
        .iter()
        .flat_map(|p| p.to_array().map(f32::to_bits))
        .collect()
}

/// The frame of `world` (or its rows `rows`) with binning `mode`.
fn render_with(mut world: World, mode: CameraBinning, rows: Option<&[u32]>) -> Vec<u32> {
    set_camera_binning(mode);
    if let Some(rows) = rows {
        world.insert_resource(RenderRows(rows.to_vec()));
    }
    lumen_render::run(&mut world);
    set_camera_binning(CameraBinning::Auto);
    match rows {
        Some(_) => bits(&world.resource::<RowFrame>().pixels),
        None => bits(&world.resource::<Frame>().pixels),
    }
}

/// Renders `make()` binned and by the tree and asserts the same bits; `what` names the case.
fn assert_same(make: &dyn Fn() -> World, rows: Option<&[u32]>, what: &str) {
    let tree = render_with(make(), CameraBinning::Never, rows);
    let binned = render_with(make(), CameraBinning::Always, rows);
    assert!(tree == binned, "{what}: binning changes the image");
}

fn with_options(mut world: World, options: RenderOptions) -> World {
    world.insert_resource(RenderSettings { options });
    world
}

#[test]
fn binned_camera_rays_give_the_tree_image_on_every_shipped_and_hard_scene() {
    let _one = MODE.lock().unwrap_or_else(|e| e.into_inner());
    let paths = crate::util::ron_scenes();
    let mut compared = 0;
    for path in &paths {
        let Ok(desc) = lumen_scene::load(path) else {
            continue;
        };
        for sampling in SAMPLINGS {
            for precision in [Precision::F32, Precision::F64] {
                let options = RenderOptions {
                    sampling,
                    precision,
                    threads: Some(1 + compared % 2),
                };
                let make = || {
                    let mut world = desc.to_world();
                    // Small enough to keep the test quick, odd sizes for partial tiles.
                    let mut camera = *world.resource::<lumen_scene::Camera>();
                    (camera.width, camera.height) = (camera.width.min(75), camera.height.min(43));
                    world.insert_resource(camera);
                    with_options(world, options)
                };
                let what = format!("{} {options:?}", path.display());
                assert_same(&make, None, &what);
                compared += 1;
            }
        }
    }
    assert!(compared >= 6 * 30, "only {compared} renders compared");
}

/// A point `(x, y, z)` moved by `d`.
fn plus(p: Triple, d: Triple) -> Triple {
    (p.0 + d.0, p.1 + d.1, p.2 + d.2)
}

/// `random_scene(seed)` with a ground far wider than any image, a fan of triangles around
/// the eye (crossing its plane, some behind it), and a camera of kind `k % 3`: inside the
/// blob mesh, looking from anywhere, or grazing the ground.
fn hard_random_scene(seed: u64, k: u64) -> Scene {
    let mut scene = random_scene(seed);
    let mut rng = SplitMix(seed ^ 0x9e37_79b9_7f4a_7c15);
    let blob = scene.objects.iter().find_map(|o| match o {
        Object::Mesh {
            transform: Transform { translate, .. },
            ..
        } => Some(*translate),
        _ => None,
    });
    let eye = match (k % 3, blob) {
        (0, Some(c)) => plus(c, (rng.range_f64(-0.05, 0.05), 0.0, 0.0)),
        (2, _) => (rng.range_f64(-1.0, 1.0), 0.01, rng.range_f64(2.0, 5.0)),
        _ => (
            rng.range_f64(-3.0, 3.0),
            rng.range_f64(0.3, 3.0),
            rng.range_f64(-3.0, 6.0),
        ),
    };
    let look = plus(
        eye,
        (
            rng.range_f64(-1.0, 1.0),
            rng.range_f64(-0.5, 0.2),
            rng.range_f64(-1.0, 0.3),
        ),
    );
    scene.camera.eye = eye;
    scene.camera.look_at = look;
    scene.camera.fov_y = [10.0, 45.0, 90.0, 150.0][rng.below(4) as usize];
    (scene.camera.width, scene.camera.height) =
        (41 + rng.below(30) as u32, 17 + rng.below(20) as u32);
    let ground = |x: f64, z: f64| (x, -0.01, z);
    let material = "m0".to_string();
    let triangle = |a, b, c| Object::Triangle {
        name: None,
        a,
        b,
        c,
        material: material.clone(),
        matrix: None,
    };
    scene.objects.push(triangle(
        ground(-1e4, -1e4),
        ground(1e4, -1e4),
        ground(1e4, 1e4),
    ));
    scene.objects.push(triangle(
        ground(-1e4, -1e4),
        ground(1e4, 1e4),
        ground(-1e4, 1e4),
    ));
    for _ in 0..12 {
        let mut near = || {
            let r = 10f64.powf(rng.range_f64(-2.0, 0.5));
            plus(
                eye,
                (
                    rng.range_f64(-r, r),
                    rng.range_f64(-r, r),
                    rng.range_f64(-r, r),
                ),
            )
        };
        scene.objects.push(triangle(near(), near(), near()));
    }
    scene
}

fn world_of_scene(scene: &Scene, options: RenderOptions) -> World {
    let desc = match lumen_scene::check(scene, &root().join("scenes").join("bins.ron")) {
        Ok(d) => d,
        Err(e) => panic!("{e}"),
    };
    with_options(desc.to_world(), options)
}

#[test]
fn binned_camera_rays_give_the_tree_image_on_random_scenes_and_cameras() {
    let _one = MODE.lock().unwrap_or_else(|e| e.into_inner());
    let offsets = [(0.0, 0.0, 0.0), (1e6, -1e6, 5e5)];
    for seed in 0..12u64 {
        let scene = hard_random_scene(seed, seed);
        let scene = moved(&scene, offsets[(seed / 2 % 2) as usize]);
        let sampling = SAMPLINGS[(seed % 3) as usize];
        let precision = [Precision::F32, Precision::F64][(seed / 3 % 2) as usize];
        let options = RenderOptions {
            sampling,
            precision,
            threads: Some(1 + (seed % 2) as usize),
        };
        let make = || world_of_scene(&scene, options);
        let what = format!("seed {seed}, {options:?}");
        assert_same(&make, None, &what);
        let h = scene.camera.height;
        let rows: Vec<u32> = [h - 1, 0, h / 2, h / 2 + 1, 9]
            .into_iter()
            .filter(|&j| j < h)
            .collect();
        assert_same(&make, Some(&rows), &format!("{what}, rows {rows:?}"));
    }
}
