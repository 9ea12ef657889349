//! glTF through the command line: conversions both ways render what the source renders,
//! Khronos' validator accepts what lumen writes, bad files are refused cleanly, and the
//! options (`--camera`, `--light-scale`, `--strict`), warnings, shards and the watcher's file
//! list work for glTF scenes.

use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::Arc;

use crate::util::{lumen, root, scene, tmp, SHIPPED_RON};

fn gltf_file(name: &str) -> PathBuf {
    root().join("tests").join("gltf").join(name)
}

fn s(p: &Path) -> &str {
    p.to_str().expect("a UTF-8 path")
}

#[track_caller]
fn ok(out: &Output) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "lumen failed: {stderr}");
    stderr
}

/// The bits of every channel of an EXR, with its size.
fn exr_bits(path: &Path) -> (u32, u32, Vec<u32>) {
    let img = image::open(path).expect("an EXR").to_rgb32f();
    let bits = img.as_raw().iter().map(|v| v.to_bits()).collect();
    (img.width(), img.height(), bits)
}

fn render_exr(scene: &Path, out: &Path, extra: &[&str]) -> (u32, u32, Vec<u32>) {
    let mut args = vec!["render", s(scene), "-o", s(out), "--quiet"];
    args.extend_from_slice(extra);
    ok(&lumen(&args));
    exr_bits(out)
}

#[test]
fn a_gltf_converted_to_ron_renders_the_same_image() {
    for name in [
        "transform-scene.glb",
        "blender-scene.glb",
        "blender-scene.gltf",
    ] {
        let dir = tmp();
        let ron = dir.path().join("scene.ron");
        ok(&lumen(&[
            "convert",
            s(&gltf_file(name)),
            "-o",
            s(&ron),
            "--light-scale",
            "0.01",
        ]));
        let text = std::fs::read_to_string(&ron).unwrap();
        assert!(
            text.contains("data: MeshData(") && !text.contains("path:"),
            "{name}: inline meshes"
        );
        let a = render_exr(
            &gltf_file(name),
            &dir.path().join("a.exr"),
            &["--light-scale", "0.01"],
        );
        let b = render_exr(&ron, &dir.path().join("b.exr"), &[]);
        assert!(a == b, "{name}: the RON renders differently");
    }
}

/// Triangles, four materials (specular, transmission,
/// emission, ambient unlike diffuse), a directional and two point lights (one with an
/// attenuation glTF cannot say), ambient light and a background: lumen's extras carry what
/// glTF cannot.
const TRIANGLES: &str = r#"Scene(
    camera: (eye: (0.5, 1.5, 4.0), look_at: (0.0, 0.25, 0.0), fov_y: 45.0, width: 96, height: 64),
    background: (0.1, 0.125, 0.25),
    ambient: (0.125, 0.125, 0.125),
    materials: {
        "floor": (ambient: (0.25, 0.25, 0.25), diffuse: (0.5, 0.5, 0.75), specular: (0.25, 0.25, 0.25), k_spec: 0.25),
        "red": (ambient: (0.5, 0.0, 0.0), diffuse: (0.75, 0.125, 0.125), specular: (1.0, 1.0, 1.0), k_spec: 0.5),
        "pane": (diffuse: (0.75, 0.5, 0.25), k_trans: 0.5),
        "glow": (emission: (2.0, 1.5, 0.5), diffuse: (0.25, 0.25, 0.25)),
    },
    lights: [
        Directional(name: "sun", direction: (-1.0, -2.0, -0.5), color: (0.75, 0.75, 0.625)),
        Point(position: (1.5, 2.0, 1.0), color: (2.0, 1.75, 1.5), attenuation: (0.0, 0.0, 1.0)),
        Point(name: "fill", position: (-2.0, 1.0, 2.0), color: (0.5, 0.5, 1.0), attenuation: (1.0, 0.5, 0.25)),
    ],
    objects: [
        Triangle(name: "floor a", a: (-2.0, 0.0, -2.0), b: (-2.0, 0.0, 2.0), c: (2.0, 0.0, 2.0), material: "floor"),
        Triangle(a: (-2.0, 0.0, -2.0), b: (2.0, 0.0, 2.0), c: (2.0, 0.0, -2.0), material: "floor"),
        Triangle(name: "fin", a: (-1.0, 0.0, 0.0), b: (-0.25, 0.0, 0.5), c: (-0.5, 1.25, 0.25), material: "red"),
        Triangle(name: "pane", a: (0.5, 0.0, -0.5), b: (1.5, 0.0, -0.5), c: (1.0, 1.0, -0.5), material: "pane"),
        Triangle(a: (-1.5, 1.5, -1.0), b: (-1.0, 1.5, -1.0), c: (-1.25, 2.0, -1.0), material: "glow"),
    ],
)"#;

/// An OBJ mesh under a transform, added to [`TRIANGLES`].
const BLOB: &str = r#"Mesh(name: "blob", path: "meshes/blob.obj", material: "red", transform: (translate: (0.75, 0.5, 0.75), rotate: (0, 30, 0), scale: 0.25)),"#;

fn with_blob(mesh_path: &str) -> String {
    TRIANGLES.replace(
        "    ],
)",
        &format!(
            "        {}
    ],
)",
            BLOB.replace("meshes/blob.obj", mesh_path)
        ),
    )
}

/// `scene` as RON, converted to .glb and .gltf: each renders `want`'s values, bit for bit
/// when `tolerance` is 0.
fn round_trip(text: &str, tolerance: f32) {
    let dir = tmp();
    let ron = dir.path().join("scene.ron");
    std::fs::write(&ron, text).unwrap();
    let want = render_exr(&ron, &dir.path().join("want.exr"), &[]);
    for ext in ["glb", "gltf"] {
        let gltf = dir.path().join(format!("scene.{ext}"));
        ok(&lumen(&["convert", s(&ron), "-o", s(&gltf)]));
        let got = render_exr(&gltf, &dir.path().join(format!("{ext}.exr")), &[]);
        assert_eq!((got.0, got.1), (want.0, want.1));
        let worst = got.2.iter().zip(&want.2).map(|(a, b)| {
            let (a, b) = (f32::from_bits(*a), f32::from_bits(*b));
            (a - b).abs() / b.abs().max(1.0)
        });
        let worst = worst.fold(0.0f32, f32::max);
        assert!(
            worst <= tolerance,
            ".{ext}: a pixel differs by {worst} from the RON's"
        );
    }
}

#[test]
fn ron_to_gltf_renders_what_the_ron_renders() {
    // Triangles, directional and point lights: bit for bit (lumen's extras carry the camera,
    // lights and materials exactly; vertices are f32-exact here).
    round_trip(TRIANGLES, 0.0);
    // A mesh under a rotation comes back as a matrix rather than a placement: the same
    // transform, rounded differently in its last bits.
    round_trip(&with_blob(s(&scene("meshes/blob.obj"))), 1e-5);
}

#[test]
fn lumens_extras_are_read_only_from_files_lumen_wrote() {
    let desc = lumen_scene::parse(TRIANGLES, Path::new("t.ron")).unwrap();
    let bytes = lumen_gltf::write(&desc, lumen_gltf::WriteFormat::Gltf).unwrap();
    let options = lumen_gltf::Options::default();
    let ours = lumen_gltf::from_slice(&bytes, Path::new("t.gltf"), &options).unwrap();
    // lumen's own file: the exact values come back.
    assert_eq!(ours.scene.ambient, (0.125, 0.125, 0.125));
    let red = |scene: &lumen_scene::format::Scene| {
        scene
            .materials
            .0
            .iter()
            .find(|(n, _)| n == "red")
            .unwrap()
            .1
            .clone()
    };
    assert_eq!(red(&ours.scene).ambient, (0.5, 0.0, 0.0));
    // The same file from another producer follows the contract: ambient = diffuse, no
    // scene ambient, attenuation (0, 0, 1).
    let text = String::from_utf8(bytes).unwrap();
    let generator = text
        .find("\"generator\": \"lumen")
        .expect("lumen's generator");
    let other = format!(
        "{}\"generator\": \"someone else{}",
        &text[..generator],
        &text[generator + 19..]
    );
    let theirs = lumen_gltf::from_slice(other.as_bytes(), Path::new("t.gltf"), &options).unwrap();
    assert_eq!(theirs.scene.ambient, (0.0, 0.0, 0.0));
    let m = red(&theirs.scene);
    assert_eq!(m.ambient, m.diffuse);
    assert!(
        (m.diffuse.0 - 0.75).abs() < 1e-7 && m.diffuse.1 == 0.125,
        "{m:?}"
    );
    let Some(lumen_scene::format::Light::Point { attenuation, .. }) = theirs.scene.lights.last()
    else {
        panic!("a point light")
    };
    assert_eq!(*attenuation, (0.0, 0.0, 1.0));
}

/// Each bad file, the words its error must contain.
const BAD: [(&str, &str); 20] = [
    ("wrong-magic.glb", "not GLB's magic `glTF`"),
    ("truncated.glb", "gives a length of"),
    ("chunk-length.glb", "chunk 0: 2147483647 bytes announced"),
    ("nan-position.glb", "non-finite vertex 0"),
    ("accessor-bounds.gltf", "do not fit in bufferViews[0]"),
    ("huge-count.gltf", "4000000000 vertices would exceed"),
    (
        "index-past-count.gltf",
        "element 0 is 65536 but there are 4 vertices",
    ),
    ("bad-data-uri.gltf", "base64 has a bad character"),
    ("missing-bin.gltf", "missing.bin"),
    (
        "draco.gltf",
        "KHR_draco_mesh_compression (Draco mesh compression)",
    ),
    (
        "meshopt.gltf",
        "EXT_meshopt_compression (meshoptimizer compression)",
    ),
    (
        "orthographic.gltf",
        "orthographic cameras are outside lumen's model",
    ),
    ("cycle.gltf", "is reached twice"),
    (
        "position-index.gltf",
        "POSITION names accessors[99], but there are",
    ),
    ("not-gltf.gltf", "nor glTF JSON"),
    (
        "sparse-past-count.gltf",
        "sparse: index 3 is 4, but the indices must increase strictly and stay below the accessor's 4 elements",
    ),
    (
        "sparse-order.gltf",
        "sparse: index 1 is 1, but the indices must increase strictly",
    ),
    (
        "sparse-values-bounds.gltf",
        "sparse values: 4 elements of 12 bytes (12 apart, from byte 1000) do not fit in bufferViews[1] (108 bytes)",
    ),
    (
        "sparse-zero-base.gltf",
        "a sparse accessor of 10000000 elements over zeros, more than the file's",
    ),
    ("../transform-lit.gltf", ""),
];

#[test]
fn every_bad_file_is_refused_with_exit_1_and_no_output() {
    let bad = root().join("tests/gltf/bad");
    let mut listed: Vec<String> = std::fs::read_dir(&bad)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    listed.sort();
    let mut named: Vec<String> = BAD
        .iter()
        .filter(|b| !b.1.is_empty())
        .map(|b| b.0.to_string())
        .collect();
    named.sort();
    assert_eq!(
        listed, named,
        "every file of tests/gltf/bad is checked here"
    );
    for (name, words) in BAD.iter().filter(|b| !b.1.is_empty()) {
        let file = bad.join(name);
        let dir = tmp();
        for (command, out) in [
            ("render", "x.png"),
            ("convert", "x.ron"),
            ("convert", "x.glb"),
            ("check", ""),
        ] {
            let output = dir.path().join(out);
            let mut args = vec![command, s(&file)];
            if !out.is_empty() {
                args.extend(["-o", s(&output)]);
            }
            let run = lumen(&args);
            let stderr = String::from_utf8_lossy(&run.stderr);
            assert_eq!(run.status.code(), Some(1), "{command} {name}: {stderr}");
            let prefix = format!("lumen: error: {}: ", file.display());
            assert!(
                stderr.starts_with(&prefix) && stderr.contains(words),
                "{command} {name}: {stderr}"
            );
            assert!(!stderr.contains("panicked"), "{stderr}");
            assert!(
                out.is_empty() || !output.exists(),
                "{command} {name} wrote {out}"
            );
        }
    }
}

/// `tools/gltf/validate.mjs` (Khronos' glTF-Validator) on `files`; `None` without node or the
/// npm packages, which under CI is a failure.
pub(crate) fn validate(files: &[PathBuf]) -> Option<String> {
    let tools = root().join("tools/gltf");
    let have = tools.join("node_modules/gltf-validator").exists();
    let node = std::process::Command::new("node")
        .arg("--version")
        .output()
        .is_ok();
    if !(have && node) {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "CI=true but gltf-validator is not installed: .ci/run must run npm ci in tools/gltf"
        );
        eprintln!("gltf-validator test: run `npm ci` in tools/gltf to check the files");
        return None;
    }
    let out = std::process::Command::new("node")
        .arg(tools.join("validate.mjs"))
        .args(files)
        .output()
        .expect("node runs");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "the validator found errors:\n{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    Some(stdout)
}

#[test]
fn the_validator_finds_no_error_in_anything_lumen_writes() {
    let dir = tmp();
    let mut sources: Vec<PathBuf> = SHIPPED_RON.iter().map(|n| scene(n)).collect();
    sources.push(scene("spheres.rhai"));
    for name in [
        "transform-scene.glb",
        "transform-lit.gltf",
        "blender-scene.glb",
    ] {
        sources.push(gltf_file(name));
    }
    let ron = dir.path().join("triangles.ron");
    std::fs::write(&ron, with_blob(s(&scene("meshes/blob.obj")))).unwrap();
    sources.push(ron);
    let mut written = Vec::new();
    for (k, source) in sources.iter().enumerate() {
        for ext in ["glb", "gltf"] {
            let out = dir.path().join(format!("{k}.{ext}"));
            ok(&lumen(&["convert", s(source), "-o", s(&out)]));
            written.push(out);
        }
    }
    if let Some(report) = validate(&written) {
        assert_eq!(report.lines().count(), written.len(), "{report}");
        assert!(
            report.lines().all(|l| l.contains("\"errors\":0")),
            "{report}"
        );
    }
}

#[test]
fn warnings_name_the_file_and_the_gltf_object_and_strict_refuses_them() {
    let file = gltf_file("transform-scene.glb");
    let dir = tmp();
    let out = dir.path().join("x.png");
    let stderr = ok(&lumen(&["render", s(&file), "-o", s(&out)]));
    let spot = format!(
        "lumen: warning: {}: lights[2] \"Spot\": smooth cone 20°..30° → cutoff 30°, drop_off 0.064",
        file.display()
    );
    assert!(stderr.lines().any(|l| l == spot), "{stderr}");
    assert!(
        stderr.contains("lights[1] \"Bulb\": range 10 is outside lumen's model"),
        "{stderr}"
    );
    assert!(
        stderr.contains("meshes[2] \"Ribbon\" primitives[1]: Lines are outside"),
        "{stderr}"
    );
    assert!(
        stderr.contains(
            "materials[4] \"Matte\": textures are outside lumen's model (baseColorTexture"
        ),
        "{stderr}"
    );
    // The fitted drop-off printed is the documented fit's.
    assert_eq!(
        format!("{:.3}", lumen_gltf::spot_drop_off(20.0, 30.0)),
        "0.064"
    );
    std::fs::remove_file(&out).unwrap();
    let strict = lumen(&["render", s(&file), "-o", s(&out), "--strict"]);
    let stderr = String::from_utf8_lossy(&strict.stderr);
    assert_eq!(strict.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("(refused with --strict)") && !out.exists(),
        "{stderr}"
    );
    // Blender marks KHR_lights_punctual required: the file loads.
    let blender = std::fs::read_to_string(gltf_file("blender-scene.gltf")).unwrap();
    assert!(
        blender.contains("\"extensionsRequired\""),
        "Blender's file requires the extension"
    );
    ok(&lumen(&["check", s(&gltf_file("blender-scene.gltf"))]));
}

#[test]
fn the_camera_is_chosen_by_name_or_index_and_sizes_the_image() {
    let file = gltf_file("transform-scene.glb");
    let dir = tmp();
    let size = |extra: &[&str]| {
        let out = dir.path().join("x.exr");
        let (w, h, _) = render_exr(&file, &out, extra);
        (w, h)
    };
    // The first camera: aspect 4/3, so round(480 · 4/3) x 480.
    assert_eq!(size(&[]), (640, 480));
    assert_eq!(size(&["--camera", "Top"]), (480, 480));
    assert_eq!(size(&["--camera", "TopNode"]), (480, 480));
    assert_eq!(size(&["--camera", "1"]), (480, 480));
    assert_eq!(
        size(&["--camera", "1", "--width", "64", "--height", "32"]),
        (64, 32)
    );
    let run = lumen(&["check", s(&file), "--camera", "Side"]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1));
    assert!(
        stderr.contains("--camera: no camera named \"Side\" (it places cameras[0] \"Main\", cameras[1] \"Top\")"),
        "{stderr}"
    );
}

#[test]
fn a_file_without_a_camera_gets_one_framing_it_with_a_warning() {
    let text = std::fs::read_to_string(gltf_file("transform-lit-embedded.gltf")).unwrap();
    let mut json: serde_json::Value = serde_json::from_str(&text).unwrap();
    json.as_object_mut().unwrap().remove("cameras");
    for node in json["nodes"].as_array_mut().unwrap() {
        node.as_object_mut().unwrap().remove("camera");
    }
    let dir = tmp();
    let file = dir.path().join("nocam.gltf");
    std::fs::write(&file, json.to_string()).unwrap();
    let out = dir.path().join("x.exr");
    let stderr = ok(&lumen(&["render", s(&file), "-o", s(&out)]));
    assert!(
        stderr.contains("cameras: the default scene has no camera: one framing its bounds is used"),
        "{stderr}"
    );
    let (w, h, bits) = exr_bits(&out);
    assert_eq!((w, h), (640, 480));
    // The floor fills the middle of the image.
    let middle = ((h / 2 * w + w / 2) * 3) as usize;
    assert!(f32::from_bits(bits[middle]) > 0.0);
}

#[test]
fn instances_share_one_mesh_and_the_watcher_gets_every_buffer_file() {
    let gltf = lumen_gltf::load(
        &gltf_file("transform-scene.glb"),
        &lumen_gltf::Options::default(),
    )
    .unwrap();
    let tetra: Vec<_> = gltf
        .scene
        .objects
        .iter()
        .filter_map(|o| match o {
            lumen_scene::format::Object::Mesh {
                name: Some(n),
                data: Some(d),
                ..
            } if n.starts_with("Tetra") => Some(Arc::clone(d)),
            _ => None,
        })
        .collect();
    assert_eq!(tetra.len(), 3);
    assert!(Arc::ptr_eq(&tetra[0], &tetra[1]) && Arc::ptr_eq(&tetra[0], &tetra[2]));
    // tools/gltf/transform.mjs's materials: a repeated name and an unnamed one get
    // `material_N`; transmission and unlit map as documented.
    let m = |name: &str| {
        let found = gltf.scene.materials.0.iter().find(|(n, _)| n == name);
        found
            .unwrap_or_else(|| panic!("no material {name}"))
            .1
            .clone()
    };
    let names: Vec<&str> = gltf
        .scene
        .materials
        .0
        .iter()
        .map(|(n, _)| n.as_str())
        .collect();
    for name in [
        "Matte",
        "Metal",
        "Glass",
        "Lamp",
        "material_4",
        "material_5",
    ] {
        assert!(names.contains(&name), "{names:?}");
    }
    assert!((m("Glass").k_trans - 0.6).abs() < 1e-7);
    let lamp = m("Lamp");
    assert!(
        (lamp.emission.1 - 0.9).abs() < 1e-7 && lamp.diffuse == (0.0, 0.0, 0.0),
        "{lamp:?}"
    );
    let metal = m("Metal");
    assert_eq!(metal.diffuse, (0.0, 0.0, 0.0));
    assert!((metal.specular.0 - 0.9).abs() < 1e-7, "{metal:?}");
    let lit = gltf_file("transform-lit.gltf");
    let loaded = lumen_load::load(&lit, &lumen_load::LoadOptions::default()).unwrap();
    assert_eq!(loaded.files, [lit.clone(), gltf_file("transform-lit.bin")]);
}

#[test]
fn sparse_accessors_read_as_their_dense_twin() {
    // tools/gltf/transform.mjs writes the pad twice from one document: POSITION and NORMAL
    // dense, then sparse over zeros (the centre vertex, at the origin, never substituted).
    let mesh = |name: &str| {
        let gltf = lumen_gltf::load(&gltf_file(name), &lumen_gltf::Options::default()).unwrap();
        assert!(gltf.reports.is_empty(), "{:?}", gltf.reports);
        match &gltf.scene.objects[..] {
            [lumen_scene::format::Object::Mesh { data: Some(d), .. }] => Arc::clone(d),
            other => panic!("one mesh, not {other:?}"),
        }
    };
    let (dense, sparse) = (
        mesh("transform-pad.gltf"),
        mesh("transform-pad-sparse.gltf"),
    );
    let corners = [
        (-2.0, 0.0, -2.0),
        (-2.0, 0.0, 2.0),
        (2.0, 0.0, 2.0),
        (2.0, 0.0, -2.0),
    ];
    assert_eq!(sparse.positions[0], (0.0, 0.0, 0.0));
    assert_eq!(sparse.positions[1..], corners);
    assert_eq!(sparse.normals, [(0.0, 1.0, 0.0); 5]);
    assert_eq!(sparse.faces, [(0, 1, 2), (0, 2, 3), (0, 3, 4), (0, 4, 1)]);
    assert_eq!(*sparse, *dense);
    let dir = tmp();
    let extra = ["--width", "48", "--height", "48"];
    let a = render_exr(
        &gltf_file("transform-pad.gltf"),
        &dir.path().join("a.exr"),
        &extra,
    );
    let b = render_exr(
        &gltf_file("transform-pad-sparse.gltf"),
        &dir.path().join("b.exr"),
        &extra,
    );
    assert!(a.2.iter().any(|&v| v != 0), "the pad is lit");
    assert_eq!(a, b);
}

#[test]
fn shards_of_a_gltf_scene_merge_into_its_render() {
    let file = gltf_file("transform-scene.glb");
    let dir = tmp();
    let whole = render_exr(
        &file,
        &dir.path().join("whole.exr"),
        &["--width", "80", "--height", "60"],
    );
    let mut parts = Vec::new();
    for k in 0..2 {
        let part = dir.path().join(format!("part{k}.exr"));
        let shard = format!("{k}/2");
        ok(&lumen(&[
            "render",
            s(&file),
            "-o",
            s(&part),
            "--quiet",
            "--width",
            "80",
            "--height",
            "60",
            "--shard",
            &shard,
        ]));
        parts.push(part);
    }
    let merged = dir.path().join("merged.exr");
    ok(&lumen(&[
        "merge",
        "--quiet",
        "-o",
        s(&merged),
        s(&parts[0]),
        s(&parts[1]),
    ]));
    assert!(exr_bits(&merged) == whole);
}

#[test]
fn probe_and_debug_read_gltf_scenes() {
    let file = gltf_file("transform-scene.glb");
    let probe = lumen(&["probe", s(&file), "--pixel", "320,300", "--json"]);
    let json: serde_json::Value = serde_json::from_slice(&probe.stdout).expect("probe JSON");
    assert_eq!(json["hit"]["object"], "Floor");
    assert_eq!(json["lights"][2]["name"], "Spot");
    let dir = tmp();
    let out = dir.path().join("debug.png");
    ok(&lumen(&[
        "debug",
        s(&file),
        "-o",
        s(&out),
        "--light-scale",
        "2",
    ]));
    assert!(out.exists());
    // Frames: a glTF scene is read for each (it does not change with the frame number).
    let frame = dir.path().join("f.png");
    ok(&lumen(&[
        "render",
        s(&file),
        "-o",
        s(&frame),
        "--frames",
        "1..2",
        "--width",
        "32",
        "--height",
        "24",
        "--quiet",
    ]));
    assert!(dir.path().join("f_0001.png").exists() && dir.path().join("f_0002.png").exists());
}

#[test]
fn the_gltf_options_are_refused_for_other_scenes_and_bad_values() {
    let run = lumen(&["check", s(&scene("showcase.ron")), "--camera", "0"]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1));
    assert!(
        stderr.contains("--camera and --light-scale are for glTF scenes"),
        "{stderr}"
    );
    let run = lumen(&[
        "check",
        s(&gltf_file("transform-lit.gltf")),
        "--light-scale=-1",
    ]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1));
    assert!(
        stderr.contains("--light-scale must be a finite number >= 0, got -1"),
        "{stderr}"
    );
    // The scale multiplies every light's colour: the lit floor's diffuse doubles.
    let dir = tmp();
    let file = gltf_file("transform-lit.gltf");
    let (a, b) = (dir.path().join("a.exr"), dir.path().join("b.exr"));
    let one = render_exr(&file, &a, &["--width", "30", "--height", "20"]);
    let two = render_exr(
        &file,
        &b,
        &["--width", "30", "--height", "20", "--light-scale", "2"],
    );
    let (x, y) = (
        f32::from_bits(one.2[(10 * 30 + 15) * 3]),
        f32::from_bits(two.2[(10 * 30 + 15) * 3]),
    );
    assert!(x > 0.0 && (y - 2.0 * x).abs() <= 1e-6 * y, "{x} then {y}");
}
