//! Rhai scripts through the real binary: the shipped script, -D, errors, limits and
//! animation with --frames.

use std::path::Path;

use crate::util::{lumen, render_cli, scene, tmp};

fn ok(out: &std::process::Output) {
    assert!(
        out.status.success(),
        "lumen failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

/// A 4x2 image whose background's red channel is `red` (an expression of the script).
fn background_script(red: &str) -> String {
    format!(
        "camera(#{{ eye: [0, 0, 5], look_at: [0, 0, 0], fov_y: 40, width: 4, height: 2 }});\n\
         background([{red}, 0, 0]);\n"
    )
}

#[test]
fn the_shipped_script_has_the_objects_of_its_loop_and_renders() {
    let path = scene("spheres.rhai");
    let params = lumen_script::Params::parse(&["count=5"]).unwrap();
    let file = lumen_script::load(&path, &params, 0).unwrap();
    let mut world = lumen_scene::check(&file, &path).unwrap().to_world();
    let shapes = world.query::<&lumen_scene::Shape>().iter(&world).count();
    assert_eq!(shapes, 2 + 5, "floor, centre and 5 ring spheres");

    let dir = tmp();
    let out = dir.path().join("spheres.png");
    ok(&render_cli(
        &path,
        &out,
        &[
            "--width", "64", "--height", "48", "-D", "count=5", "--quiet",
        ],
    ));
    let image = image::open(&out).unwrap().to_rgb8();
    assert_eq!(image.dimensions(), (64, 48));
}

#[test]
fn defines_reach_the_script() {
    let dir = tmp();
    let s = write(dir.path(), "bg.rhai", &background_script("red"));
    let out = dir.path().join("bg.png");
    ok(&render_cli(
        std::path::Path::new(&s),
        &out,
        &["-D", "red=0.2", "--quiet"],
    ));
    // round(255 * 0.2) = 51 everywhere.
    let image = image::open(&out).unwrap().to_rgb8();
    assert!(image.pixels().all(|p| p.0 == [51, 0, 0]));
    // An undefined name is an error with its position; -D on a RON scene is refused.
    let missing = lumen(&["render", &s, "-o", out.to_str().unwrap()]);
    assert!(!missing.status.success());
    assert!(
        stderr(&missing).contains("bg.rhai:2:13: "),
        "{}",
        stderr(&missing)
    );
    let ron = render_cli(&scene("point.ron"), &out, &["-D", "a=1"]);
    assert!(
        stderr(&ron).contains("-D parameters are for .rhai scripts only"),
        "{}",
        stderr(&ron)
    );
    // `check` takes -D too.
    let checked = lumen(&["check", &s, "-D", "red=1"]);
    assert!(checked.status.success(), "{}", stderr(&checked));
    assert!(String::from_utf8_lossy(&checked.stdout).contains("ok: 0 objects"));
    let bad = lumen(&["render", &s, "-o", out.to_str().unwrap(), "-D", "red"]);

    assert!(
        stderr(&bad).contains("not of the form name=value"),
        "{}",
        stderr(&bad)
    );
}

#[test]
fn errors_carry_line_and_column() {
    let dir = tmp();
    let s = write(dir.path(), "bad.rhai", "let a = 1;\nlet b = a +;\n");
    let out = render_cli(std::path::Path::new(&s), &dir.path().join("x.png"), &[]);
    assert!(!out.status.success());
    let e = stderr(&out);
    assert!(e.starts_with(&format!("lumen: error: {s}:2:12: ")), "{e}");
}

#[test]
fn a_runaway_script_is_stopped() {
    let dir = tmp();
    let s = write(
        dir.path(),
        "loop.rhai",
        "let n = 0;\nwhile true { n += 1; }\n",
    );
    let out = lumen(&["check", &s]);
    assert!(!out.status.success());
    let e = stderr(&out);
    assert!(
        e.contains("loop.rhai:2:") && e.contains("stopped after 50000000 operations"),
        "{e}"
    );
    let s = write(
        dir.path(),
        "grow.rhai",
        "let s = \"ab\";\nloop { s += s; }\n",
    );
    let e = stderr(&lumen(&["check", &s]));
    assert!(e.contains("exceeds the script's size limit"), "{e}");
}

#[test]
fn frames_are_numbered_and_read_the_frame() {
    let dir = tmp();
    let s = write(dir.path(), "anim.rhai", &background_script("frame * 0.2"));
    let out = dir.path().join("out.png");
    // Sequential (1 thread) and side by side (3 threads for 3 frames) give the same files.
    for threads in ["1", "3"] {
        ok(&render_cli(
            std::path::Path::new(&s),
            &out,
            &["--frames", "1..3", "--threads", threads, "--quiet"],
        ));
        for (frame, red) in [(1, 51), (2, 102), (3, 153)] {
            let path = dir.path().join(format!("out_{frame:04}.png"));
            let image = image::open(&path).unwrap().to_rgb8();
            assert!(image.pixels().all(|p| p.0 == [red, 0, 0]), "frame {frame}");
            std::fs::remove_file(&path).unwrap();
        }
        assert!(!out.exists());
        assert!(!dir.path().join("out_0000.png").exists());
        assert!(!dir.path().join("out_0004.png").exists());
    }
}

#[test]
fn frames_differ_when_the_script_moves_an_object() {
    let dir = tmp();
    let text =
        "camera(#{ eye: [0, 0, 5], look_at: [0, 0, 0], fov_y: 40, width: 16, height: 8 });\n\
                material(\"white\", #{ emission: [1, 1, 1] });\n\
                sphere(#{ center: [frame - 1.0, 0, 0], radius: 0.5, material: \"white\" });\n";
    let s = write(dir.path(), "move.rhai", text);
    let out = dir.path().join("m.png");
    ok(&render_cli(
        std::path::Path::new(&s),
        &out,
        &["--frames", "0..2", "--quiet"],
    ));
    let images: Vec<_> = (0..3)
        .map(|f| {
            image::open(dir.path().join(format!("m_{f:04}.png")))
                .unwrap()
                .to_rgb8()
        })
        .collect();
    assert_ne!(images[0], images[1]);
    assert_ne!(images[1], images[2]);
    // Frame 1 has the sphere at the origin: the centre pixels are lit, the corners are not.
    assert_eq!(images[1].get_pixel(8, 4).0, [255, 255, 255]);
    assert_eq!(images[1].get_pixel(0, 0).0, [0, 0, 0]);
    // Frame 0 has it at x = -1: left of the centre.
    assert_eq!(images[0].get_pixel(8, 4).0, [0, 0, 0]);
}
