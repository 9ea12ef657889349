//! Helpers shared by the scene tests.
#![allow(dead_code)]

use std::path::Path;

use lumen_scene::{parse, SceneDesc, SceneError};

/// A valid scene, one thing per line, that the error tests edit.
///
/// Line numbers (used by the tests):
/// 4 eye, 5 look_at, 6 up, 7 fov_y, 8 width, 9 height, 11 background, 12 ambient,
/// 14 "red", 15 "glass", 18 Directional, 19 Point, 20 Spot, 23 Sphere "ball",
/// 24 Plane, 25 Triangle.
pub const GOOD: &str = r#"// a scene for the tests
Scene(
    camera: (
        eye: (0.0, 1.0, 5.0),
        look_at: (0.0, 0.0, 0.0),
        up: (0.0, 1.0, 0.0),
        fov_y: 40.0,
        width: 8,
        height: 6,
    ),
    background: (0.0, 0.0, 0.1),
    ambient: (0.1, 0.1, 0.1),
    materials: {
        "red": (diffuse: (0.8, 0.1, 0.1), k_spec: 0.5),
        "glass": (diffuse: (0.9, 0.9, 0.9), k_trans: 0.5),
    },
    lights: [
        Directional(name: "sun", direction: (0.0, -2.0, 0.0), color: (1.0, 1.0, 1.0)),
        Point(position: (0.0, 3.0, 0.0), color: (1.0, 1.0, 1.0), attenuation: (1.0, 0.0, 0.1)),
        Spot(position: (0.0, 4.0, 0.0), direction: (0.0, -1.0, 0.0), color: (1.0, 1.0, 1.0), cutoff: 30.0, drop_off: 0.1),
    ],
    objects: [
        Sphere(name: "ball", center: (0.0, 0.5, 0.0), radius: 0.5, material: "red"),
        Plane(point: (0.0, 0.0, 0.0), normal: (0.0, 1.0, 0.0), material: "glass"),
        Triangle(a: (0.0, 0.0, 0.0), b: (1.0, 0.0, 0.0), c: (0.0, 1.0, 0.0), material: "red"),
    ],
)
"#;

/// `GOOD` with the first `from` replaced by `to` (which must occur).
pub fn edit(from: &str, to: &str) -> String {
    assert!(GOOD.contains(from), "the edit {from:?} does not apply");
    GOOD.replacen(from, to, 1)
}

/// Parses `text` as `scenes/x.ron`.
pub fn parse_text(text: &str) -> Result<SceneDesc, SceneError> {
    parse(text, Path::new("scenes/x.ron"))
}

/// The error of `GOOD` edited, which must be rejected.
pub fn error_of(from: &str, to: &str) -> SceneError {
    match parse_text(&edit(from, to)) {
        Ok(_) => panic!("the edit {from:?} -> {to:?} was accepted"),
        Err(e) => e,
    }
}

/// Asserts that the message names the file, the line, and every fragment.
pub fn assert_names(e: &SceneError, line: usize, fragments: &[&str]) {
    let text = e.to_string();
    assert!(
        text.starts_with(&format!("scenes/x.ron:{line}:")),
        "{text:?} does not name line {line}"
    );
    for f in fragments {
        assert!(text.contains(f), "{text:?} does not contain {f:?}");
    }
}
