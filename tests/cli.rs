//! The `lumen` binary: rendering, output files, determinism and bad input.

use std::path::Path;

use crate::util::{lumen, render_cli, scene, tmp};

fn read_png(path: &Path) -> image::RgbImage {
    image::open(path).expect("a PNG").to_rgb8()
}

fn read_exr(path: &Path) -> image::Rgb32FImage {
    image::open(path).expect("an EXR").to_rgb32f()
}

fn ok(out: &std::process::Output) {
    assert!(
        out.status.success(),
        "lumen failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn render_writes_png_and_exr_and_the_png_is_the_clamped_exr() {
    let dir = tmp();
    let png = dir.path().join("point.png");
    let exr = dir.path().join("point.exr");
    let s = scene("point.ron");
    ok(&render_cli(&s, &png, &["--quiet"]));
    ok(&render_cli(&s, &exr, &["--quiet"]));
    let (p, e) = (read_png(&png), read_exr(&exr));
    assert_eq!(p.dimensions(), (320, 240));
    assert_eq!(p.dimensions(), e.dimensions());
    let mut above_one = 0;
    for (pp, ep) in p.pixels().zip(e.pixels()) {
        for c in 0..3 {
            let x = ep.0[c];
            above_one += (x > 1.0) as usize;
            let want = (255.0 * x.clamp(0.0, 1.0)).round() as u8;
            assert_eq!(pp.0[c], want, "EXR {x} -> PNG {}", pp.0[c]);
        }
    }
    // The pool of light under the bulb exceeds 1 (1.25 at its centre): EXR keeps it.
    assert!(above_one > 0);
}

#[test]
fn exr_holds_the_rendered_values_exactly() {
    let dir = tmp();
    let exr = dir.path().join("spot.exr");
    let s = scene("spot.ron");
    ok(&render_cli(&s, &exr, &["--quiet"]));
    let mut world = crate::util::world_of(&s);
    let frame = crate::util::render(&mut world);
    let e = read_exr(&exr);
    for (p, q) in frame.pixels.iter().zip(e.pixels()) {
        assert_eq!(p.to_array(), q.0);
    }
}

#[test]
fn same_bytes_for_any_thread_count() {
    let dir = tmp();
    let s = scene("showcase.ron");
    let mut outputs = Vec::new();
    for threads in ["1", "2", "3"] {
        for ext in ["png", "exr"] {
            let out = dir.path().join(format!("t{threads}.{ext}"));
            ok(&render_cli(
                &s,
                &out,
                &[
                    "--threads",
                    threads,
                    "--width",
                    "160",
                    "--height",
                    "90",
                    "--quiet",
                ],
            ));
            outputs.push((ext, std::fs::read(&out).unwrap()));
        }
    }
    for ext in ["png", "exr"] {
        let bytes: Vec<&Vec<u8>> = outputs
            .iter()
            .filter(|(e, _)| *e == ext)
            .map(|(_, b)| b)
            .collect();
        assert!(
            bytes.windows(2).all(|w| w[0] == w[1]),
            "{ext} differs between thread counts"
        );
    }
}

#[test]
fn width_and_height_override_the_camera() {
    let dir = tmp();
    let out = dir.path().join("small.png");
    let s = scene("directional.ron");
    ok(&render_cli(
        &s,
        &out,
        &["--width", "33", "--height", "21", "-q"],
    ));
    assert_eq!(read_png(&out).dimensions(), (33, 21));
}

#[test]
fn check_accepts_every_shipped_scene() {
    for name in crate::util::SHIPPED_RON {
        let out = lumen(&["check", scene(name).to_str().unwrap()]);
        ok(&out);
        assert!(String::from_utf8_lossy(&out.stdout).contains("ok"));
    }
}

#[test]
fn an_unknown_output_extension_is_refused_before_rendering() {
    let dir = tmp();
    let out = dir.path().join("x.jpg");
    let r = render_cli(&scene("spot.ron"), &out, &[]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("unknown image format"));
    assert!(!out.exists());
}

#[test]
fn a_failed_render_keeps_the_earlier_file() {
    let dir = tmp();
    let out = dir.path().join("keep.png");
    std::fs::write(&out, b"earlier").unwrap();
    let bad = dir.path().join("bad.ron");
    std::fs::write(&bad, "Scene(").unwrap();
    let r = lumen(&["render", bad.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert!(!r.status.success());
    assert_eq!(std::fs::read(&out).unwrap(), b"earlier");
    // And nothing else was left in the folder.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
}

#[test]
fn a_missing_output_folder_is_a_clear_error() {
    let dir = tmp();
    let out = dir.path().join("no").join("such").join("x.png");
    let r = render_cli(&scene("spot.ron"), &out, &["-q"]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("folder does not exist"));
}

/// A valid scene, line by line, that each bad-input case edits.
const GOOD: &str = r#"Scene(
    camera: (
        eye: (0.0, 1.0, 5.0),
        look_at: (0.0, 0.0, 0.0),
        fov_y: 40.0,
        width: 8,
        height: 6,
    ),
    materials: {
        "red": (diffuse: (0.8, 0.1, 0.1)),
    },
    lights: [
        Point(position: (0.0, 3.0, 0.0), color: (1.0, 1.0, 1.0)),
    ],
    objects: [
        Sphere(name: "ball", center: (0.0, 0.5, 0.0), radius: 0.5, material: "red"),
        Plane(point: (0.0, 0.0, 0.0), normal: (0.0, 1.0, 0.0), material: "red"),
    ],
)
"#;

/// One case of section 5: what to replace in GOOD, the fragment the message must contain,
/// and the line it must name (None where the problem has no line, such as a missing file).
struct Bad {
    rule: &'static str,
    from: &'static str,
    to: &'static str,
    fragment: &'static str,
    line: Option<usize>,
}

const BAD: &[Bad] = &[
    Bad {
        rule: "syntax error",
        from: "fov_y: 40.0,",
        to: "fov_y: 40.0,,",
        fragment: "",
        line: Some(5),
    },
    Bad {
        rule: "unknown field",
        from: "radius: 0.5,",
        to: "radius: 0.5, radus: 1.0,",
        fragment: "radus",
        line: Some(16),
    },
    Bad {
        rule: "missing field",
        from: "        fov_y: 40.0,\n",
        to: "",
        fragment: "fov_y",
        line: None,
    },
    Bad {
        rule: "wrong type",
        from: "width: 8,",
        to: "width: \"eight\",",
        fragment: "width",
        line: Some(6),
    },
    Bad {
        rule: "NaN number",
        from: "radius: 0.5",
        to: "radius: NaN",
        fragment: "radius",
        line: Some(16),
    },
    Bad {
        rule: "infinite number",
        from: "eye: (0.0, 1.0, 5.0)",
        to: "eye: (0.0, inf, 5.0)",
        fragment: "eye",
        line: Some(3),
    },
    Bad {
        rule: "zero-length vector",
        from: "normal: (0.0, 1.0, 0.0)",
        to: "normal: (0.0, 0.0, 0.0)",
        fragment: "normal",
        line: Some(17),
    },
    Bad {
        rule: "out-of-range value",
        from: "radius: 0.5",
        to: "radius: -1.0",
        fragment: "radius",
        line: Some(16),
    },
    Bad {
        rule: "out-of-range fov",
        from: "fov_y: 40.0",
        to: "fov_y: 180.0",
        fragment: "fov_y",
        line: Some(5),
    },
    Bad {
        rule: "unknown material",
        from: "radius: 0.5, material: \"red\"",
        to: "radius: 0.5, material: \"blue\"",
        fragment: "blue",
        line: Some(16),
    },
    Bad {
        rule: "unreadable mesh",
        from: "        Plane(",
        to: "        Mesh(path: \"nowhere.obj\", material: \"red\"),\n        Plane(",
        fragment: "nowhere.obj",
        line: Some(17),
    },
    Bad {
        rule: "malformed mesh",
        from: "        Plane(",
        to: "        Mesh(path: \"broken.obj\", material: \"red\"),\n        Plane(",
        fragment: "broken.obj",
        line: Some(17),
    },
    Bad {
        rule: "image too large",
        from: "width: 8,",
        to: "width: 100000,",
        fragment: "width",
        line: Some(6),
    },
];

#[test]
fn every_bad_input_rule_is_refused_with_its_message_and_no_output() {
    let dir = tmp();
    std::fs::write(dir.path().join("broken.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 7\n").unwrap();
    let mut failures = Vec::new();
    for case in BAD {
        assert!(
            GOOD.contains(case.from),
            "{}: the edit does not apply",
            case.rule
        );
        let text = GOOD.replacen(case.from, case.to, 1);
        let path = dir.path().join("bad.ron");
        std::fs::write(&path, &text).unwrap();
        let out = dir.path().join("out.png");
        for command in ["render", "check"] {
            let mut args = vec![command, path.to_str().unwrap()];
            if command == "render" {
                args.extend(["-o", out.to_str().unwrap()]);
            }
            let r = lumen(&args);
            let err = String::from_utf8_lossy(&r.stderr).into_owned();
            let mut problems = Vec::new();
            if r.status.success() {
                problems.push("exit status 0".to_string());
            }
            if !err.contains(case.fragment) {
                problems.push(format!("no {:?}", case.fragment));
            }
            if !err.contains("bad.ron") {
                problems.push("no file name".into());
            }
            if let Some(line) = case.line {
                if !err.contains(&format!("bad.ron:{line}:")) {
                    problems.push(format!("no line {line}"));
                }
            }
            if err.contains("panicked") || err.contains("RUST_BACKTRACE") {
                problems.push("a panic".into());
            }
            if out.exists() {
                problems.push("an output file".into());
            }
            if !problems.is_empty() {
                failures.push(format!(
                    "{} ({command}): {}: {err}",
                    case.rule,
                    problems.join(", ")
                ));
            }
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

/// Every subcommand's SCENE argument says which formats it reads.
#[test]
fn every_scene_argument_names_the_three_formats() {
    for command in ["render", "debug", "probe", "convert", "check"] {
        let out = lumen(&[command, "--help"]);
        ok(&out);
        let help = String::from_utf8_lossy(&out.stdout);
        let (_, after) = help
            .split_once("<SCENE>")
            .unwrap_or_else(|| panic!("`lumen {command} --help` has no <SCENE>:\n{help}"));
        // The argument's description follows `<SCENE>` in the Arguments section (the second
        // mention; the first is the usage line), on its line or, in the long help, the next.
        let (_, args) = after.split_once("<SCENE>").unwrap_or(("", after));
        let line = args
            .lines()
            .map(str::trim)
            .find(|l| !l.is_empty())
            .unwrap_or("");
        for ext in [".ron", ".rhai", ".ray"] {
            assert!(
                line.contains(ext),
                "`lumen {command} --help`: {line:?} lacks {ext}"
            );
        }
    }
}

/// Built from a git checkout, `--version` names the commit: a prefix of at least 7 hex digits
/// of the full hash `git rev-parse HEAD` gives, read independently here.
#[test]
fn version_names_the_head_commit() {
    let root = crate::util::root();
    let head = std::process::Command::new("git")
        .args(["rev-parse", "HEAD"])
        .current_dir(&root)
        .output();
    let head = match head {
        Ok(out) if root.join(".git").exists() && out.status.success() => {
            String::from_utf8_lossy(&out.stdout).trim().to_string()
        }
        // Not a git checkout (or no git): the version is the plain package version.
        _ => {
            let out = lumen(&["--version"]);
            ok(&out);
            let version = String::from_utf8_lossy(&out.stdout);
            assert!(version.starts_with(concat!("lumen ", env!("CARGO_PKG_VERSION"))));
            return;
        }
    };
    let out = lumen(&["--version"]);
    ok(&out);
    let version = String::from_utf8_lossy(&out.stdout);
    assert!(
        version.starts_with(concat!("lumen ", env!("CARGO_PKG_VERSION"), " (")),
        "{version:?}"
    );
    let named = version
        .split(|c: char| !c.is_ascii_hexdigit())
        .any(|word| word.len() >= 7 && head.starts_with(word));
    assert!(named, "{version:?} does not name HEAD {head}");
}
