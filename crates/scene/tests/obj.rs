//! The OBJ loader: exact meshes for small files, every error with its line, and agreement
//! with `tobj` on everything both accept.

use std::path::Path;

use glam::Vec3;
use lumen_geometry::TriangleMesh;
use lumen_scene::obj::{self, ObjError, MAX_MESH_BYTES};

const LIMIT: usize = 1_000_000;

fn parse(text: &str) -> Result<TriangleMesh, ObjError> {
    obj::parse(text.as_bytes(), Path::new("m.obj"), LIMIT)
}

fn mesh(text: &str) -> TriangleMesh {
    parse(text).unwrap_or_else(|e| panic!("{e}"))
}

fn error(text: &str) -> String {
    parse(text).expect_err("the file is rejected").to_string()
}

const TRIANGLE: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

#[test]
fn a_triangle_without_normals() {
    assert_eq!(
        mesh(TRIANGLE),
        TriangleMesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            normals: None,
            indices: vec![[0, 1, 2]],
        }
    );
}

#[test]
fn a_triangle_with_normals() {
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 0.6 0.8\nvn 0 0 2\nf 1//1 2//2 3//3\n";
    assert_eq!(
        mesh(text),
        TriangleMesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            // Kept as written: (0, 0, 2) is not normalized here.
            normals: Some(vec![
                Vec3::Z,
                Vec3::new(0.0, 0.6, 0.8),
                Vec3::new(0.0, 0.0, 2.0)
            ]),
            indices: vec![[0, 1, 2]],
        }
    );
}

#[test]
fn normals_with_their_own_indices_split_vertices() {
    // Two faces share positions 1 and 3 but give them different normals.
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\nvn 0 0 -1\n\
                f 1//1 2//1 3//1\nf 2//2 4//2 3//2\n";
    let m = mesh(text);
    assert_eq!(
        m.positions,
        vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::Y,
            Vec3::X,
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::Y
        ]
    );
    assert_eq!(
        m.normals,
        Some(vec![
            Vec3::Z,
            Vec3::Z,
            Vec3::Z,
            Vec3::NEG_Z,
            Vec3::NEG_Z,
            Vec3::NEG_Z
        ])
    );
    assert_eq!(m.indices, vec![[0, 1, 2], [3, 4, 5]]);
}

#[test]
fn normals_are_dropped_unless_every_corner_has_one() {
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 1 3 2\n";
    let m = mesh(text);
    assert_eq!(m.normals, None);
    assert_eq!(m.indices, vec![[0, 1, 2], [0, 2, 1]]);
}

#[test]
fn texture_coordinates_are_read_and_ignored() {
    let text =
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvn 0 0 1\nf 1/1 2/2 3/1\nf 1/1/1 2/2/1 3/1/1\n";
    let m = mesh(text);
    assert_eq!(m.indices, vec![[0, 1, 2], [0, 1, 2]]);
    assert_eq!(m.normals, None);
}

#[test]
fn quads_and_polygons_become_fans() {
    let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 1 0\nf 1 2 3 4\nf 1 2 3 4 5\n";
    assert_eq!(
        mesh(text).indices,
        vec![[0, 1, 2], [0, 2, 3], [0, 1, 2], [0, 2, 3], [0, 3, 4]]
    );
}

#[test]
fn negative_indices_count_back() {
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 5 5 5\nf -4 -1 -2\n";
    assert_eq!(mesh(text).indices, vec![[0, 1, 2], [0, 3, 2]]);
}

#[test]
fn all_objects_and_groups_merge_into_one_mesh() {
    let text = "mtllib scene.mtl\no a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n\
                g b\ns 1\nv 0 0 1\nf 1 2 4\no c\nf 2 3 4\n";
    assert_eq!(mesh(text).indices, vec![[0, 1, 2], [0, 1, 3], [1, 2, 3]]);
}

#[test]
fn points_and_lines_are_ignored() {
    let text = format!("{TRIANGLE}f 1\nf 1 2\nl 2 3\np 1\n");
    assert_eq!(mesh(&text).indices, vec![[0, 1, 2]]);
}

#[test]
fn w_divides_and_colours_are_ignored() {
    let text = "v 2 4 6 2\nv 1 0 0 0.5 0.5 0.5\nv 0 1 0\nf 1 2 3\n";
    assert_eq!(
        mesh(text).positions,
        vec![Vec3::new(1.0, 2.0, 3.0), Vec3::X, Vec3::Y]
    );
}

#[test]
fn comments_blank_lines_tabs_and_crlf() {
    let text = "# comment\r\n\r\n#no space\r\nv\t0 0 0\r\n  v 1 0 0 \r\nv 0 1 0\r\nf 1 2 3\r\n";
    assert_eq!(mesh(text), mesh(TRIANGLE));
}

#[test]
fn out_of_range_index() {
    assert_eq!(
        error("v 0 0 0\nv 1 0 0\nf 1 2 3\n"),
        "m.obj:3: vertex index 3 is out of range: 2 vertices defined before this line"
    );
}

#[test]
fn forward_references_are_out_of_range() {
    assert_eq!(
        error("v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n"),
        "m.obj:3: vertex index 3 is out of range: 2 vertices defined before this line"
    );
}

#[test]
fn out_of_range_negative_index() {
    assert_eq!(
        error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n"),
        "m.obj:4: vertex index -4 is out of range: 3 vertices defined before this line"
    );
}

#[test]
fn index_zero() {
    assert_eq!(
        error(&format!("{TRIANGLE}f 0 1 2\n")),
        "m.obj:5: vertex index 0 is invalid (OBJ indices start at 1)"
    );
}

#[test]
fn out_of_range_normal_and_texture_indices() {
    let e = error(&format!("{TRIANGLE}vn 0 0 1\nf 1//1 2//2 3//1\n"));
    assert_eq!(
        e,
        "m.obj:6: normal index 2 is out of range: 1 normals defined before this line"
    );
    let e = error(&format!("{TRIANGLE}f 1/1 2/1 3/1\n"));
    assert_eq!(e, "m.obj:5: texture coordinate index 1 is out of range: 0 texture coordinates defined before this line");
}

#[test]
fn huge_and_malformed_indices() {
    let e = error(&format!("{TRIANGLE}f 1 2 99999999999999999999999\n"));
    assert!(
        e.starts_with("m.obj:5: `99999999999999999999999` is not a vertex index"),
        "{e}"
    );
    let e = error(&format!("{TRIANGLE}f 1 2 x\n"));
    assert_eq!(e, "m.obj:5: `x` is not a vertex index");
    let e = error(&format!("{TRIANGLE}f 1 2 3/1/1/1\n"));
    assert!(
        e.contains("m.obj:5:") && e.contains("more than three indices"),
        "{e}"
    );
    let e = error(&format!("{TRIANGLE}f 1 2 /1\n"));
    assert_eq!(e, "m.obj:5: face vertex `/1` has no position index");
    let e = error(&format!("{TRIANGLE}f 1 2 -9223372036854775808\n"));
    assert_eq!(e, "m.obj:5: `-9223372036854775808` is not a vertex index");
    let e = error(&format!("{TRIANGLE}f 1 2 -999999999999999999\n"));
    assert_eq!(e, "m.obj:5: vertex index -999999999999999999 is out of range: 3 vertices defined before this line");
    let e = error(&format!("{TRIANGLE}f 1 2 +4\n"));
    assert_eq!(
        e,
        "m.obj:5: vertex index 4 is out of range: 3 vertices defined before this line"
    );
}

#[test]
fn nan_and_infinite_vertices() {
    assert_eq!(
        error("v 0 0 0\nv NaN 1 0\n"),
        "m.obj:2: the vertex [NaN, 1, 0] is not finite"
    );
    assert_eq!(
        error("v 0 inf 0\n"),
        "m.obj:1: the vertex [0, inf, 0] is not finite"
    );
    assert_eq!(
        error("v 1e39 0 0\n"),
        "m.obj:1: the vertex [inf, 0, 0] is not finite"
    );
    assert_eq!(error("v 1 1 1 0\n"), "m.obj:1: the vertex has w = 0");
    assert_eq!(
        error(&format!("{TRIANGLE}vn 0 nan 1\n")),
        "m.obj:5: the normal [0, NaN, 1] is not finite"
    );
}

#[test]
fn malformed_numbers() {
    assert_eq!(error("v 0 0\n"), "m.obj:1: a vertex needs three numbers");
    assert_eq!(
        error("v 0 0 zero\n"),
        "m.obj:1: `zero` is not a number (vertex)"
    );
    assert_eq!(
        error("v 0 0 0 1 1\n"),
        "m.obj:1: a vertex needs x y z, x y z w or x y z r g b"
    );
    assert_eq!(error("vn 0 1\n"), "m.obj:1: a normal needs three numbers");
    assert_eq!(
        error("vt 0\n"),
        "m.obj:1: a texture coordinate needs u and v"
    );
}

#[test]
fn a_face_without_vertices() {
    assert_eq!(
        error(&format!("{TRIANGLE}f\n")),
        "m.obj:5: a face needs vertices"
    );
}

#[test]
fn empty_file() {
    assert_eq!(
        error(""),
        "m.obj: the file has no faces with three or more vertices"
    );
    assert_eq!(
        error("v 0 0 0\nv 1 0 0\nv 0 1 0\n"),
        "m.obj: the file has no faces with three or more vertices"
    );
}

#[test]
fn truncated_file() {
    let whole = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n";
    // Cut in the middle of the last vertex: `v 1 1` has two numbers.
    let cut = &whole[..whole.find("1 1 0").unwrap() + 3];
    assert_eq!(error(cut), "m.obj:4: a vertex needs three numbers");
    // Cut in the middle of the last face: `f 2 4` is a line, ignored.
    let cut = &whole[..whole.len() - 3];
    assert_eq!(mesh(cut).indices, vec![[0, 1, 2]]);
}

/// Deterministic pseudo-random bytes.
fn noise(seed: u64, len: usize) -> Vec<u8> {
    let mut state = seed;
    (0..len)
        .map(|_| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 56) as u8
        })
        .collect()
}

#[test]
fn binary_garbage() {
    let e = obj::parse(&noise(1, 4096), Path::new("g.obj"), LIMIT).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("g.obj: is a binary file, not OBJ text"),
        "{e}"
    );
    // Garbage without NUL bytes is rejected (or, by chance, read) without a panic.
    for seed in 0..200 {
        let bytes: Vec<u8> = noise(seed, 2000).into_iter().map(|b| b.max(1)).collect();
        let _ = obj::parse(&bytes, Path::new("g.obj"), LIMIT);
    }
}

#[test]
fn non_utf8_comments_are_fine() {
    let mut bytes = b"# caf\xe9\n".to_vec();
    bytes.extend_from_slice(TRIANGLE.as_bytes());
    assert_eq!(
        obj::parse(&bytes, Path::new("m.obj"), LIMIT).unwrap(),
        mesh(TRIANGLE)
    );
}

#[test]
fn the_triangle_limit_is_checked_while_reading() {
    let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 2 3 4\n";
    let e = obj::parse(text.as_bytes(), Path::new("m.obj"), 2).unwrap_err();
    assert_eq!(e.to_string(), "m.obj:6: more than 2 triangles, the limit");
    assert!(obj::parse(text.as_bytes(), Path::new("m.obj"), 3).is_ok());
    // One face with a million corners is stopped while it is read.
    let huge = format!("{TRIANGLE}f{}\n", " 1".repeat(1_000_000));
    let e = obj::parse(huge.as_bytes(), Path::new("m.obj"), 10).unwrap_err();
    assert_eq!(e.to_string(), "m.obj:5: more than 10 triangles, the limit");
}

#[test]
fn load_reads_files() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.obj");
    std::fs::write(&path, TRIANGLE).unwrap();
    assert_eq!(obj::load(&path, LIMIT).unwrap(), mesh(TRIANGLE));
}

#[test]
fn load_missing_file() {
    let e = obj::load(Path::new("/nonexistent/m.obj"), LIMIT).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("/nonexistent/m.obj: cannot read the file:"),
        "{e}"
    );
    assert_eq!(e.line, None);
}

#[test]
fn load_directory() {
    let dir = tempfile::tempdir().unwrap();
    let e = obj::load(dir.path(), LIMIT).unwrap_err();
    assert!(
        e.to_string().ends_with(": is a directory, not an OBJ file"),
        "{e}"
    );
}

#[test]
fn load_too_large_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("huge.obj");
    let file = std::fs::File::create(&path).unwrap();
    file.set_len(MAX_MESH_BYTES + 1).unwrap(); // sparse: nothing is written
    let e = obj::load(&path, LIMIT).unwrap_err();
    assert!(
        e.to_string().contains("more than the limit of 1073741824"),
        "{e}"
    );
}

// --- agreement with tobj ----------------------------------------------------------------

/// Triangles as world points and normals, in order.
type Corners = Vec<([Vec3; 3], Option<[Vec3; 3]>)>;

fn our_triangles(text: &str) -> Option<Corners> {
    let m = parse(text).ok()?;
    Some(
        (0..m.triangle_count())
            .map(|i| m.triangle(i))
            .map(|t| (t.v, t.normals))
            .collect(),
    )
}

fn tobj_triangles(text: &str) -> Option<Corners> {
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let no_mtl = |_: &Path| Err(tobj::LoadError::OpenFileFailed);
    let (models, _) = tobj::load_obj_buf(&mut text.as_bytes(), &options, no_mtl).ok()?;
    let all_normals = models
        .iter()
        .all(|m| m.mesh.normals.len() == m.mesh.positions.len());
    let mut out = Vec::new();
    for model in &models {
        let m = &model.mesh;
        let at = |list: &[f32], i: u32| {
            let i = i as usize * 3;
            Vec3::new(list[i], list[i + 1], list[i + 2])
        };
        for tri in m.indices.chunks(3) {
            let v = [
                at(&m.positions, tri[0]),
                at(&m.positions, tri[1]),
                at(&m.positions, tri[2]),
            ];
            let n = all_normals.then(|| {
                [
                    at(&m.normals, tri[0]),
                    at(&m.normals, tri[1]),
                    at(&m.normals, tri[2]),
                ]
            });
            out.push((v, n));
        }
    }
    (!out.is_empty()).then_some(out)
}

const AGREED: &[&str] = &[
    TRIANGLE,
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 1 0\nf 1 2 3 4\nf 1 2 3 4 5\n",
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 1 0\nvn 1 0 0\nf 1//1 2//2 3//3\n",
    // Normal indices equal to the position indices, then not (the split starts late).
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 1 0\nvn 1 0 0\nf 1//1 2//2 3//3\nf 1//3 2//1 3//2\nf 3//3 2//2 1//1\n",
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\nvn 0 0 -1\nf 1//1 2//1 3//1\nf 2//2 4//2 3//2\n",
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1\nf 3/1 2/1 1/1\n",
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 5 5 5\nf -4 -1 -2\n",
    "o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\ng b\nv 0 0 1\nf 1 2 4\no c\nf 2 3 4\n",
    "v 2 4 6 2\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    "# c\r\n\r\nv\t0 0 0\r\n  v 1 0 0 \r\nv 0 1 0\r\nf 1 2 3\r\nf 1\nf 1 2\n",
];

#[test]
fn agrees_with_tobj_on_valid_files() {
    for text in AGREED {
        let ours = our_triangles(text).unwrap_or_else(|| panic!("we reject {text:?}"));
        let theirs = tobj_triangles(text).unwrap_or_else(|| panic!("tobj rejects {text:?}"));
        assert_eq!(ours, theirs, "{text:?}");
    }
}

#[test]
fn agrees_with_tobj_on_random_files() {
    // Lines from a small vocabulary, including broken ones; whatever we accept, tobj must
    // accept with the same triangles. (Negative indices stay on positions: tobj overflows
    // on far-out negative texture and normal indices in debug builds.)
    let vocabulary = [
        "v 0 0 0",
        "v 1 0 0",
        "v 0 1 0",
        "v 1 1 1",
        "v 1 2",
        "v 1 2 3 4",
        "vn 0 0 1",
        "vn 1 0 0",
        "vt 0 1",
        "f 1 2 3",
        "f 1 2 3 4",
        "f 1//1 2//1 3//1",
        "f 1/1/1 2/1/2 3/1/1",
        "f -1 -2 -3",
        "f 1 2",
        "f 4 3 2 1",
        "f 1/1 2/1 3/1",
        "o x",
        "g",
        "# x",
        "",
        "f 1 2 x",
        "s off",
    ];
    let mut compared = 0;
    for seed in 0..3000u64 {
        let picks = noise(seed, 8);
        let lines = picks
            .iter()
            .map(|&b| vocabulary[b as usize % vocabulary.len()]);
        let text = format!(
            "v 0 0 0\nv 0 0 1\nv 0 1 0\nvn 0 1 0\n{}",
            lines.collect::<Vec<_>>().join("\n")
        );
        if let Some(ours) = our_triangles(&text) {
            assert_eq!(Some(ours), tobj_triangles(&text), "{text:?}");
            compared += 1;
        }
    }
    assert!(compared > 100, "only {compared} random files were valid");
}
