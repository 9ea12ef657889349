//! The fluent builder gives the same scene as the file; saving and loading again changes
//! nothing.

use std::path::Path;

use glam::{DAffine3, DVec3};
use lumen_scene::format::{self, Camera, Material, Scene};
use lumen_scene::{check, load, parse, Affine};

fn repo(path: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

#[test]
fn builder_scene_equals_the_ron_scene() {
    let path = repo("scenes/directional.ron");
    let from_file = load(&path).unwrap();
    let built = Scene::builder()
        .camera(Camera::new(
            [0.0, 3.0, 6.0],
            [0.0, 0.5, 0.0],
            40.0,
            320,
            240,
        ))
        .ambient([0.1, 0.1, 0.1])
        .material(
            "white",
            Material::new()
                .ambient([1.0, 1.0, 1.0])
                .diffuse([0.8, 0.8, 0.8]),
        )
        .material(
            "green",
            Material::new()
                .ambient([0.2, 0.6, 0.2])
                .diffuse([0.3, 0.8, 0.3])
                .specular([0.5, 0.5, 0.5])
                .k_spec(0.2),
        )
        .directional([0.8660254, -0.5, 0.0], [1.0, 1.0, 1.0])
        .named("sun")
        .plane([0.0, 0.0, 0.0], [0.0, 1.0, 0.0], "white")
        .named("floor")
        .sphere([0.0, 0.6, 0.0], 0.6, "green")
        .named("ball")
        .build();
    let desc = check(&built, &path).unwrap();
    assert_eq!(desc, from_file);
    // The worlds hold the same entities too.
    let mut a = desc.to_world();
    let mut b = from_file.to_world();
    assert_eq!(a.entities().len(), b.entities().len());
    let count = |w: &mut bevy_ecs::world::World| w.query::<&lumen_scene::Shape>().iter(w).count();
    assert_eq!(count(&mut a), 2);
    assert_eq!(count(&mut b), 2);
}

#[test]
fn every_shipped_scene_survives_load_save_load() {
    for name in [
        "showcase",
        "directional",
        "point",
        "spot",
        "transmission",
        "mesh",
    ] {
        let path = repo(&format!("scenes/{name}.ron"));
        let text = std::fs::read_to_string(&path).unwrap();
        let file = format::from_str(&text).unwrap();
        let saved = format::to_string(&file).unwrap();
        assert_eq!(format::from_str(&saved).unwrap(), file, "{name}");
        // Same origin so that mesh paths resolve alike.
        assert_eq!(
            parse(&saved, &path).unwrap(),
            load(&path).unwrap(),
            "{name}"
        );
    }
}

#[test]
fn save_writes_a_file_load_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let scene = Scene::builder()
        .camera(Camera::new([0.0, 0.0, 5.0], [0.0, 0.0, 0.0], 30.0, 8, 6).up([0.0, 1.0, 0.1]))
        .material("m", Material::new().diffuse([1.0, 0.5, 0.25]).k_trans(0.5))
        .point([1.0, 2.0, 3.0], [1.0, 1.0, 1.0], [1.0, 0.5, 0.0])
        .spot(
            [0.0, 4.0, 0.0],
            [0.0, -1.0, 0.0],
            [1.0, 1.0, 1.0],
            30.0,
            0.1,
        )
        .triangle([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], "m")
        .sphere(DVec3::ZERO, 1.0, "m")
        .transformed(DAffine3::from_scale(DVec3::new(2.0, 1.0, 1.0)))
        .build();
    let path = dir.path().join("s.ron");
    lumen_scene::save(&scene, &path).unwrap();
    let loaded = load(&path).unwrap();
    assert_eq!(loaded, check(&scene, &path).unwrap());
    assert_eq!(
        loaded.objects[1].transform,
        Some(Affine(DAffine3::from_scale(DVec3::new(2.0, 1.0, 1.0))))
    );
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.contains("matrix: ((2.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0), (0.0, 0.0, 1.0, 0.0))"),
        "{text}"
    );
}

#[test]
fn a_singular_matrix_is_refused() {
    let text = r#"Scene(
    camera: (eye: (0, 0, 5), look_at: (0, 0, 0), fov_y: 40, width: 4, height: 4),
    materials: { "m": () },
    objects: [Sphere(center: (0, 0, 0), radius: 1, material: "m",
                     matrix: ((1, 0, 0, 0), (0, 0, 0, 0), (0, 0, 1, 0)))],
)"#;
    let e = parse(text, Path::new("x.ron")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "x.ron:5:30: objects[0] (Sphere): matrix must be invertible, its 3x3 part has determinant 0"
    );
}
