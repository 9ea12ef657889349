//! The course's `.ray` scenes through the real binary: render, convert, warnings, --strict.

use std::path::Path;

use crate::util::{lumen, render_cli, tmp};

const SCENE: &str = "#version HMCCS155FALL2005
// one emissive sphere straight ahead, and a box lumen cannot draw
#background 0 0 1
#camera 0 0 5  0 0 -1  0 1 0  20
#material -n glow -- 0 0 0  0 0 0  0 0 0  1 1 0  0 0  1
#sphere -n ball -m glow -- 0 0 0 1
#box -n crate -m glow -- 0 0 0 1 1 1
#rayfile_end
";

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn write_scene(dir: &Path) -> String {
    let path = dir.join("glow.ray");
    std::fs::write(&path, SCENE).unwrap();
    path.to_str().unwrap().to_string()
}

#[test]
fn a_ray_file_renders_at_640x480_unless_told_and_reports_what_it_skips() {
    let dir = tmp();
    let s = write_scene(dir.path());
    let png = dir.path().join("glow.png");
    let out = lumen(&["render", &s, "-o", png.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains(&format!(
            "lumen: warning: {s}:7:1: #box \"crate\": boxes are outside lumen's model (skipped)"
        )),
        "{}",
        stderr(&out)
    );
    let image = image::open(&png).unwrap().to_rgb8();
    assert_eq!(image.dimensions(), (640, 480));
    // The centre sees the emissive sphere (1, 1, 0); the corner the background (0, 0, 1).
    assert_eq!(image.get_pixel(320, 240).0, [255, 255, 0]);
    assert_eq!(image.get_pixel(0, 0).0, [0, 0, 255]);

    // --quiet: no warnings either.
    let out = render_cli(
        std::path::Path::new(&s),
        &png,
        &["--quiet", "--width", "4", "--height", "4"],
    );
    assert!(
        out.status.success() && out.stderr.is_empty(),
        "{}",
        stderr(&out)
    );
    let small = dir.path().join("small.png");

    let out = render_cli(
        std::path::Path::new(&s),
        &small,
        &["--width", "8", "--height", "6", "--quiet"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(image::open(&small).unwrap().to_rgb8().dimensions(), (8, 6));
}

#[test]
fn strict_refuses_unsupported_features() {
    let dir = tmp();
    let s = write_scene(dir.path());
    let out = render_cli(
        std::path::Path::new(&s),
        &dir.path().join("x.png"),
        &["--strict"],
    );
    assert!(!out.status.success());
    assert!(
        stderr(&out).starts_with(&format!("lumen: error: {s}:7:1: #box \"crate\": boxes")),
        "{}",
        stderr(&out)
    );
}

#[test]
fn convert_writes_a_ron_scene_that_loads_to_the_same_scene() {
    let dir = tmp();
    let s = write_scene(dir.path());
    let ron = dir.path().join("glow.ron");
    let out = lumen(&["convert", &s, "-o", ron.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let from_ron = lumen_scene::load(&ron).unwrap();
    let ray = lumen_rayfile::load(Path::new(&s), lumen_rayfile::Options::default()).unwrap();
    assert_eq!(
        from_ron,
        lumen_scene::check(&ray.scene, Path::new(&s)).unwrap()
    );
    assert_eq!(from_ron.camera.fov_y, 40.0, "twice the half angle");
    assert_eq!(from_ron.objects.len(), 1);
    // A syntax error carries file:line:column.
    let bad = dir.path().join("bad.ray");
    std::fs::write(
        &bad,
        "#version HMCCS155FALL2005\n#sphere -m m -- 0 0 zero 1\n",
    )
    .unwrap();
    let out = lumen(&[
        "convert",
        bad.to_str().unwrap(),
        "-o",
        ron.to_str().unwrap(),
    ]);
    assert!(
        stderr(&out).contains("bad.ray:2:21: #sphere: expected a number, got \"zero\""),
        "{}",
        stderr(&out)
    );
}
