//! The edit and probe API through the real server, against values found independently: the
//! file with the same change rendered by `lumen render`, an analytic ray-sphere intersection.

use std::time::Duration;

use serde_json::Value;

use super::{cli_png, counts, scene_dir, showcase_text, Served};
use crate::util::{lumen, root};

#[test]
fn every_light_and_camera_field_edits_like_the_file_and_bad_values_change_nothing() {
    let s = Served::start();
    let mut text = showcase_text();
    let mut state = s.state();
    // (edit, the file text it stands for, whether it is a camera edit)
    let edits = [
        (
            r#"{"light": 1, "field": "position", "value": [1.0, 1.5, -2.0]}"#,
            "position: (1.4, 1.2, -2.8)",
            "position: (1.0, 1.5, -2.0)",
            false,
        ),
        (
            r#"{"light": "lamp", "field": "color", "value": [0.5, 1.0, 0.2]}"#,
            "color: (1.6, 1.5, 1.3)",
            "color: (0.5, 1.0, 0.2)",
            false,
        ),
        (
            r#"{"light": "lamp", "field": "attenuation", "value": [1.0, 0.1, 0.02]}"#,
            "attenuation: (1.0, 0.0, 0.08)",
            "attenuation: (1.0, 0.1, 0.02)",
            false,
        ),
        (
            r#"{"light": 2, "field": "direction", "value": [0.2, -1.0, -0.1]}"#,
            "direction: (0.1, -1.0, -0.25)",
            "direction: (0.2, -1.0, -0.1)",
            false,
        ),
        (
            r#"{"light": "spot", "field": "cutoff", "value": 30}"#,
            "cutoff: 22.0",
            "cutoff: 30.0",
            false,
        ),
        (
            r#"{"light": 2, "field": "drop_off", "value": 2.0}"#,
            "drop_off: 0.04",
            "drop_off: 2.0",
            false,
        ),
        (
            r#"{"light": "sun", "field": "direction", "value": [-0.3, -1.0, -0.6]}"#,
            "direction: (-0.6, -1.0, -0.5)",
            "direction: (-0.3, -1.0, -0.6)",
            false,
        ),
        (
            r#"{"camera": "eye", "value": [0.5, 2.5, 7.0]}"#,
            "eye: (0.0, 2.2, 7.5)",
            "eye: (0.5, 2.5, 7.0)",
            true,
        ),
        (
            r#"{"camera": "look_at", "value": [0.2, 0.6, 0.0]}"#,
            "look_at: (0.0, 0.7, 0.0),",
            "look_at: (0.2, 0.6, 0.0),",
            true,
        ),
        (
            r#"{"camera": "up", "value": [0.1, 1.0, 0.0]}"#,
            "look_at: (0.2, 0.6, 0.0),",
            "look_at: (0.2, 0.6, 0.0), up: (0.1, 1.0, 0.0),",
            true,
        ),
        (
            r#"{"camera": "fov_y", "value": 45}"#,
            "fov_y: 38.0",
            "fov_y: 45.0",
            true,
        ),
    ];
    for (json, from, to, camera) in edits {
        assert!(text.contains(from), "{from}");
        text = text.replacen(from, to, 1);
        let before = counts(&state);
        let r = s.edit(json);
        assert_eq!(r.status, 202, "{json}: {}", r.text());
        state = s.wait(|st| st["generation"].as_u64() > state["generation"].as_u64());
        // Only the lights, or only the camera, were rebuilt.
        let mut want = before;
        want[if camera { 3 } else { 2 }] += 1;
        assert_eq!(counts(&state), want, "{json}");
        // The image is the one `lumen render` makes of the file with that change.
        assert!(s.get("/api/image.png").body == cli_png(&text), "{json}");
    }
    assert_eq!(
        state["lights"][1]["position"],
        serde_json::json!([1.0, 1.5, -2.0])
    );

    let image = s.get("/api/image.png").body;
    let refused = [
        (
            r#"{"light": 0, "field": "position", "value": [1, 2, 3]}"#,
            "no position",
        ),
        (
            r#"{"light": "spot", "field": "cutoff", "value": 120}"#,
            "cutoff",
        ),
        (
            r#"{"light": "spot", "field": "drop_off", "value": -1}"#,
            "drop_off",
        ),
        (
            r#"{"light": 1, "field": "color", "value": [1, -1, 0]}"#,
            "color",
        ),
        (
            r#"{"light": 2, "field": "direction", "value": [0, 0, 0]}"#,
            "direction",
        ),
        (
            r#"{"light": 1, "field": "attenuation", "value": [0, 0, 0]}"#,
            "attenuation",
        ),
        (
            r#"{"light": 1, "field": "cutoff", "value": 10}"#,
            "no cutoff",
        ),
        (
            r#"{"light": 1, "field": "position", "value": [1, 1e40, 2]}"#,
            "too large",
        ),
        (
            r#"{"light": 1, "field": "position", "value": [1, "a", 2]}"#,
            "number",
        ),
        (
            r#"{"light": 9, "field": "color", "value": [1, 1, 1]}"#,
            "no light 9",
        ),
        (
            r#"{"light": "nobody", "field": "color", "value": [1, 1, 1]}"#,
            "nobody",
        ),
        (r#"{"camera": "fov_y", "value": 180}"#, "fov_y"),
        (r#"{"camera": "up", "value": [0, 0, 0]}"#, "up"),
        (r#"{"camera": "eye", "value": [0.2, 0.6, 0.0]}"#, "differ"),
        (r#"{"camera": "zoom", "value": 1}"#, "zoom"),
    ];
    for (json, says) in refused {
        let r = s.edit(json);
        assert_eq!(r.status, 400, "{json}: {}", r.text());
        assert!(r.text().contains(says), "{json}: {}", r.text());
        assert_eq!(s.state(), state, "{json} changed the state");
    }
    // Nothing is rendered for them later either.
    std::thread::sleep(Duration::from_millis(500));
    assert_eq!(s.state(), state);
    assert!(s.get("/api/image.png").body == image);
}

#[test]
fn the_probe_s_occluder_point_is_where_the_shadow_ray_meets_the_ball() {
    // directional.ron: the sun falls along (0.866, -0.5, 0); the ball (centre (0, 0.6, 0),
    // radius 0.6) shadows the floor beside it.
    let (dir, _) = scene_dir("");
    let scene = dir.path().join("directional.ron");
    std::fs::copy(crate::util::scene("directional.ron"), &scene).unwrap();
    let s = Served::start_on(dir, scene, &[]);
    let (centre, radius) = ([0.0, 0.6, 0.0], 0.6);
    let mut checked = 0;
    for x in (170..=250).step_by(10) {
        let probe: Value =
            serde_json::from_slice(&s.get(&format!("/api/probe?x={x}&y=150")).body).unwrap();
        let light = &probe["lights"][0];
        if probe["hit"]["object"] != "floor" || light["occluded"] != true {
            continue;
        }
        assert_eq!(light["occluder"], "ball");
        let p: Vec<f64> = (0..3)
            .map(|i| probe["hit"]["P"][i].as_f64().unwrap())
            .collect();
        // From P towards the light: -ld, normalised; the nearer root of |P + t d - c| = r.
        let ld: Vec<f64> = (0..3).map(|i| light["ld"][i].as_f64().unwrap()).collect();
        let len = (ld[0] * ld[0] + ld[1] * ld[1] + ld[2] * ld[2]).sqrt();
        let d: Vec<f64> = ld.iter().map(|v| -v / len).collect();
        let oc: Vec<f64> = (0..3).map(|i| p[i] - centre[i]).collect();
        let b = (0..3).map(|i| oc[i] * d[i]).sum::<f64>();
        let c = (0..3).map(|i| oc[i] * oc[i]).sum::<f64>() - radius * radius;
        let disc = b * b - c;
        assert!(disc > 0.0, "pixel {x}: the segment misses the ball");
        let t = -b - disc.sqrt();
        assert!(t > 0.0);
        for i in 0..3 {
            let want = p[i] + t * d[i];
            let got = light["occluder_point"][i].as_f64().unwrap();
            assert!(
                (got - want).abs() < 1e-4,
                "pixel {x}: {got} against {want} (axis {i})"
            );
        }
        checked += 1;
    }
    assert!(checked >= 4, "only {checked} shadowed floor pixels");
}

/// A GLB's JSON chunk (the first, after the 12-byte header and the chunk's 8-byte head).
fn glb_json(glb: &[u8]) -> Value {
    assert_eq!(&glb[..4], b"glTF", "not a GLB");
    let len = u32::from_le_bytes([glb[12], glb[13], glb[14], glb[15]]) as usize;
    assert_eq!(&glb[16..20], b"JSON");
    serde_json::from_slice(&glb[20..20 + len]).unwrap()
}

/// The translation of the node called `name`.
fn node_translation(gltf: &Value, name: &str) -> Vec<f64> {
    let node = gltf["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|n| n["name"] == name)
        .unwrap_or_else(|| panic!("no node {name:?}"));
    (0..3)
        .map(|i| node["translation"][i].as_f64().unwrap())
        .collect()
}

#[test]
fn scene_glb_is_what_convert_writes_and_follows_the_page_s_edits() {
    let s = Served::start();
    let dir = tempfile::tempdir().unwrap();
    let served = s.get("/api/scene.glb");
    assert_eq!(served.status, 200, "{}", served.text());
    assert_eq!(served.header("content-type"), Some("model/gltf-binary"));
    let convert = |scene: &std::path::Path, out: &str| {
        let out = dir.path().join(out);
        let cli = lumen(&[
            "convert",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(
            cli.status.success(),
            "{}",
            String::from_utf8_lossy(&cli.stderr)
        );
        std::fs::read(out).unwrap()
    };
    assert!(
        served.body == convert(&s.scene, "before.glb"),
        "not convert's bytes"
    );
    let file = dir.path().join("served.glb");
    std::fs::write(&file, &served.body).unwrap();
    crate::gltf_cli::validate(&[file]);
    // The scene's lights, and the blob's triangles (its OBJ's faces).
    let gltf = glb_json(&served.body);
    let lights = &gltf["extensions"]["KHR_lights_punctual"]["lights"];
    let names: Vec<&str> = lights
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["sun", "lamp", "spot"]);
    let faces = std::fs::read_to_string(root().join("scenes/meshes/blob.obj"))
        .unwrap()
        .lines()
        .filter(|l| l.starts_with("f "))
        .count();
    let blob = gltf["meshes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["name"] == "blob")
        .unwrap();
    let indices: u64 = blob["primitives"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            gltf["accessors"][p["indices"].as_u64().unwrap() as usize]["count"]
                .as_u64()
                .unwrap()
        })
        .sum();
    assert_eq!(indices, 3 * faces as u64);
    let near = |a: &[f64], b: [f64; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-6);
    let before = node_translation(&gltf, "lamp");
    assert!(near(&before, [1.4, 1.2, -2.8]), "{before:?}");

    // After an edit of the lamp's position, the glb's lamp node moves there, and the glb is
    // what convert writes of the exported (edited) scene.
    let r = s.edit(r#"{"light": "lamp", "field": "position", "value": [1.0, 1.5, -2.0]}"#);
    assert_eq!(r.status, 202, "{}", r.text());
    let edited = s.get("/api/scene.glb");
    let after = node_translation(&glb_json(&edited.body), "lamp");
    assert!(near(&after, [1.0, 1.5, -2.0]), "{after:?}");
    let export = s.scene.with_file_name("exported.ron");
    std::fs::write(&export, s.get("/api/export.ron").body).unwrap();
    assert!(
        edited.body == convert(&export, "after.glb"),
        "not convert's bytes after the edit"
    );
}
