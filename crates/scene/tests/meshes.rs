//! `MeshCache`: a mesh whose file is unchanged is taken from the last load, one whose file
//! changed (in length or modification time) is read again, and unused meshes are dropped.

use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, SystemTime};

use lumen_scene::{parse_with, MeshCache, SceneDesc, Shape};

const SCENE: &str = r#"Scene(
    camera: (eye: (0.0, 0.0, 5.0), look_at: (0.0, 0.0, 0.0), fov_y: 40.0, width: 8, height: 6),
    materials: { "m": (diffuse: (0.5, 0.5, 0.5)) },
    objects: [
        Mesh(path: "quad.obj", material: "m"),
        Mesh(path: "quad.obj", material: "m", transform: (translate: (2.0, 0.0, 0.0))),
    ],
)"#;

const QUAD: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";

fn meshes(desc: &SceneDesc) -> Vec<Arc<lumen_geometry::TriangleMesh>> {
    desc.objects
        .iter()
        .filter_map(|o| match &o.shape {
            Shape::Mesh(m) => Some(Arc::clone(m)),
            _ => None,
        })
        .collect()
}

/// Writes `text` to `path` with modification time `at`.
fn write_at(path: &Path, text: &str, at: SystemTime) {
    std::fs::write(path, text).unwrap();
    let file = std::fs::File::options().write(true).open(path).unwrap();
    file.set_modified(at).unwrap();
}

#[test]
fn unchanged_meshes_are_reused_and_changed_ones_read_again() {
    let dir = tempfile::tempdir().unwrap();
    let (scene, obj) = (dir.path().join("scene.ron"), dir.path().join("quad.obj"));
    let t0 = SystemTime::now() - Duration::from_secs(100);
    write_at(&obj, QUAD, t0);
    let cache = MeshCache::new();
    let first = meshes(&parse_with(SCENE, &scene, &cache).unwrap());
    assert_eq!(cache.len(), 1);
    assert!(
        Arc::ptr_eq(&first[0], &first[1]),
        "one read for both objects"
    );
    let again = meshes(&parse_with(SCENE, &scene, &cache).unwrap());
    assert!(
        Arc::ptr_eq(&first[0], &again[0]),
        "an unchanged file is not read again"
    );

    // Same length, new contents and time: read again.
    let moved = QUAD.replace("v 1 1 0", "v 1 2 0");
    assert_eq!(moved.len(), QUAD.len());
    write_at(&obj, &moved, t0 + Duration::from_secs(1));
    let edited = meshes(&parse_with(SCENE, &scene, &cache).unwrap());
    assert!(!Arc::ptr_eq(&first[0], &edited[0]));
    assert_eq!(edited[0].positions[2], glam::Vec3::new(1.0, 2.0, 0.0));
    assert_eq!(first[0].positions[2], glam::Vec3::new(1.0, 1.0, 0.0));

    // New length, same time: read again too.
    let longer = moved.replace("v 0 1 0", "v 0 1.0 0");
    write_at(&obj, &longer, t0 + Duration::from_secs(1));
    let third = meshes(&parse_with(SCENE, &scene, &cache).unwrap());
    assert!(!Arc::ptr_eq(&edited[0], &third[0]));

    // A scene without the mesh lets it go.
    let none = SCENE.replace("Mesh(path: \"quad.obj\"", "// Mesh(path: \"quad.obj\"");
    parse_with(&none, &scene, &cache).unwrap();
    assert!(cache.is_empty());
}

#[test]
fn a_broken_mesh_is_an_error_every_time_and_its_fix_is_read() {
    let dir = tempfile::tempdir().unwrap();
    let (scene, obj) = (dir.path().join("scene.ron"), dir.path().join("quad.obj"));
    let t0 = SystemTime::now() - Duration::from_secs(100);
    write_at(&obj, "v 0 0 0\nf 1 2 3\n", t0);
    let cache = MeshCache::new();
    for _ in 0..2 {
        let e = parse_with(SCENE, &scene, &cache).unwrap_err().to_string();
        assert!(e.contains("quad.obj"), "{e}");
    }
    write_at(&obj, QUAD, t0 + Duration::from_secs(1));
    assert_eq!(meshes(&parse_with(SCENE, &scene, &cache).unwrap()).len(), 2);
}
