//! The bad-input corpus (`tests/bad/`): every file is refused by the real binary, by both
//! `check` and `render -o`, with its expected message and nothing written.
//!
//! Each `tests/bad/NAME.ron` has a sidecar `NAME.expect`: every non-empty line is a
//! fragment the error message must contain (usually `NAME.ron:LINE:` and the problem).
//! OBJ files the scenes refer to are in `tests/bad/meshes/`. Inputs too big to commit
//! (a mesh or scene over the size limit, a scene over the triangle limit) are generated
//! in a temporary folder by the tests at the end of this file.

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::util::{fuzz_corpus, lumen, render_cli, root, tmp};

/// Text that must never reach the user: panics and `Debug` dumps of Rust values.
const FORBIDDEN: &[&str] = &[
    "panicked",
    "RUST_BACKTRACE",
    "Some(",
    "None",
    "Ok(",
    "Err(",
    "Os {",
    "kind: ",
    "Error {",
    " { ",
];

fn bad_dir() -> PathBuf {
    root().join("tests").join("bad")
}

/// The corpus: `(scene, expected fragments)`, sorted by name.
fn corpus() -> Vec<(PathBuf, Vec<String>)> {
    let mut cases = Vec::new();
    for entry in std::fs::read_dir(bad_dir()).expect("tests/bad exists") {
        let path = entry.expect("a directory entry").path();
        if path.extension().is_some_and(|e| e == "ron") {
            let expect = path.with_extension("expect");
            let text = std::fs::read_to_string(&expect)
                .unwrap_or_else(|e| panic!("{}: {e}", expect.display()));
            let fragments: Vec<String> = text
                .lines()
                .filter(|l| !l.trim().is_empty())
                .map(str::to_string)
                .collect();
            assert!(!fragments.is_empty(), "{} is empty", expect.display());
            cases.push((path, fragments));
        }
    }
    cases.sort();
    cases
}

/// What is wrong with the way `lumen` refused `scene` (empty when it refused it properly).
fn problems(r: &Output, scene: &Path, fragments: &[String], out: Option<&Path>) -> Vec<String> {
    let err = String::from_utf8_lossy(&r.stderr);
    let mut problems = Vec::new();
    if r.status.code() != Some(1) {
        problems.push(format!("exit status {:?}, want 1", r.status.code()));
    }
    if !err.starts_with("lumen: error: ") {
        problems.push("the message does not start with `lumen: error: `".into());
    }
    if err.lines().count() != 1 {
        problems.push(format!("{} lines of message, want 1", err.lines().count()));
    }
    let name = scene.file_name().unwrap().to_string_lossy();
    if !err.contains(&*name) {
        problems.push("no file name".into());
    }
    for f in fragments {
        if !err.contains(f.as_str()) {
            problems.push(format!("no {f:?}"));
        }
    }
    for f in FORBIDDEN {
        if err.contains(f) {
            problems.push(format!("{f:?} in the message"));
        }
    }
    if !r.stdout.is_empty() {
        problems.push("output on stdout".into());
    }
    if let Some(out) = out {
        if out.exists() {
            problems.push("an output file".into());
        }
        let folder = out.parent().unwrap();
        let left: Vec<_> = std::fs::read_dir(folder).unwrap().collect();
        if !left.is_empty() {
            problems.push(format!("{} files left in the output folder", left.len()));
        }
    }
    problems
}

/// Runs `check` and `render -o` on `scene` and collects every problem.
fn refuse(scene: &Path, fragments: &[String], failures: &mut Vec<String>) {
    let out_dir = tmp();
    let out = out_dir.path().join("out.png");
    let s = scene.to_str().unwrap();
    let runs = [
        ("check", lumen(&["check", s]), None),
        (
            "render",
            lumen(&["render", s, "-o", out.to_str().unwrap(), "--quiet"]),
            Some(out.as_path()),
        ),
    ];
    for (command, r, out) in runs {
        let p = problems(&r, scene, fragments, out);
        if !p.is_empty() {
            failures.push(format!(
                "{} ({command}): {}\n    {}",
                scene.display(),
                p.join(", "),
                String::from_utf8_lossy(&r.stderr).trim_end()
            ));
        }
    }
}

#[test]
fn the_corpus_has_every_kind_of_bad_input() {
    let cases = corpus();
    assert!(cases.len() >= 40, "only {} bad inputs", cases.len());
    // Every sidecar belongs to a scene, so none is silently skipped.
    for entry in std::fs::read_dir(bad_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "expect") {
            assert!(
                path.with_extension("ron").exists(),
                "{} has no scene",
                path.display()
            );
        }
    }
    let names: Vec<String> = cases
        .iter()
        .map(|(p, _)| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    for needed in [
        "empty",
        "binary",
        "unclosed_scene",
        "width_is_a_string",
        "unknown_sphere_field",
        "missing_radius",
        "nan_radius",
        "inf_eye",
        "huge_radius",
        "zero_plane_normal",
        "negative_radius",
        "negative_k_spec",
        "cutoff_above_90",
        "unknown_material",
        "mesh_truncated",
        "mesh_index_out_of_range",
        "mesh_nan_vertex",
        "mesh_missing",
        "mesh_is_a_directory",
    ] {
        assert!(names.iter().any(|n| n == needed), "no {needed}.ron");
    }
}

#[test]
fn every_bad_input_file_is_refused_with_its_message_and_nothing_written() {
    let cases = corpus();
    // Two workers: each case runs the binary twice, and the corpus is large.
    let (a, b) = cases.split_at(cases.len() / 2);
    fn run(part: &[(PathBuf, Vec<String>)]) -> Vec<String> {
        let mut failures = Vec::new();
        for (scene, fragments) in part {
            refuse(scene, fragments, &mut failures);
        }
        failures
    }
    let failures = std::thread::scope(|s| {
        let first = s.spawn(|| run(a));
        let mut failures = run(b);
        failures.extend(first.join().unwrap());
        failures
    });
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

/// A scene in `dir` whose objects are `objects` (RON text).
fn scene_with(dir: &Path, objects: &str) -> PathBuf {
    let text = format!(
        r#"Scene(
    camera: (eye: (0, 1, 5), look_at: (0, 0, 0), fov_y: 40, width: 8, height: 6),
    materials: {{ "red": (diffuse: (0.8, 0.1, 0.1)) }},
    objects: [
{objects}
    ],
)
"#
    );
    let path = dir.join("generated.ron");
    std::fs::write(&path, text).unwrap();
    path
}

fn fragments(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

fn refuse_all(scene: &Path, list: &[&str]) {
    let mut failures = Vec::new();
    refuse(scene, &fragments(list), &mut failures);
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn a_mesh_over_the_size_limit_is_refused_without_reading_it() {
    let dir = tmp();
    // A sparse file: one byte over the limit, no disk space used.
    let huge = std::fs::File::create(dir.path().join("huge.obj")).unwrap();
    huge.set_len(lumen_scene::obj::MAX_MESH_BYTES + 1).unwrap();
    drop(huge);
    let scene = scene_with(
        dir.path(),
        r#"        Mesh(path: "huge.obj", material: "red"),"#,
    );
    refuse_all(
        &scene,
        &[
            "generated.ron:5:",
            "objects[0] (Mesh): path \"huge.obj\" cannot be loaded",
            &format!(
                "the file has {} bytes, more than the limit of {}",
                lumen_scene::obj::MAX_MESH_BYTES + 1,
                lumen_scene::obj::MAX_MESH_BYTES
            ),
        ],
    );
}

#[test]
fn a_scene_over_the_size_limit_is_refused_without_reading_it() {
    let dir = tmp();
    let path = dir.path().join("huge.ron");
    let huge = std::fs::File::create(&path).unwrap();
    huge.set_len(lumen_scene::MAX_SCENE_BYTES + 1).unwrap();
    drop(huge);
    refuse_all(
        &path,
        &[&format!(
            "huge.ron: the file has {} bytes, more than the limit of {}",
            lumen_scene::MAX_SCENE_BYTES + 1,
            lumen_scene::MAX_SCENE_BYTES
        )],
    );
}

#[test]
fn a_scene_over_the_triangle_limit_is_refused() {
    // One mesh of 100 000 triangles placed 501 times: 50.1 million triangles, over the
    // limit of 50 million, from a mesh file of under a megabyte.
    let dir = tmp();
    let per_mesh = 100_000;
    let copies = lumen_scene::MAX_TRIANGLES / per_mesh + 1;
    let mut obj = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    obj.push_str(&"f 1 2 3\n".repeat(per_mesh));
    std::fs::write(dir.path().join("many.obj"), obj).unwrap();
    let objects: String = (0..copies)
        .map(|_| "        Mesh(path: \"many.obj\", material: \"red\"),\n")
        .collect();
    let scene = scene_with(dir.path(), &objects);
    refuse_all(
        &scene,
        &[
            &format!("generated.ron:{}:", 5 + copies - 1),
            &format!("objects[{}] (Mesh)", copies - 1),
            &format!(
                "brings the scene over the limit of {} triangles",
                lumen_scene::MAX_TRIANGLES
            ),
        ],
    );
}

#[test]
fn a_missing_scene_and_a_scene_that_is_a_directory_are_refused() {
    let dir = tmp();
    let missing = dir.path().join("missing.ron");
    refuse_all(&missing, &["missing.ron: cannot read the file"]);
    let folder = dir.path().join("folder.ron");
    std::fs::create_dir(&folder).unwrap();
    refuse_all(&folder, &["folder.ron: is a directory, not a file"]);
}

#[test]
fn image_sizes_over_the_limit_on_the_command_line_are_refused_clearly() {
    let dir = tmp();
    let out = dir.path().join("x.png");
    let scene = root().join("scenes").join("spot.ron");
    for (flag, value, message) in [
        (
            "--width",
            "20000",
            "'--width <WIDTH>': 20000 is not in 1..=16384",
        ),
        (
            "--height",
            "16385",
            "'--height <HEIGHT>': 16385 is not in 1..=16384",
        ),
        ("--width", "0", "'--width <WIDTH>': 0 is not in 1..=16384"),
        ("--height", "big", "'--height <HEIGHT>': invalid digit"),
        ("--width", "-3", "unexpected argument '-3'"),
    ] {
        let r = render_cli(&scene, &out, &[flag, value]);
        let err = String::from_utf8_lossy(&r.stderr);
        // clap's usage error: status 2, the flag and the value it refused, and why.
        assert_eq!(r.status.code(), Some(2), "{flag} {value}: {err}");
        assert!(err.contains(message), "{flag} {value}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(!out.exists());
    }
}

/// Checks a fuzzed scene as the fuzz targets do: meshes only from inside `tests/bad/`.
fn parse_fuzzed(text: &str) -> Option<lumen_scene::SceneDesc> {
    let origin = bad_dir().join("fuzz.ron");
    if let Ok(scene) = lumen_scene::format::from_str(text) {
        let outside = scene.objects.iter().any(|o| match o {
            lumen_scene::format::Object::Mesh { path, .. } => {
                let p = Path::new(path);
                p.is_absolute() || p.components().any(|c| c.as_os_str() == "..")
            }
            _ => false,
        });
        if outside {
            return None;
        }
    }
    lumen_scene::parse(text, &origin).ok()
}

#[test]
fn the_fuzz_corpora_replay_without_a_panic() {
    // What the fuzzers found interesting (and any crash they found, once fixed) stays
    // covered by the ordinary test run, on the stable toolchain.
    let mut rendered = 0;
    for (path, bytes) in fuzz_corpus("ron_scene") {
        if let Ok(text) = std::str::from_utf8(&bytes) {
            let name = path.display().to_string();
            let result = std::panic::catch_unwind(|| parse_fuzzed(text).is_some());
            assert!(result.is_ok(), "{name} panics");
        }
    }
    for (path, bytes) in fuzz_corpus("obj") {
        let origin = Path::new("fuzz.obj");
        if let Ok(mesh) = lumen_scene::obj::parse(&bytes, origin, 100_000) {
            let n = mesh.positions.len();
            let valid = mesh.indices.iter().flatten().all(|&i| (i as usize) < n);
            assert!(valid, "{}: an index out of range", path.display());
        }
    }
    for (path, bytes) in fuzz_corpus("ray") {
        let Ok(text) = std::str::from_utf8(&bytes) else {
            continue;
        };
        if ["dev/", "proc/", "sys/", "run/"]
            .iter()
            .any(|d| text.contains(d))
        {
            continue;
        }
        let origin = bad_dir().join("fuzz.ray");
        for strict in [false, true] {
            let options = lumen_rayfile::Options { strict };
            if let Ok(ray) = lumen_rayfile::parse(text, &origin, options) {
                let name = path.display();
                let checked = std::panic::catch_unwind(|| lumen_scene::check(&ray.scene, &origin));
                assert!(checked.is_ok(), "{name}: validation panics");
            }
        }
    }
    for (path, bytes) in fuzz_corpus("gltf") {
        let name = path.display();
        let origin = Path::new("fuzz.glb");
        for strict in [false, true] {
            let options = lumen_gltf::Options {
                strict,
                ..lumen_gltf::Options::default()
            };
            let read =
                std::panic::catch_unwind(|| lumen_gltf::from_slice(&bytes, origin, &options));
            let Ok(Ok(gltf)) = read else {
                assert!(read.is_ok(), "{name}: the reader panics");
                continue;
            };
            let Ok(desc) = lumen_scene::check(&gltf.scene, origin) else {
                continue;
            };
            // What lumen writes of it reads back.
            let glb = lumen_gltf::write(&desc, lumen_gltf::WriteFormat::Glb).unwrap();
            let back = lumen_gltf::from_slice(&glb, origin, &lumen_gltf::Options::default());
            assert!(
                back.is_ok(),
                "{name}: lumen's own file does not read back: {back:?}"
            );
        }
    }
    for (path, bytes) in fuzz_corpus("render_tiny") {
        let Some(desc) = std::str::from_utf8(&bytes).ok().and_then(parse_fuzzed) else {
            continue;
        };
        let mut world = desc.to_world();
        {
            let mut camera = world.resource_mut::<lumen_scene::Camera>();
            camera.width = camera.width.clamp(1, 4);
            camera.height = camera.height.clamp(1, 3);
        }
        lumen_render::run(&mut world);
        if world.get_resource::<lumen_render::RenderError>().is_none() {
            let frame = world.resource::<lumen_render::Frame>();
            let nan = frame.pixels.iter().any(|p| p.is_nan());
            assert!(!nan, "{}: NaN in the image", path.display());
            rendered += 1;
        }
    }
    assert!(rendered > 0, "no valid scene in the render_tiny corpus");
}

#[test]
fn a_mesh_path_that_is_a_fifo_is_refused_without_waiting_for_a_writer() {
    let dir = tmp();
    let fifo = dir.path().join("pipe.obj");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("skipped: mkfifo is not available");
        return;
    }
    let scene = scene_with(
        dir.path(),
        r#"        Mesh(path: "pipe.obj", material: "red"),"#,
    );
    // Opening a FIFO blocks until a writer comes: give lumen 20 s, then fail instead of hanging.
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_lumen"))
        .arg("check")
        .arg(&scene)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut waited = 0;
    while child.try_wait().unwrap().is_none() {
        if waited >= 200 {
            child.kill().unwrap();
            panic!("lumen check waits for a writer on the FIFO");
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
        waited += 1;
    }
    let r = child.wait_with_output().unwrap();
    let p = problems(
        &r,
        &scene,
        &fragments(&[
            "generated.ron:5:",
            "pipe.obj: is not a regular file (a device, FIFO or socket)",
        ]),
        None,
    );
    assert!(p.is_empty(), "{}", p.join(", "));
}
