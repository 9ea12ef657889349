//! Meshes held in the scene (`Mesh(data: ...)`): the same mesh as its OBJ file, placed several
//! times but converted once, recentred far from the origin, and refused when malformed.

use std::path::Path;
use std::sync::Arc;

use lumen_scene::format::{self, MeshData};
use lumen_scene::Shape;

const TRIANGLE_OBJ: &str =
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 1\nvn 0 0 1\nf 1//1 2//2 3//3\n";

fn scene_with(objects: &str) -> String {
    format!(
        r#"Scene(
    camera: (eye: (0, 0, 5), look_at: (0, 0, 0), fov_y: 40, width: 8, height: 8),
    materials: {{ "m": (diffuse: (1, 1, 1)) }},
    objects: [{objects}],
)"#
    )
}

fn mesh_of(desc: &lumen_scene::SceneDesc, i: usize) -> Arc<lumen_geometry::TriangleMesh> {
    match &desc.objects[i].shape {
        Shape::Mesh(m) => Arc::clone(m),
        other => panic!("not a mesh: {other:?}"),
    }
}

fn error(objects: &str) -> String {
    let text = scene_with(objects);
    lumen_scene::parse(&text, Path::new("x.ron"))
        .expect_err("refused")
        .to_string()
}

#[test]
fn inline_data_is_the_mesh_its_obj_file_gives() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("t.obj"), TRIANGLE_OBJ).unwrap();
    let origin = dir.path().join("x.ron");
    let inline = r#"Mesh(data: (positions: [(0, 0, 0), (1, 0, 0), (0, 1, 0)],
        normals: [(0, 0, 1), (0, 0, 1), (0, 0, 1)], faces: [(0, 1, 2)]), material: "m")"#;
    let file = r#"Mesh(path: "t.obj", material: "m")"#;
    let a = lumen_scene::parse(&scene_with(inline), &origin).unwrap();
    let b = lumen_scene::parse(&scene_with(file), &origin).unwrap();
    assert_eq!(*mesh_of(&a, 0), *mesh_of(&b, 0));
    assert_eq!(a.objects[0].placement, b.objects[0].placement);
    // No file is read for it.
    assert!(
        lumen_scene::mesh_paths(&format::from_str(&scene_with(inline)).unwrap(), &origin)
            .is_empty()
    );
}

#[test]
fn one_mesh_placed_twice_is_converted_once_and_written_back_as_read() {
    let data = Arc::new(MeshData {
        positions: vec![(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)],
        normals: Vec::new(),
        faces: vec![(0, 1, 2)],
    });
    let scene = lumen_scene::builder::SceneBuilder::default()
        .material("m", format::Material::default())
        .mesh_data(Arc::clone(&data), "m", Default::default())
        .mesh_data(
            Arc::clone(&data),
            "m",
            format::Transform {
                translate: (2.0, 0.0, 0.0),
                ..Default::default()
            },
        )
        .build();
    let desc = lumen_scene::check(&scene, Path::new("x.ron")).unwrap();
    assert!(Arc::ptr_eq(&mesh_of(&desc, 0), &mesh_of(&desc, 1)));
    let text = format::to_string(&scene).unwrap();
    assert!(text.contains("data:"), "{text}");
    assert_eq!(format::from_str(&text).unwrap(), scene);
}

#[test]
fn a_far_inline_mesh_keeps_its_shape_in_single_precision() {
    // At 1e7 f32 values are a whole unit apart: the triangle would collapse without recentring.
    let objects = r#"Mesh(data: (positions: [(10000000.25, 0, 0), (10000000.75, 0, 0), (10000000.25, 0.5, 0)],
        faces: [(0, 1, 2)]), material: "m")"#;
    let desc = lumen_scene::parse(&scene_with(objects), Path::new("x.ron")).unwrap();
    let mesh = mesh_of(&desc, 0);
    let origin = desc.objects[0].placement.unwrap().origin;
    assert_eq!(origin, glam::DVec3::new(10000000.5, 0.25, 0.0));
    let placed: Vec<glam::DVec3> = mesh
        .positions
        .iter()
        .map(|p| origin + p.as_dvec3())
        .collect();
    assert_eq!(placed[0], glam::DVec3::new(10000000.25, 0.0, 0.0));
    assert_eq!(placed[1], glam::DVec3::new(10000000.75, 0.0, 0.0));
    assert_eq!(placed[2], glam::DVec3::new(10000000.25, 0.5, 0.0));
}

#[test]
fn malformed_inline_meshes_are_refused_with_the_field() {
    let cases = [
        (
            r#"Mesh(material: "m")"#,
            "path must not be empty (a mesh is an OBJ file's `path` or the mesh itself as `data`)",
        ),
        (
            r#"Mesh(path: "t.obj", data: (positions: [], faces: []), material: "m")"#,
            "data and `path` cannot both be given",
        ),
        (
            r#"Mesh(data: (positions: [(0, 0, 0), (1, 0, 0), (0, 1, 0)], faces: [(0, 1, 3)]), material: "m")"#,
            "data.faces is invalid: face 0 refers to vertex 3 but the mesh has 3 vertices",
        ),
        (
            r#"Mesh(data: (positions: [(0, 0, 0), (1, 0, 0), (0, 1, 0)], normals: [(0, 0, 1)], faces: [(0, 1, 2)]), material: "m")"#,
            "data.normals has 1 normals for 3 positions",
        ),
        (
            r#"Mesh(data: (positions: [(0, 0, 0), (1, 0, 0), (0, inf, 0)], faces: [(0, 1, 2)]), material: "m")"#,
            "data.positions has a non-finite vertex 2: (0, inf, 0)",
        ),
        (
            r#"Mesh(data: (positions: [(0, 0, 0), (1e300, 0, 0), (0, 1, 0)], faces: [(0, 1, 2)]), material: "m")"#,
            "data.positions is invalid: vertex 1 has a non-finite position",
        ),
    ];
    for (objects, expected) in cases {
        let e = error(objects);
        assert!(e.contains("objects[0] (Mesh)"), "{e}");
        assert!(e.contains(expected), "{objects}\n{e}");
    }
    // The line of the offending field is named.
    let e = error("\n        Mesh(material: \"m\", data: (positions: [(0, 0, 0)],\n        faces: [(0, 0, 1)]))");
    assert!(e.starts_with("x.ron:6:"), "{e}");
}
