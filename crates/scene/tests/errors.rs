//! One test per rule of the contract's section 5 (and section 1's ranges): each invalid
//! scene is rejected with a message naming the file, the line, and the offending field.

use crate::common;

use std::path::Path;

use common::{assert_names, edit, error_of, parse_text, GOOD};
use lumen_scene::{load, parse, ErrorKind, Location};

#[test]
fn the_good_scene_is_valid() {
    let scene = parse_text(GOOD).expect("GOOD is valid");
    assert_eq!(scene.objects.len(), 3);
}

// --- what ron finds -------------------------------------------------------------------

#[test]
fn syntax_error() {
    let e = error_of("fov_y: 40.0,", "fov_y: 40.0,,");
    assert_eq!(e.kind, ErrorKind::Syntax);
    assert_names(&e, 7, &["camera"]);
}

#[test]
fn unclosed_scene_is_a_syntax_error() {
    let e = parse_text(GOOD.trim_end().trim_end_matches(')')).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Syntax);
    assert!(e.line().is_some(), "{e}");
}

#[test]
fn unknown_field() {
    let e = error_of("radius: 0.5,", "radius: 0.5, radus: 1.0,");
    assert_eq!(e.kind, ErrorKind::Syntax);
    // The position is that of the misspelt field itself: line 23, column 68.
    assert_eq!(
        e.location,
        Some(Location {
            line: 23,
            column: 68
        })
    );
    assert_names(
        &e,
        23,
        &["objects[0] (Sphere).radus", "`radus`", "`radius`"],
    );
}

#[test]
fn unknown_top_level_field() {
    let e = error_of(
        "    ambient:",
        "    ambiant: (0.0, 0.0, 0.0),\n    ambient:",
    );
    assert_names(&e, 12, &["ambiant"]);
}

#[test]
fn missing_field() {
    let e = error_of("        fov_y: 40.0,\n", "");
    assert_eq!(e.kind, ErrorKind::Syntax);
    // ron notices at the camera's closing parenthesis, now on line 9.
    assert_names(&e, 9, &["camera", "fov_y"]);
}

#[test]
fn missing_camera() {
    let text = edit("    camera: (\n", "    cam: (\n");
    let e = parse_text(&text).unwrap_err();
    assert!(e.to_string().contains("cam"), "{e}");
    let text = GOOD.replace("objects: [", "things: [");
    let e = parse_text(&text).unwrap_err();
    assert!(e.to_string().contains("things"), "{e}");
}

#[test]
fn missing_objects() {
    let start = GOOD.find("    objects: [").unwrap();
    let end = GOOD.rfind("    ],").unwrap() + "    ],\n".len();
    let text = format!("{}{}", &GOOD[..start], &GOOD[end..]);
    let e = parse_text(&text).unwrap_err();
    assert_names(&e, 22, &["objects"]);
}

#[test]
fn wrong_type() {
    let e = error_of("width: 8,", "width: \"eight\",");
    assert_eq!(e.kind, ErrorKind::Syntax);
    assert_names(&e, 8, &["camera.width", "whole number of pixels"]);
}

#[test]
fn wrong_tuple_length() {
    let e = error_of("center: (0.0, 0.5, 0.0)", "center: (0.0, 0.5)");
    assert_names(&e, 23, &["objects[0] (Sphere).center", "size 3"]);
}

#[test]
fn string_where_a_number_belongs() {
    let e = error_of("center: (0.0, 0.5, 0.0)", "center: (0.0, \"up\", 0.0)");
    assert_names(&e, 23, &["objects[0] (Sphere).center[1]"]);
}

#[test]
fn fractional_pixel_count() {
    let e = error_of("height: 6,", "height: 6.5,");
    assert_names(&e, 9, &["camera.height", "whole number of pixels, got 6.5"]);
}

#[test]
fn negative_pixel_count() {
    let e = error_of("height: 6,", "height: -6,");
    assert_names(&e, 9, &["camera.height", "got -6"]);
}

#[test]
fn unknown_object_kind() {
    let e = error_of("        Plane(", "        Cube(");
    assert_names(&e, 24, &["Cube"]);
}

// --- numbers ----------------------------------------------------------------------------

#[test]
fn nan_number() {
    let e = error_of("radius: 0.5", "radius: NaN");
    assert_eq!(e.kind, ErrorKind::Invalid);
    assert_names(
        &e,
        23,
        &["objects[0] (Sphere \"ball\"): radius must be a finite number, got NaN"],
    );
}

#[test]
fn infinite_number() {
    let e = error_of("eye: (0.0, 1.0, 5.0)", "eye: (0.0, inf, 5.0)");
    assert_names(&e, 4, &["camera: eye must be finite, got (0, inf, 5)"]);
}

#[test]
fn number_too_large_for_f32_is_infinite() {
    let e = error_of("point: (0.0, 0.0, 0.0)", "point: (0.0, 1e39, 0.0)");
    assert_names(
        &e,
        24,
        &["objects[1] (Plane): point must be finite, got (0, inf, 0)"],
    );
}

#[test]
fn nan_in_a_material() {
    let e = error_of("k_spec: 0.5", "k_spec: NaN");
    assert_names(
        &e,
        14,
        &["materials[\"red\"]: k_spec must be a finite number"],
    );
}

// --- vectors ----------------------------------------------------------------------------

#[test]
fn zero_plane_normal() {
    let e = error_of("normal: (0.0, 1.0, 0.0)", "normal: (0.0, 0.0, 0.0)");
    assert_eq!(
        e.to_string(),
        "scenes/x.ron:24:47: objects[1] (Plane): normal must not be zero-length, got (0, 0, 0)"
    );
}

#[test]
fn zero_light_direction() {
    let e = error_of("direction: (0.0, -2.0, 0.0)", "direction: (0.0, 0.0, 0.0)");
    assert_names(
        &e,
        18,
        &["lights[0] (Directional \"sun\"): direction must not be zero-length"],
    );
}

#[test]
fn zero_spot_axis() {
    let e = error_of("direction: (0.0, -1.0, 0.0)", "direction: (0.0, 0.0, 0.0)");
    assert_names(
        &e,
        20,
        &["lights[2] (Spot): direction must not be zero-length"],
    );
}

#[test]
fn zero_up() {
    let e = error_of("up: (0.0, 1.0, 0.0)", "up: (0.0, 0.0, 0.0)");
    assert_names(&e, 6, &["camera: up must not be zero-length"]);
}

#[test]
fn up_parallel_to_the_view_direction() {
    let e = error_of("up: (0.0, 1.0, 0.0)", "up: (0.0, -1.0, -5.0)");
    assert_names(
        &e,
        6,
        &["camera: up (0, -1, -5) is parallel to the view direction"],
    );
}

#[test]
fn default_up_parallel_to_the_view_direction_names_the_camera() {
    // With `up` left out the default (0, 1, 0) is used; looking straight down is an error,
    // reported at the camera (there is no `up` line).
    let text = edit("        up: (0.0, 1.0, 0.0),\n", "")
        .replace("eye: (0.0, 1.0, 5.0)", "eye: (0.0, 5.0, 0.0)");
    let e = parse_text(&text).unwrap_err();
    assert_names(&e, 3, &["camera: up (0, 1, 0) is parallel"]);
}

#[test]
fn eye_equals_look_at() {
    let e = error_of("look_at: (0.0, 0.0, 0.0)", "look_at: (0.0, 1.0, 5.0)");
    assert_names(
        &e,
        5,
        &["camera: look_at must differ from eye, both are (0, 1, 5)"],
    );
}

// --- ranges -----------------------------------------------------------------------------

#[test]
fn fov_y_of_180_is_out_of_range() {
    let e = error_of("fov_y: 40.0", "fov_y: 180.0");
    assert_names(
        &e,
        7,
        &["camera: fov_y must be between 0 and 180", "got 180"],
    );
}

#[test]
fn fov_y_of_0_is_out_of_range() {
    let e = error_of("fov_y: 40.0", "fov_y: 0.0");
    assert_names(&e, 7, &["fov_y", "got 0"]);
}

#[test]
fn zero_width() {
    let e = error_of("width: 8,", "width: 0,");
    assert_eq!(e.kind, ErrorKind::Invalid);
    assert_names(&e, 8, &["camera: width must be at least 1 pixel, got 0"]);
}

#[test]
fn image_too_large() {
    let e = error_of("width: 8,", "width: 100000,");
    assert_eq!(e.kind, ErrorKind::TooLarge);
    assert_names(
        &e,
        8,
        &["camera: width must be at most 16384 pixels, got 100000"],
    );
    let e = error_of("height: 6,", "height: 16385,");
    assert_names(&e, 9, &["height", "got 16385"]);
    // Counts beyond u32 are reported as too large too, not wrapped.
    let e = error_of("height: 6,", "height: 99999999999,");
    assert_names(&e, 9, &["height must be at most 16384"]);
}

#[test]
fn largest_image_is_accepted() {
    let text = edit("width: 8,", "width: 16384,").replace("height: 6,", "height: 16384,");
    assert!(parse_text(&text).is_ok());
}

#[test]
fn radius_must_be_positive() {
    let e = error_of("radius: 0.5", "radius: -1");
    assert_eq!(
        e.to_string(),
        "scenes/x.ron:23:63: objects[0] (Sphere \"ball\"): radius must be > 0, got -1"
    );
    let e = error_of("radius: 0.5", "radius: 0");
    assert_names(&e, 23, &["radius must be > 0, got 0"]);
}

#[test]
fn negative_k_spec() {
    let e = error_of("k_spec: 0.5", "k_spec: -0.5");
    assert_names(
        &e,
        14,
        &["materials[\"red\"]: k_spec must be >= 0, got -0.5"],
    );
}

#[test]
fn huge_k_spec() {
    let e = error_of("k_spec: 0.5", "k_spec: 3e38");
    assert_names(&e, 14, &["k_spec is too large"]);
}

#[test]
fn k_trans_above_one() {
    let e = error_of("k_trans: 0.5", "k_trans: 1.5");
    assert_names(
        &e,
        15,
        &["materials[\"glass\"]: k_trans must be in 0..=1, got 1.5"],
    );
}

#[test]
fn k_trans_below_zero() {
    let e = error_of("k_trans: 0.5", "k_trans: -0.1");
    assert_names(&e, 15, &["k_trans must be in 0..=1, got -0.1"]);
}

#[test]
fn negative_material_colour() {
    let e = error_of("diffuse: (0.8, 0.1, 0.1)", "diffuse: (0.8, -0.1, 0.1)");
    assert_names(
        &e,
        14,
        &["materials[\"red\"]: diffuse must be >= 0 in every channel, got (0.8, -0.1, 0.1)"],
    );
}

#[test]
fn negative_light_colour() {
    let e = error_of(
        "Point(position: (0.0, 3.0, 0.0), color: (1.0, 1.0, 1.0)",
        "Point(position: (0.0, 3.0, 0.0), color: (1.0, -1.0, 1.0)",
    );
    assert_names(
        &e,
        19,
        &["lights[1] (Point): color must be >= 0 in every channel"],
    );
}

#[test]
fn negative_background() {
    let e = error_of(
        "background: (0.0, 0.0, 0.1)",
        "background: (0.0, 0.0, -0.1)",
    );
    assert_names(
        &e,
        11,
        &["background must be >= 0 in every channel, got (0, 0, -0.1)"],
    );
}

#[test]
fn negative_ambient() {
    let e = error_of("ambient: (0.1, 0.1, 0.1)", "ambient: (0.1, -0.1, 0.1)");
    assert_names(&e, 12, &["ambient must be >= 0"]);
}

#[test]
fn negative_attenuation() {
    let e = error_of(
        "attenuation: (1.0, 0.0, 0.1)",
        "attenuation: (1.0, -0.5, 0.1)",
    );
    assert_names(
        &e,
        19,
        &["lights[1] (Point): attenuation must be >= 0 in each term"],
    );
}

#[test]
fn attenuation_all_zero() {
    let e = error_of(
        "attenuation: (1.0, 0.0, 0.1)",
        "attenuation: (0.0, 0.0, 0.0)",
    );
    assert_names(&e, 19, &["attenuation must not be all 0"]);
}

#[test]
fn cutoff_above_90() {
    let e = error_of("cutoff: 30.0", "cutoff: 91.0");
    assert_names(
        &e,
        20,
        &["lights[2] (Spot): cutoff must be in 0..=90 degrees, got 91"],
    );
}

#[test]
fn cutoff_below_0() {
    let e = error_of("cutoff: 30.0", "cutoff: -1.0");
    assert_names(&e, 20, &["cutoff must be in 0..=90 degrees, got -1"]);
}

#[test]
fn negative_drop_off() {
    let e = error_of("drop_off: 0.1", "drop_off: -0.1");
    assert_names(
        &e,
        20,
        &["lights[2] (Spot): drop_off must be >= 0, got -0.1"],
    );
}

// --- names ------------------------------------------------------------------------------

#[test]
fn unknown_material_suggests_the_closest() {
    let e = error_of(
        "radius: 0.5, material: \"red\"",
        "radius: 0.5, material: \"rde\"",
    );
    assert_eq!(e.kind, ErrorKind::Invalid);
    assert_names(
        &e,
        23,
        &["objects[0] (Sphere \"ball\"): material \"rde\" is not defined in materials (did you mean \"red\"?)"],
    );
}

#[test]
fn unknown_material_without_a_close_name() {
    let e = error_of("material: \"glass\"", "material: \"blue\"");
    assert_names(
        &e,
        24,
        &["objects[1] (Plane): material \"blue\" is not defined in materials"],
    );
    assert!(!e.to_string().contains("did you mean"), "{e}");
}

#[test]
fn duplicate_material() {
    let e = error_of(
        "        \"glass\":",
        "        \"red\": (),\n        \"glass\":",
    );
    assert_names(
        &e,
        15,
        &["materials[\"red\"]: is defined twice (entries 0 and 1)"],
    );
}

#[test]
fn duplicate_field() {
    let e = error_of("radius: 0.5,", "radius: 0.5, radius: 0.6,");
    assert_names(&e, 23, &["duplicate field", "radius"]);
}

// --- meshes -----------------------------------------------------------------------------

/// Writes `GOOD` plus a `Mesh` object (on line 26) into a fresh folder as `x.ron`,
/// with `files` beside it, and loads it.
fn load_with_mesh(mesh: &str, files: &[(&str, &[u8])]) -> lumen_scene::SceneError {
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes) in files {
        std::fs::write(dir.path().join(name), bytes).unwrap();
    }
    let text = edit("    ],\n)", &format!("        {mesh}\n    ],\n)"));
    let path = dir.path().join("x.ron");
    std::fs::write(&path, text).unwrap();
    let e = load(&path).expect_err("the mesh is rejected");
    assert_eq!(e.file, path);
    assert_eq!(e.line(), Some(26), "{e}");
    e
}

const QUAD: &[u8] = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";

#[test]
fn mesh_file_missing() {
    let e = load_with_mesh(r#"Mesh(path: "nowhere.obj", material: "red"),"#, &[]);
    assert_eq!(e.kind, ErrorKind::Mesh);
    let text = e.to_string();
    assert!(
        text.contains("objects[3] (Mesh): path \"nowhere.obj\" cannot be loaded"),
        "{text}"
    );
    assert!(text.contains("nowhere.obj: cannot read the file"), "{text}");
}

#[test]
fn mesh_path_is_a_directory() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("meshes")).unwrap();
    let text = edit(
        "    ],\n)",
        "        Mesh(path: \"meshes\", material: \"red\"),\n    ],\n)",
    );
    let path = dir.path().join("x.ron");
    std::fs::write(&path, text).unwrap();
    let e = load(&path).unwrap_err();
    assert_eq!(e.line(), Some(26));
    assert!(e.to_string().contains("is a directory"), "{e}");
}

#[test]
fn malformed_mesh_names_the_mesh_line() {
    let e = load_with_mesh(
        r#"Mesh(name: "bad", path: "broken.obj", material: "red"),"#,
        &[("broken.obj", b"v 0 0 0\nv 1 0 0\nf 1 2 7\n")],
    );
    let text = e.to_string();
    assert!(
        text.contains("objects[3] (Mesh \"bad\"): path \"broken.obj\" cannot be loaded"),
        "{text}"
    );
    assert!(
        text.ends_with(
            "broken.obj:3: vertex index 7 is out of range: 2 vertices defined before this line"
        ),
        "{text}"
    );
}

#[test]
fn mesh_with_nan_vertex() {
    let e = load_with_mesh(
        r#"Mesh(path: "nan.obj", material: "red"),"#,
        &[("nan.obj", b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n")],
    );
    assert!(
        e.to_string()
            .contains("nan.obj:2: the vertex [NaN, 0, 0] is not finite"),
        "{e}"
    );
}

#[test]
fn empty_mesh() {
    let e = load_with_mesh(
        r#"Mesh(path: "empty.obj", material: "red"),"#,
        &[("empty.obj", b"")],
    );
    assert!(e.to_string().contains("has no faces"), "{e}");
}

#[test]
fn mesh_scale_must_be_positive() {
    let e = load_with_mesh(
        r#"Mesh(path: "quad.obj", material: "red", transform: (scale: 0.0)),"#,
        &[("quad.obj", QUAD)],
    );
    assert_eq!(e.kind, ErrorKind::Invalid);
    assert!(
        e.to_string()
            .contains("objects[3] (Mesh): transform.scale must be > 0, got 0"),
        "{e}"
    );
}

#[test]
fn mesh_translate_must_be_finite() {
    let e = load_with_mesh(
        r#"Mesh(path: "quad.obj", material: "red", transform: (translate: (0, NaN, 0))),"#,
        &[("quad.obj", QUAD)],
    );
    assert!(
        e.to_string().contains("transform.translate must be finite"),
        "{e}"
    );
}

#[test]
fn mesh_path_must_not_be_empty() {
    let e = load_with_mesh(r#"Mesh(path: "", material: "red"),"#, &[]);
    assert!(e.to_string().contains("path must not be empty"), "{e}");
}

#[test]
fn mesh_with_an_unknown_material_is_rejected_before_loading() {
    // The mesh file does not exist, but the material error comes first.
    let e = load_with_mesh(r#"Mesh(path: "nowhere.obj", material: "steel"),"#, &[]);
    assert_eq!(e.kind, ErrorKind::Invalid);
    assert!(e.to_string().contains("material \"steel\""), "{e}");
}

#[test]
fn a_mesh_error_line_points_at_the_mesh_even_with_multi_line_objects() {
    let dir = tempfile::tempdir().unwrap();
    let text = edit(
        "    ],\n)",
        "        Mesh(\n            name: \"m\",\n            path: \"gone.obj\",\n            material: \"red\",\n        ),\n    ],\n)",
    );
    let path = dir.path().join("x.ron");
    std::fs::write(&path, text).unwrap();
    let e = load(&path).unwrap_err();
    // The `path:` field is on line 28.
    assert_eq!(
        e.location,
        Some(Location {
            line: 28,
            column: 19
        }),
        "{e}"
    );
}

// --- files and limits -------------------------------------------------------------------

#[test]
fn scene_file_missing() {
    let e = load(Path::new("/nonexistent/scene.ron")).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Io);
    assert!(
        e.to_string()
            .starts_with("/nonexistent/scene.ron: cannot read the file"),
        "{e}"
    );
}

#[test]
fn scene_path_is_a_directory() {
    let dir = tempfile::tempdir().unwrap();
    let e = load(dir.path()).unwrap_err();
    assert!(
        e.to_string().ends_with(": is a directory, not a file"),
        "{e}"
    );
}

#[test]
fn scene_file_too_large() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("huge.ron");
    let file = std::fs::File::create(&path).unwrap();
    file.set_len(lumen_scene::MAX_SCENE_BYTES + 1).unwrap(); // sparse: nothing is written
    let e = load(&path).unwrap_err();
    assert_eq!(e.kind, ErrorKind::TooLarge);
    assert!(
        e.to_string()
            .contains("67108865 bytes, more than the limit of 67108864"),
        "{e}"
    );
}

#[test]
fn scene_file_not_utf8() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("x.ron");
    let mut bytes = GOOD.as_bytes().to_vec();
    let at = GOOD.find("fov_y").unwrap();
    bytes[at] = 0xff;
    std::fs::write(&path, bytes).unwrap();
    let e = load(&path).unwrap_err();
    assert_eq!(e.location, Some(Location { line: 7, column: 9 }), "{e}");
    assert!(e.to_string().contains("not UTF-8"), "{e}");
}

#[test]
fn garbage_never_panics() {
    let samples = [
        "", "(", "Scene", "Scene(", "Scene()", "[[[[[[[[[[", "\"", "/*", "Scene(camera: 5)",
        "Scene(objects: [], camera: (eye: (0,0,0), look_at: (0,0,1), fov_y: 1, width: 1, height: 1))",
        "\u{0}\u{1}\u{2}", "r#\"", "Scene(objects: [Sphere(radius: 1e999999)])",
    ];
    for text in samples {
        let _ = parse(text, Path::new("g.ron"));
    }
    let deep = format!("Scene(objects: {}", "[".repeat(100_000));
    let e = parse(&deep, Path::new("g.ron")).unwrap_err();
    assert!(e.line().is_some());
    // Every prefix of the good scene is rejected or accepted, never a panic.
    for end in (0..GOOD.len()).filter(|&i| GOOD.is_char_boundary(i)) {
        let _ = parse(&GOOD[..end], Path::new("g.ron"));
    }
}

#[test]
fn degenerate_triangle_is_accepted() {
    let text = edit("b: (1.0, 0.0, 0.0)", "b: (0.0, 0.0, 0.0)");
    assert!(parse_text(&text).is_ok());
}
