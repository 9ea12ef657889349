//! The debugging views through the binary: `lumen probe --json`, `lumen debug` and `--aov`.

use crate::util::{lumen, render_cli, scene, tmp};

#[test]
fn probe_json_from_the_cli_matches_the_exr() {
    let dir = tmp();
    let exr = dir.path().join("spot.exr");
    let s = scene("spot.ron");
    let s = s.to_str().unwrap();
    let r = lumen(&["render", s, "-o", exr.to_str().unwrap(), "-q"]);
    assert!(r.status.success());
    let image = image::open(&exr).unwrap().to_rgb32f();
    for (i, j) in [(160, 120), (10, 200), (250, 60)] {
        let out = lumen(&["probe", s, "--pixel", &format!("{i},{j}"), "--json"]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("valid JSON");
        let value: Vec<f32> = json["value"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap() as f32)
            .collect();
        assert_eq!(value, image.get_pixel(i, j).0.to_vec(), "pixel ({i}, {j})");
        assert_eq!(json["lights"][0]["kind"], "spot");
        assert!(json["lights"][0]["SP"].is_number());
    }
}

#[test]
fn debug_and_aov_commands_write_their_files() {
    let dir = tmp();
    let s = scene("showcase.ron");
    let s = s.to_str().unwrap();
    let dbg = dir.path().join("dbg.png");
    let r = lumen(&[
        "debug",
        s,
        "-o",
        dbg.to_str().unwrap(),
        "--width",
        "160",
        "--height",
        "90",
        "--spacing",
        "40",
        "--lights",
        "sun,2",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(image::open(&dbg).unwrap().to_rgb8().dimensions(), (160, 90));
    let r = lumen(&[
        "debug",
        s,
        "-o",
        dbg.to_str().unwrap(),
        "--lights",
        "nosuch",
    ]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("no light is named \"nosuch\""));
    let out = dir.path().join("b.png");
    let r = render_cli(
        std::path::Path::new(s),
        &out,
        &[
            "--width",
            "64",
            "--height",
            "36",
            "-q",
            "--aov",
            "diffuse,normal,object",
            "--aov-per-light",
        ],
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    for f in [
        "b.diffuse.exr",
        "b.diffuse.png",
        "b.normal.png",
        "b.object.png",
        "b.diffuse.L0.exr",
        "b.diffuse.L2.png",
    ] {
        assert!(dir.path().join(f).exists(), "{f}");
    }
    let r = lumen(&["render", s, "-o", out.to_str().unwrap(), "--aov", "glow"]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("unknown AOV"));
}
