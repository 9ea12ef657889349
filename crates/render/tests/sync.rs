//! `lumen_scene::SyncedScene::sync` against a fresh world: after any edit, the synced world
//! renders the same pixels, numbers objects and lights the same way, and rebuilds only what
//! the edit touched.

use std::path::PathBuf;

use bevy_ecs::world::World;
use lumen_render::{Frame, RebuildCounts, RenderGeometry, RenderLights};
use lumen_scene::{Label, SceneDesc, SyncedScene};

fn origin() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/showcase.ron")
}

/// The showcase at 96x54 with `edit` applied to its text.
fn showcase(edit: impl Fn(String) -> String) -> SceneDesc {
    let text = std::fs::read_to_string(origin()).expect("showcase");
    let text = text
        .replace("width: 640", "width: 96")
        .replace("height: 360", "height: 54");
    lumen_scene::parse(&edit(text), &origin()).expect("valid edit")
}

fn labels(world: &World, entities: &[bevy_ecs::entity::Entity]) -> Vec<Option<String>> {
    entities
        .iter()
        .map(|e| world.get::<Label>(*e).map(|l| l.0.clone()))
        .collect()
}

/// What a render shows: the pixels, and the object and light names in render order.
#[derive(Debug, PartialEq)]
struct Seen {
    pixels: Vec<glam::Vec3>,
    objects: Vec<Option<String>>,
    lights: Vec<Option<String>>,
}

fn seen(world: &mut World) -> Seen {
    lumen_render::run(world);
    let frame = world.remove_resource::<Frame>().expect("a frame");
    let objects = labels(world, &world.resource::<RenderGeometry>().objects);
    let lights = labels(world, &world.resource::<RenderLights>().entities);
    Seen {
        pixels: frame.pixels,
        objects,
        lights,
    }
}

fn counts(world: &World) -> RebuildCounts {
    *world.resource::<RebuildCounts>()
}

/// Syncs `steps` one after another into one world; after each, compares with a fresh world
/// and checks the rebuilds (geometry, materials, lights, camera) the step caused.
fn check(steps: &[(&str, SceneDesc, [u32; 4])]) {
    let mut world = World::new();
    let mut synced = SyncedScene::spawn(showcase(|t| t), &mut world);
    seen(&mut world);
    for (what, desc, expected) in steps {
        let before = counts(&world);
        let report = synced.sync(&mut world, desc.clone());
        assert!(!report.is_empty(), "{what}: nothing was written");
        let got = seen(&mut world);
        let after = counts(&world);
        let rebuilt = [
            after.geometry - before.geometry,
            after.materials - before.materials,
            after.lights - before.lights,
            after.camera - before.camera,
        ];
        assert_eq!(
            rebuilt, *expected,
            "{what}: rebuilds [geometry, materials, lights, camera]"
        );
        let fresh = seen(&mut desc.to_world());
        assert_eq!(got.objects, fresh.objects, "{what}: object order");
        assert_eq!(got.lights, fresh.lights, "{what}: light order");
        assert!(got.pixels == fresh.pixels, "{what}: the pixels differ");
    }
}

#[test]
fn value_edits_rebuild_only_what_they_touch() {
    // Each edit on its own, from the showcase as it is.
    let edits = [
        (
            "material",
            showcase(|t| t.replace("diffuse: (0.1, 0.25, 0.8)", "diffuse: (0.8, 0.25, 0.1)")),
            [0, 1, 0, 0],
        ),
        (
            "light colour",
            showcase(|t| t.replace("color: (1.6, 1.5, 1.3)", "color: (0.2, 1.5, 0.3)")),
            [0, 0, 1, 0],
        ),
        (
            "light kind",
            showcase(|t| {
                t.replace(
                    "Point(name: \"lamp\", position: (1.4, 1.2, -2.8),",
                    "Directional(name: \"lamp\", direction: (1.0, -1.0, 0.0),",
                )
                .replace(", attenuation: (1.0, 0.0, 0.08))", ")")
            }),
            [0, 0, 1, 0],
        ),
        (
            "ambient",
            showcase(|t| t.replace("ambient: (0.08, 0.08, 0.08)", "ambient: (0.3, 0.1, 0.1)")),
            [0, 0, 0, 1],
        ),
        (
            "camera",
            showcase(|t| t.replace("fov_y: 38.0", "fov_y: 30.0")),
            [0, 0, 0, 1],
        ),
        (
            "sphere moved",
            showcase(|t| t.replace("center: (0.25, 0.45, 1.3)", "center: (0.6, 0.45, 1.3)")),
            [1, 1, 0, 0],
        ),
        (
            "mesh placement",
            showcase(|t| t.replace("rotate: (0.0, 30.0, 0.0)", "rotate: (0.0, 60.0, 0.0)")),
            [1, 1, 0, 0],
        ),
    ];
    for edit in edits {
        check(&[edit]);
    }
}

#[test]
fn added_and_removed_items_keep_file_order() {
    let no_blue = |t: String| {
        t.replace(
            "Sphere(name: \"blue ball\", center: (0.25, 0.45, 1.3), radius: 0.45, material: \"blue\"),",
            "",
        )
    };
    let no_sun = |t: String| {
        t.replace(
            "Directional(name: \"sun\", direction: (-0.6, -1.0, -0.5), color: (0.65, 0.6, 0.5)),",
            "",
        )
    };
    let extra = |t: String| {
        t.replace(
            "objects: [",
            "objects: [\n Sphere(name: \"first\", center: (0.0, 2.5, 0.0), radius: 0.3, material: \"red\"),",
        )
    };
    // Each step frees entity indices that the next one may reuse in any order.
    check(&[
        ("object removed", showcase(no_blue), [1, 1, 0, 0]),
        (
            "light removed",
            showcase(|t| no_sun(no_blue(t))),
            [0, 0, 1, 0],
        ),
        ("both back", showcase(|t| t), [1, 1, 1, 0]),
        ("object added first", showcase(extra), [1, 1, 0, 0]),
        (
            "removed and added",
            showcase(|t| no_sun(extra(no_blue(t)))),
            [1, 1, 1, 0],
        ),
        ("back again", showcase(|t| t), [1, 1, 1, 0]),
    ]);
}
