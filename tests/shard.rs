//! `render --shard`, `--shard auto`, `--skip-existing` and `merge`: parts rendered alone and
//! merged give the one-machine render bit for bit; bad sets of parts are refused; and the
//! real Slurm cluster of `tools/slurm/` renders what one machine renders.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::SystemTime;

use crate::util::{render_cli, root, scene, tmp, SHIPPED_RON};

/// The variables `--shard auto` reads, removed from every child so that a test run inside a
/// batch job sees only what the test sets.
const ENGINE_VARS: [&str; 7] = [
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_MIN",
    "SLURM_ARRAY_TASK_COUNT",
    "SLURM_ARRAY_TASK_STEP",
    "JOB_COMPLETION_INDEX",
    "AWS_BATCH_JOB_ARRAY_INDEX",
    "AWS_BATCH_JOB_ARRAY_SIZE",
];

/// Runs `lumen ARGS` with exactly the engine variables `env`.
fn lumen_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_lumen"));
    command.args(args);
    for name in ENGINE_VARS {
        command.env_remove(name);
    }
    command.envs(env.iter().copied());
    command.output().expect("the lumen binary runs")
}

fn ok(out: &Output) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "lumen failed: {stderr}");
    stderr
}

fn refused(out: &Output) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "expected exit 1: {stderr}");
    stderr
}

fn s(p: &Path) -> &str {
    p.to_str().expect("a UTF-8 temporary path")
}

/// The bits of every channel of an EXR file, as the image crate reads it.
fn exr_bits(path: &Path) -> (u32, u32, Vec<u32>) {
    let img = image::open(path).expect("an EXR").to_rgb32f();
    let bits = img.as_raw().iter().map(|v| v.to_bits()).collect();
    (img.width(), img.height(), bits)
}

/// Renders `scene` whole (no shard) at 30x20, the size the merge tests split, into `dir/name`.
fn whole(dir: &Path, scene: &Path, name: &str) -> PathBuf {
    let path = dir.join(name);
    let size = ["--quiet", "--width", "30", "--height", "20"];
    ok(&render_cli(scene, &path, &size));
    path
}

/// Renders the `n` shards of `scene` with `extra` options into `dir`; returns their paths.
fn shards(dir: &Path, scene: &Path, n: u32, extra: &[&str]) -> Vec<PathBuf> {
    (0..n)
        .map(|k| {
            let path = dir.join(format!("part_{k}_of_{n}.exr"));
            let part = format!("{k}/{n}");
            let mut args = vec!["--quiet", "--shard", part.as_str()];
            args.extend_from_slice(extra);
            ok(&render_cli(scene, &path, &args));
            path
        })
        .collect()
}

fn merge(out: &Path, parts: &[PathBuf]) -> Output {
    let mut args = vec!["merge", "--quiet", "-o", s(out)];
    args.extend(parts.iter().map(|p| s(p)));
    lumen_env(&args, &[])
}

/// For `scene` rendered with `extra`, and each `n`: the merged EXR has the single render's
/// values bit for bit, and the merged PNG its bytes.
fn check_merges(dir: &Path, scene: &Path, extra: &[&str], ns: &[u32]) {
    let name = scene.file_stem().unwrap().to_string_lossy();
    let (png, exr) = (
        dir.join(format!("{name}.png")),
        dir.join(format!("{name}.exr")),
    );
    for out in [&png, &exr] {
        let mut args = vec!["--quiet"];
        args.extend_from_slice(extra);
        ok(&render_cli(scene, out, &args));
    }
    for &n in ns {
        let parts_dir = dir.join(format!("{name}-{n}"));
        std::fs::create_dir_all(&parts_dir).unwrap();
        let parts = shards(&parts_dir, scene, n, extra);
        let (mpng, mexr) = (parts_dir.join("merged.png"), parts_dir.join("merged.exr"));
        ok(&merge(&mpng, &parts));
        ok(&merge(&mexr, &parts));
        assert_eq!(
            exr_bits(&mexr),
            exr_bits(&exr),
            "{name} {extra:?} in {n} parts: EXR values"
        );
        let same = std::fs::read(&mpng).unwrap() == std::fs::read(&png).unwrap();
        assert!(same, "{name} {extra:?} in {n} parts: PNG bytes differ");
    }
}

#[test]
fn merged_shards_are_the_single_render_for_every_shipped_scene() {
    let dir = tmp();
    // 23 x 13: odd sizes, and 40 parts are more than the 13 rows (some parts are empty).
    let size = ["--width", "23", "--height", "13"];
    for name in SHIPPED_RON {
        check_merges(dir.path(), &scene(name), &size, &[1, 2, 3, 7]);
    }
    check_merges(dir.path(), &scene("showcase.ron"), &size, &[40]);
    check_merges(dir.path(), &scene("spheres.rhai"), &size, &[3]);
}

#[test]
fn merged_shards_are_the_single_render_with_spp_adaptive_and_f64() {
    let dir = tmp();
    let base = ["--width", "40", "--height", "30"];
    for extra in [
        &["--spp", "4"][..],
        &["--adaptive", "0.05"][..],
        &["--adaptive", "0.02", "--spp", "9"][..],
        &["--precision", "f64"][..],
    ] {
        let options: Vec<&str> = base.iter().chain(extra).copied().collect();
        for name in ["showcase.ron", "mesh.ron"] {
            check_merges(dir.path(), &scene(name), &options, &[2, 3, 7, 45]);
        }
    }
}

#[test]
fn shard_auto_takes_the_part_from_each_engine() {
    let dir = tmp();
    let scene = scene("showcase.ron");
    let out = |name: &str| dir.path().join(name);
    let render = |path: &Path, shard: &[&str], env: &[(&str, &str)]| {
        let mut args = vec![
            "render",
            s(&scene),
            "-o",
            s(path),
            "--quiet",
            "--width",
            "30",
            "--height",
            "20",
        ];
        args.extend_from_slice(shard);
        lumen_env(&args, env)
    };
    ok(&render(&out("explicit.exr"), &["--shard", "2/5"], &[]));
    let slurm = [
        ("SLURM_ARRAY_TASK_ID", "12"),
        ("SLURM_ARRAY_TASK_MIN", "10"),
        ("SLURM_ARRAY_TASK_COUNT", "5"),
        ("SLURM_ARRAY_TASK_STEP", "1"),
    ];
    let kubernetes = [("JOB_COMPLETION_INDEX", "2")];
    let aws = [
        ("AWS_BATCH_JOB_ARRAY_INDEX", "2"),
        ("AWS_BATCH_JOB_ARRAY_SIZE", "5"),
    ];
    let explicit = std::fs::read(out("explicit.exr")).unwrap();
    for (name, env, count) in [
        ("slurm.exr", &slurm[..], &[][..]),
        (
            "kubernetes.exr",
            &kubernetes[..],
            &["--shard-count", "5"][..],
        ),
        ("aws.exr", &aws[..], &[][..]),
    ] {
        let mut shard = vec!["--shard", "auto"];
        shard.extend_from_slice(count);
        ok(&render(&out(name), &shard, env));
        assert!(
            std::fs::read(out(name)).unwrap() == explicit,
            "{name} differs from --shard 2/5"
        );
    }
    // Bad or missing variables: a message, exit 1, no file.
    let none = refused(&render(&out("none.exr"), &["--shard", "auto"], &[]));
    for var in [
        "SLURM_ARRAY_TASK_ID",
        "JOB_COMPLETION_INDEX",
        "AWS_BATCH_JOB_ARRAY_INDEX",
    ] {
        assert!(none.contains(var), "{none}");
    }
    let mut stepped = slurm;
    stepped[3] = ("SLURM_ARRAY_TASK_STEP", "2");
    let e = refused(&render(&out("step.exr"), &["--shard", "auto"], &stepped));
    assert!(
        e.contains("SLURM_ARRAY_TASK_STEP=2") && e.contains("step"),
        "{e}"
    );
    let e = refused(&render(&out("k8s.exr"), &["--shard", "auto"], &kubernetes));
    assert!(e.contains("--shard-count"), "{e}");
    let e = refused(&render(
        &out("junk.exr"),
        &["--shard", "auto"],
        &[("AWS_BATCH_JOB_ARRAY_INDEX", "two")],
    ));
    assert!(e.contains("AWS_BATCH_JOB_ARRAY_INDEX=\"two\""), "{e}");
    for name in ["none.exr", "step.exr", "k8s.exr", "junk.exr"] {
        assert!(!out(name).exists(), "{name} was written");
    }
}

#[test]
fn merge_refuses_missing_duplicate_and_foreign_parts() {
    let dir = tmp();
    let d = dir.path();
    let showcase = scene("showcase.ron");
    let size = ["--width", "30", "--height", "20"];
    let parts = shards(d, &showcase, 3, &size);
    let other = |sub: &str, scene: &Path, n: u32, extra: &[&str]| {
        let folder = d.join(sub);
        std::fs::create_dir_all(&folder).unwrap();
        shards(&folder, scene, n, extra)
    };
    let point = other("point", &scene("point.ron"), 3, &size);
    let spp = other(
        "spp",
        &showcase,
        3,
        &["--width", "30", "--height", "20", "--spp", "4"],
    );
    let four = other("four", &showcase, 4, &size);
    let wide = other("wide", &showcase, 3, &["--width", "31", "--height", "20"]);
    let plain = whole(d, &showcase, "plain.exr");
    let out = d.join("merged.png");
    let p = |v: &PathBuf| v.display().to_string();
    let cases: Vec<(Vec<PathBuf>, Vec<String>)> = vec![
        (
            vec![parts[0].clone(), parts[2].clone()],
            vec!["missing part 1/3".into()],
        ),
        (
            vec![parts[1].clone()],
            vec!["missing parts 0/3, 2/3".into()],
        ),
        (
            vec![
                parts[0].clone(),
                parts[1].clone(),
                parts[1].clone(),
                parts[2].clone(),
            ],
            vec!["part 1/3 is given twice".into(), p(&parts[1])],
        ),
        (
            vec![parts[0].clone(), point[1].clone(), parts[2].clone()],
            vec![p(&point[1]), "scene hash".into()],
        ),
        (
            vec![parts[0].clone(), parts[1].clone(), spp[2].clone()],
            vec![p(&spp[2]), "options".into(), "spp=4".into()],
        ),
        (
            vec![parts[0].clone(), parts[1].clone(), four[2].clone()],
            vec![p(&four[2]), "number of parts".into()],
        ),
        (
            vec![wide[0].clone(), parts[1].clone(), parts[2].clone()],
            vec![p(&parts[1]), "image size".into(), "31x20".into()],
        ),
        (
            vec![parts[0].clone(), plain.clone(), parts[2].clone()],
            vec![p(&plain), "not a lumen shard".into()],
        ),
    ];
    for (given, wanted) in cases {
        let e = refused(&merge(&out, &given));
        for w in &wanted {
            assert!(e.contains(w.as_str()), "{given:?}: {e:?} lacks {w:?}");
        }
        assert!(!out.exists(), "{given:?}: an output was written");
    }
    // The same parts in any order merge.
    ok(&merge(
        &out,
        &[parts[2].clone(), parts[0].clone(), parts[1].clone()],
    ));
}

fn mtime(path: &Path) -> SystemTime {
    std::fs::metadata(path)
        .and_then(|m| m.modified())
        .expect("the file exists")
}

#[test]
fn skip_existing_keeps_valid_parts_and_renders_the_rest() {
    let dir = tmp();
    let d = dir.path();
    let showcase = scene("showcase.ron");
    let size = ["--width", "30", "--height", "20", "--skip-existing"];
    let run_all = || -> Vec<String> {
        (0..3)
            .map(|k| {
                let part = format!("{k}/3");
                let path = d.join(format!("p{k}.exr"));
                let mut args = vec!["--shard", part.as_str()];
                args.extend_from_slice(&size);
                ok(&render_cli(&showcase, &path, &args))
            })
            .collect()
    };
    run_all();
    let parts: Vec<PathBuf> = (0..3).map(|k| d.join(format!("p{k}.exr"))).collect();
    let before: Vec<SystemTime> = parts.iter().map(|p| mtime(p)).collect();
    std::thread::sleep(std::time::Duration::from_millis(20));
    for stderr in run_all() {
        assert!(stderr.contains("kept (0 rendered)"), "{stderr}");
    }
    assert_eq!(parts.iter().map(|p| mtime(p)).collect::<Vec<_>>(), before);
    // Part 1 missing, part 2 damaged: only those two are rendered again.
    std::fs::remove_file(&parts[1]).unwrap();
    std::fs::write(&parts[2], b"not an EXR").unwrap();
    let stderr = run_all();
    assert!(stderr[0].contains("kept"), "{}", stderr[0]);
    assert!(stderr[1].contains("wrote"), "{}", stderr[1]);
    assert!(
        stderr[2].contains("rendering it again") && stderr[2].contains("wrote"),
        "{}",
        stderr[2]
    );
    assert_eq!(mtime(&parts[0]), before[0]);
    // A shard of other options at the path is not kept either; part 0 again as it was.
    let first = ["--shard", "0/3"].into_iter().chain(size);
    let spp: Vec<&str> = first.clone().chain(["--spp", "4"]).collect();
    let e = ok(&render_cli(&showcase, &parts[0], &spp));
    assert!(e.contains("another render") && e.contains("wrote"), "{e}");
    let again: Vec<&str> = first.collect();
    ok(&render_cli(&showcase, &parts[0], &again));
    let single = whole(d, &showcase, "single.png");
    let merged = d.join("merged.png");
    ok(&merge(&merged, &parts));
    assert!(std::fs::read(&merged).unwrap() == std::fs::read(&single).unwrap());
}

#[test]
fn frames_split_into_whole_frames_named_as_frames_names_them() {
    let dir = tmp();
    let d = dir.path();
    let script = scene("spheres.rhai");
    let opts = [
        "--quiet", "--width", "24", "--height", "16", "--frames", "1..7",
    ];
    std::fs::create_dir_all(d.join("one")).unwrap();
    ok(&render_cli(&script, &d.join("one/ring.png"), &opts));
    for k in 0..3 {
        let folder = d.join(format!("part{k}"));
        std::fs::create_dir_all(&folder).unwrap();
        let part = format!("{k}/3");
        let mut args = opts.to_vec();
        args.extend(["--shard", part.as_str()]);
        ok(&render_cli(&script, &folder.join("ring.png"), &args));
        for frame in 1..=7 {
            let name = format!("ring_{frame:04}.png");
            let path = folder.join(&name);
            // Frame f is the (f - 1)-th of the range: part (f - 1) mod 3 renders it.
            assert_eq!(path.exists(), (frame - 1) % 3 == k, "part {k}: {name}");
            if path.exists() {
                let same = std::fs::read(&path).unwrap()
                    == std::fs::read(d.join("one").join(&name)).unwrap();
                assert!(same, "part {k}: {name} differs from the one-machine frame");
            }
        }
    }
    // --skip-existing with frames: complete frames are kept, a damaged one is rendered again.
    let folder = d.join("part0");
    let kept = mtime(&folder.join("ring_0001.png"));
    std::fs::write(folder.join("ring_0004.png"), b"broken").unwrap();
    let mut args = opts.to_vec();
    args.extend(["--shard", "0/3", "--skip-existing"]);
    ok(&render_cli(&script, &folder.join("ring.png"), &args));
    assert_eq!(mtime(&folder.join("ring_0001.png")), kept);
    let fixed = std::fs::read(folder.join("ring_0004.png")).unwrap();
    assert!(fixed == std::fs::read(d.join("one/ring_0004.png")).unwrap());
}

/// The real Slurm cluster of `tools/slurm/cluster.sh`: `.ci/run` brings it up and sets
/// `LUMEN_SLURM=1` (and `SLURM_CONF`). Without it the test has nothing to run against; under
/// CI (`CI=true`) that is a failure, not a skip.
#[test]
fn slurm_array_jobs_render_what_one_machine_renders() {
    if std::env::var("LUMEN_SLURM").as_deref() != Ok("1") {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "CI=true but LUMEN_SLURM is not 1: .ci/run must bring the Slurm cluster up"
        );
        eprintln!(
            "slurm test: no cluster (run `bash tools/slurm/cluster.sh up` and set LUMEN_SLURM=1)"
        );
        return;
    }
    let dir = tempfile::Builder::new()
        .prefix("lumen-slurm-test")
        .tempdir_in("/tmp")
        .unwrap();
    let d = dir.path();
    let submit = root().join("tools/slurm/submit.sh");
    let run = |args: &[&str]| {
        let out = Command::new("bash")
            .arg(&submit)
            .arg("--wait")
            .args(args)
            .env("LUMEN", env!("CARGO_BIN_EXE_lumen"))
            .current_dir(d)
            .output()
            .expect("submit.sh runs");
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(out.status.success(), "submit.sh {args:?} failed: {text}");
        text
    };
    let showcase = scene("showcase.ron");
    let size = ["--width", "160", "--height", "90"];
    let merged = d.join("showcase.png");
    let text = run(&[&["4", s(&showcase), s(&merged)][..], &size].concat());
    assert!(
        text.contains("render array") && text.contains("merge: job"),
        "{text}"
    );
    let single = d.join("single.png");
    let mut args = vec!["--quiet"];
    args.extend_from_slice(&size);
    ok(&render_cli(&showcase, &single, &args));
    assert!(
        std::fs::read(&merged).unwrap() == std::fs::read(&single).unwrap(),
        "the merged showcase differs"
    );

    let script = scene("spheres.rhai");
    std::fs::create_dir_all(d.join("slurm")).unwrap();
    std::fs::create_dir_all(d.join("one")).unwrap();
    let frames = ["--width", "64", "--height", "48", "--frames", "1..24"];
    run(&[
        &["4", s(&script), s(&d.join("slurm/ring.png"))][..],
        &frames,
    ]
    .concat());
    let mut args = vec!["--quiet"];
    args.extend_from_slice(&frames);
    ok(&render_cli(&script, &d.join("one/ring.png"), &args));
    for frame in 1..=24 {
        let name = format!("ring_{frame:04}.png");
        let a = std::fs::read(d.join("slurm").join(&name)).expect("Slurm wrote the frame");
        assert!(
            a == std::fs::read(d.join("one").join(&name)).unwrap(),
            "{name} differs"
        );
    }
}
