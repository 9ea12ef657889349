//! `lumen-bench`: generates the benchmark scenes deterministically, renders each through the
//! library path (`lumen_scene::load` → `SceneDesc::to_world` → `lumen_render::run`, the ECS
//! schedule, then `output::write`), and reports per scene the load, build (and its BVH part),
//! render, write and total times (medians of `--runs`), the ray rates, the shadow rays
//! skipped, the peak memory and the geometry's bytes per primitive, as a markdown table and
//! JSON.
//!
//! ```text
//! cargo run --release -p lumen-bench -- --runs 3 --md docs/benchmarks.md --json target/bench/bench.json
//! ```
//!
//! Each run of a scene is a child process of its own (`lumen-bench --child SCENE.ron`), so
//! its peak memory (`VmHWM`) is that of a fresh process. Generated files go to `--dir` (default `target/bench/`), never into
//! the repository: the 4M-triangle OBJ is about 300 MB.
//!
//! How the phases are separated: the first `lumen_render::run` renders a 1x1 image, so it
//! costs the extraction systems (the BVH build, materials, lights) and one pixel; then the
//! camera is set back to its size and `run` again re-renders without rebuilding anything
//! (change detection), which is the render time.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::time::Instant;

use lumen_render::systems::LastRenderStats;
use lumen_render::{Frame, RenderGeometry, RenderOptions, RenderSettings};
use lumen_scene::Camera;
use lumen_tools::{light_grid, sphere_field, to_ron, LightGrid, SphereField};

/// Options of the command line.
struct Args {
    runs: usize,
    dir: PathBuf,
    md: Option<PathBuf>,
    json: Option<PathBuf>,
    scenes: Vec<String>,
    threads: Option<usize>,
    child: Option<PathBuf>,
    peers: Option<PathBuf>,
}

const ALL: [&str; 7] = [
    "blob_10k",
    "blob_100k",
    "blob_1m",
    "blob_4m",
    "spheres_10k",
    "ellipsoids_10k",
    "lights_64",
];

/// Scenes run only when named: with `lights_64`, the light-count sweep whose slope is the cost
/// of one light (`--scenes lights_8,lights_16,lights_32,lights_64`, plotted by lumen-plots): rows of 8 lights,
/// 1, 2, 4 or 8 rows, so the camera, floor and spheres (framed by the grid's width) stay the same.
const SWEEP: [&str; 3] = ["lights_8", "lights_16", "lights_32"];

/// Scenes run only when named: the blob scenes written as `.glb` by lumen's glTF writer (the
/// same meshes, normals and camera), loaded by lumen-gltf instead of the OBJ reader.
const GLB: [&str; 4] = [
    "blob_10k_glb",
    "blob_100k_glb",
    "blob_1m_glb",
    "blob_4m_glb",
];

const USAGE: &str = "usage: lumen-bench [--runs N] [--dir DIR] [--md FILE] [--json FILE] \
[--threads N] [--scenes a,b,...] [--peers PEERS.md]   (scenes: blob_10k blob_100k blob_1m blob_4m spheres_10k ellipsoids_10k lights_64; \
also lights_8 lights_16 lights_32, and blob_*_glb: the blob scenes as .glb)";

fn parse_args() -> Result<Args, String> {
    let mut a = Args {
        runs: 3,
        dir: PathBuf::from("target/bench"),
        md: None,
        json: None,
        scenes: ALL.iter().map(|s| s.to_string()).collect(),
        threads: None,
        child: None,
        peers: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or(format!("{flag} needs a value"));
        match flag.as_str() {
            "--runs" => a.runs = value()?.parse().map_err(|e| format!("--runs: {e}"))?,
            "--dir" => a.dir = value()?.into(),
            "--md" => a.md = Some(value()?.into()),
            "--json" => a.json = Some(value()?.into()),
            "--threads" => {
                a.threads = Some(value()?.parse().map_err(|e| format!("--threads: {e}"))?)
            }
            "--scenes" => a.scenes = value()?.split(',').map(str::to_string).collect(),
            "--child" => a.child = Some(value()?.into()),
            "--peers" => a.peers = Some(value()?.into()),
            "-h" | "--help" => return Err(USAGE.into()),
            other => return Err(format!("unknown argument {other}\n{USAGE}")),
        }
    }
    if a.runs == 0 {
        return Err("--runs must be at least 1".into());
    }
    let known = |s: &str| ALL.contains(&s) || SWEEP.contains(&s) || GLB.contains(&s);
    if let Some(bad) = a.scenes.iter().find(|s| !known(s)) {
        return Err(format!("unknown scene {bad}\n{USAGE}"));
    }
    Ok(a)
}

fn main() -> ExitCode {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("lumen-bench: {e}");
            return ExitCode::FAILURE;
        }
    };
    let result = match &args.child {
        Some(scene) => child(scene, &args).map(|line| println!("{line}")),
        None => parent(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("lumen-bench: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Writes scene `name` (and its mesh) into `dir` unless already there; returns its path (RON,
/// or for `blob_*_glb` the blob scene's `.glb`).
fn generate(name: &str, dir: &Path) -> Result<PathBuf, String> {
    if let Some(base) = name.strip_suffix("_glb") {
        let ron = generate(base, dir)?;
        let glb = dir.join(format!("{name}.glb"));
        let desc = lumen_scene::load(&ron).map_err(|e| e.to_string())?;
        let bytes =
            lumen_gltf::write(&desc, lumen_gltf::WriteFormat::Glb).map_err(|e| e.to_string())?;
        std::fs::write(&glb, bytes).map_err(|e| format!("{}: {e}", glb.display()))?;
        return Ok(glb);
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let write = |file: &str, text: &str| {
        let p = dir.join(file);
        std::fs::write(&p, text).map_err(|e| format!("{}: {e}", p.display()))
    };
    let ron = dir.join(format!("{name}.ron"));
    let cells = match name {
        "blob_10k" => Some(29),
        "blob_100k" => Some(91),
        "blob_1m" => Some(289),
        "blob_4m" => Some(577),
        _ => None,
    };
    if let Some(n) = cells {
        write("ground.obj", lumen_tools::blob::GROUND_OBJ)?;
        // The mesh depends on n and the seed only: regenerate only when missing.
        let mesh = format!("blob_n{n}_s12345.obj");
        let path = dir.join(&mesh);
        if !path.exists() {
            let (positions, faces) = lumen_tools::blob::blob(n, 12345, 0.12);
            let tmp = dir.join(format!("{mesh}.tmp"));
            lumen_tools::blob::write_obj(&tmp, &positions, &faces)
                .map_err(|e| format!("{}: {e}", tmp.display()))?;
            std::fs::rename(&tmp, &path).map_err(|e| format!("{}: {e}", path.display()))?;
        }
        write(
            &format!("{name}.ron"),
            &lumen_tools::blob::scene_ron(&mesh, 1920, 1080),
        )?;
    } else if name == "spheres_10k" || name == "ellipsoids_10k" {
        let mut scene = sphere_field(&SphereField {
            count: 10_000,
            seed: 4242,
            extent: 40.0,
            min_radius: 0.1,
            max_radius: 0.3,
            materials: 16,
            width: 1920,
            height: 1080,
        });
        if name == "ellipsoids_10k" {
            squash(&mut scene.objects);
        }
        write(&format!("{name}.ron"), &to_ron(&scene))?;
    } else {
        // lights_N: N / 8 rows of 8 lights (the sweep), 8 x 8 for lights_64.
        let rows = match name {
            "lights_8" => 1,
            "lights_16" => 2,
            "lights_32" => 4,
            _ => 8,
        };
        let scene = light_grid(&LightGrid {
            nx: 8,
            nz: rows,
            seed: 64,
            width: 1920,
            image_height: 1080,
            ..LightGrid::default()
        });
        write(&format!("{name}.ron"), &to_ron(&scene))?;
    }
    Ok(ron)
}

/// Gives every sphere a general `matrix`: stretched, flattened and turned about its own
/// centre, which makes it an ellipsoid (deterministic: by its index only).
fn squash(objects: &mut [lumen_scene::format::Object]) {
    use glam::{Affine3A, Vec3};
    for (i, object) in objects.iter_mut().enumerate() {
        if let lumen_scene::format::Object::Sphere { center, matrix, .. } = object {
            let c = glam::DVec3::from(*center).as_vec3();
            let k = i as f32;
            let scale = Vec3::new(
                1.0 + (k * 0.37).fract(),
                0.35 + 0.4 * (k * 0.61).fract(),
                1.0,
            );
            let map = Affine3A::from_translation(c)
                * Affine3A::from_rotation_y(k * 2.399)
                * Affine3A::from_scale(scale)
                * Affine3A::from_translation(-c);
            let wide = glam::DAffine3::from_mat3_translation(
                glam::Mat3::from(map.matrix3).as_dmat3(),
                glam::Vec3::from(map.translation).as_dvec3(),
            );
            *matrix = Some(lumen_scene::format::Matrix::from_affine(wide));
        }
    }
}

/// One scene's figures, as the child measures them.
#[derive(Clone, Debug, Default)]
struct Figures {
    scene: String,
    prims: usize,
    width: u32,
    height: u32,
    runs: usize,
    load_s: f64,
    build_s: f64,
    /// The BVH part of the build (`Geometry::build_times`).
    bvh_s: f64,
    render_s: f64,
    write_s: f64,
    total_s: f64,
    primary_rays: u64,
    shadow_rays: u64,
    shadow_rays_skipped: u64,
    peak_mb: f64,
    geometry_bytes: usize,
}

impl Figures {
    fn json(&self) -> String {
        let rate = |n: u64| n as f64 / self.render_s / 1e6;
        format!(
            "{{\"scene\":\"{}\",\"prims\":{},\"width\":{},\"height\":{},\"runs\":{},\
\"load_s\":{:.4},\"build_s\":{:.4},\"bvh_s\":{:.4},\"render_s\":{:.4},\"write_s\":{:.4},\"total_s\":{:.4},\
\"primary_rays\":{},\"shadow_rays\":{},\"shadow_rays_skipped\":{},\
\"primary_mrays_s\":{:.3},\"shadow_mrays_s\":{:.3},\"all_mrays_s\":{:.3},\
\"peak_mb\":{:.1},\"geometry_bytes\":{},\"geometry_bytes_per_prim\":{:.1}}}",
            self.scene,
            self.prims,
            self.width,
            self.height,
            self.runs,
            self.load_s,
            self.build_s,
            self.bvh_s,
            self.render_s,
            self.write_s,
            self.total_s,
            self.primary_rays,
            self.shadow_rays,
            self.shadow_rays_skipped,
            rate(self.primary_rays),
            rate(self.shadow_rays),
            rate(self.primary_rays + self.shadow_rays),
            self.peak_mb,
            self.geometry_bytes,
            self.geometry_bytes as f64 / self.prims.max(1) as f64,
        )
    }

    /// Reads back what `json` wrote (the child's one line; no general JSON parser needed).
    fn from_json(line: &str) -> Option<Figures> {
        let field = |key: &str| -> Option<&str> {
            let start = line.find(&format!("\"{key}\":"))? + key.len() + 3;
            let rest = &line[start..];
            let end = rest.find([',', '}'])?;
            Some(rest[..end].trim_matches('"'))
        };
        let num = |key: &str| field(key)?.parse::<f64>().ok();
        Some(Figures {
            scene: field("scene")?.to_string(),
            prims: num("prims")? as usize,
            width: num("width")? as u32,
            height: num("height")? as u32,
            runs: num("runs")? as usize,
            load_s: num("load_s")?,
            build_s: num("build_s")?,
            bvh_s: num("bvh_s")?,
            render_s: num("render_s")?,
            write_s: num("write_s")?,
            total_s: num("total_s")?,
            primary_rays: num("primary_rays")? as u64,
            shadow_rays: num("shadow_rays")? as u64,
            shadow_rays_skipped: num("shadow_rays_skipped")? as u64,
            peak_mb: num("peak_mb")?,
            geometry_bytes: num("geometry_bytes")? as usize,
        })
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

/// Peak resident memory of this process so far, in MB (`VmHWM`, Linux).
fn peak_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
            line.split_whitespace().nth(1)?.parse::<f64>().ok()
        })
        .map_or(0.0, |kb| kb / 1024.0)
}

/// The 1-minute load average, to print beside the figures (the machine is shared).
fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "?".into())
}

/// Runs one scene `args.runs` times in this process; returns its JSON line.
fn child(scene: &Path, args: &Args) -> Result<String, String> {
    let name = scene
        .file_stem()
        .map_or("scene".into(), |s| s.to_string_lossy().into_owned());
    let out = scene.with_extension("png");
    // For same-binary comparisons: the beauty pass pixel by pixel instead of in packets.
    if std::env::var_os("LUMEN_BENCH_NO_PACKETS").is_some() {
        lumen_render::set_packet_tiles(false);
    }
    // For same-binary comparisons: camera rays always or never by screen binning.
    match std::env::var("LUMEN_BENCH_BINS").as_deref() {
        Ok("always") => lumen_render::set_camera_binning(lumen_render::CameraBinning::Always),
        Ok("never") => lumen_render::set_camera_binning(lumen_render::CameraBinning::Never),
        _ => {}
    }
    let mut f = Figures {
        scene: name,
        runs: args.runs,
        ..Figures::default()
    };
    let (mut load, mut build, mut bvh, mut render, mut write, mut total) = (
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
    );
    for _ in 0..args.runs {
        let t0 = Instant::now();
        // A .glb goes through the loader the command line uses (lumen-gltf, then the checks);
        // RON through lumen_scene::load, which reads the OBJ files.
        let desc = match lumen_load::Kind::of(scene) {
            lumen_load::Kind::Gltf => {
                lumen_load::load_desc(scene, &lumen_load::LoadOptions::default())
                    .map_err(|e| e.to_string())?
                    .0
            }
            _ => lumen_scene::load(scene).map_err(|e| e.to_string())?,
        };
        let mut world = desc.to_world();
        drop(desc);
        let camera = *world.resource::<Camera>();
        world.insert_resource(RenderSettings {
            options: RenderOptions {
                threads: args.threads,
                ..RenderOptions::default()
            },
        });
        let t1 = Instant::now();
        world.insert_resource(Camera {
            width: 1,
            height: 1,
            ..camera
        });
        lumen_render::run(&mut world);
        let t2 = Instant::now();
        world.insert_resource(camera);
        lumen_render::run(&mut world);
        let t3 = Instant::now();
        if let Some(e) = world.get_resource::<lumen_render::RenderError>() {
            return Err(format!("{}: {e}", scene.display()));
        }
        let frame = world
            .remove_resource::<Frame>()
            .ok_or("the scene produced no image")?;
        lumen_render::output::write(&frame, &out).map_err(|e| e.to_string())?;
        let t4 = Instant::now();
        let stats = world
            .get_resource::<LastRenderStats>()
            .map(|s| s.0)
            .unwrap_or_default();
        let geometry = world.resource::<RenderGeometry>();
        f.prims = geometry.geometry.prim_count();
        f.geometry_bytes = geometry.geometry.memory_bytes();
        bvh.push(geometry.geometry.build_times().bvh.as_secs_f64());
        f.width = frame.width;
        f.height = frame.height;
        f.primary_rays = stats.primary_rays;
        f.shadow_rays = stats.shadow_rays;
        f.shadow_rays_skipped = stats.shadow_rays_skipped;
        load.push((t1 - t0).as_secs_f64());
        build.push((t2 - t1).as_secs_f64());
        render.push((t3 - t2).as_secs_f64());
        write.push((t4 - t3).as_secs_f64());
        total.push((t4 - t0).as_secs_f64());
    }
    f.load_s = median(load);
    f.build_s = median(build);
    f.bvh_s = median(bvh);
    f.render_s = median(render);
    f.write_s = median(write);
    f.total_s = median(total);
    f.peak_mb = peak_mb();
    Ok(f.json())
}

/// The medians of several runs' times; the largest of their peaks.
fn combine(runs: Vec<Figures>) -> Option<Figures> {
    let pick = |f: fn(&Figures) -> f64| median(runs.iter().map(f).collect());
    let mut out = runs.first()?.clone();
    out.runs = runs.len();
    out.load_s = pick(|f| f.load_s);
    out.build_s = pick(|f| f.build_s);
    out.bvh_s = pick(|f| f.bvh_s);
    out.render_s = pick(|f| f.render_s);
    out.write_s = pick(|f| f.write_s);
    out.total_s = pick(|f| f.total_s);
    out.peak_mb = runs.iter().map(|f| f.peak_mb).fold(0.0, f64::max);
    Some(out)
}

/// Generates every scene, runs each in a child process per run, prints and writes the table
/// and the JSON.
fn parent(args: &Args) -> Result<(), String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let mut rows = Vec::new();
    let mut loads = Vec::new();
    for name in &args.scenes {
        let t = Instant::now();
        let ron = generate(name, &args.dir)?;
        eprintln!(
            "lumen-bench: {name}: scene ready ({:.1} s), {} runs...",
            t.elapsed().as_secs_f64(),
            args.runs
        );
        loads.push(load_average());
        // One process per run, so that each run's peak memory is that of a fresh process, as
        // a user's `lumen render` would see it.
        let mut runs = Vec::new();
        for _ in 0..args.runs.max(1) {
            let mut cmd = Command::new(&exe);
            cmd.arg("--child").arg(&ron).arg("--runs").arg("1");
            if let Some(t) = args.threads {
                cmd.arg("--threads").arg(t.to_string());
            }
            let output = cmd
                .output()
                .map_err(|e| format!("{}: {e}", exe.display()))?;
            if !output.status.success() {
                return Err(format!(
                    "{name}: {}",
                    String::from_utf8_lossy(&output.stderr).trim()
                ));
            }
            let text = String::from_utf8_lossy(&output.stdout);
            let line = text.lines().last().unwrap_or_default();
            let f =
                Figures::from_json(line).ok_or(format!("{name}: unreadable result {line:?}"))?;
            eprintln!("lumen-bench: {line}");
            runs.push(f);
        }
        rows.push(combine(runs).ok_or(format!("{name}: no run"))?);
    }
    let md = table(&rows, &loads, args);
    println!("{md}");
    if let Some(p) = &args.md {
        std::fs::write(p, document(&md, args)?).map_err(|e| format!("{}: {e}", p.display()))?;
    }
    let json = format!(
        "[\n{}\n]\n",
        rows.iter()
            .map(Figures::json)
            .collect::<Vec<_>>()
            .join(",\n")
    );
    let json_path = args
        .json
        .clone()
        .unwrap_or_else(|| args.dir.join("bench.json"));
    std::fs::write(&json_path, json).map_err(|e| format!("{}: {e}", json_path.display()))?;
    Ok(())
}

/// The whole markdown page: how it was made, the table, and the peers' table if given.
fn document(table: &str, args: &Args) -> Result<String, String> {
    let command: Vec<String> = std::env::args().collect();
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            let l = s.lines().find(|l| l.starts_with("model name"))?;
            Some(l.split(':').nth(1)?.trim().to_string())
        })
        .unwrap_or_else(|| "?".into());
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    let mut s = format!(
        "# Benchmarks\n\nGenerated by `cargo run --release -p lumen-bench -- {}` \
(the scenes are generated into `{}`, not committed). Machine: {cpu}, {cores} cores.\n\n\
## lumen on the generated scenes\n\n{table}",
        command[1..].join(" "),
        args.dir.display()
    );
    if let Some(p) = &args.peers {
        let peers = std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?;
        s.push_str("\n## Side by side with POV-Ray and Embree\n\n");
        s.push_str(&peers);
    }
    Ok(s)
}

fn table(rows: &[Figures], loads: &[String], args: &Args) -> String {
    let mut s = String::new();
    s.push_str(
        "| scene | prims | image | load s | build s | (of which BVH s) | render s | write s | total s | primary Mrays/s | shadow Mrays/s | all Mrays/s | shadow cast | shadow skipped | peak MB | geometry B/prim | load avg |\n\
|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for (f, load) in rows.iter().zip(loads) {
        let rate = |n: u64| n as f64 / f.render_s / 1e6;
        s.push_str(&format!(
            "| {} | {} | {}x{} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2} | {:.2} | {:.2} | {} | {} | {:.0} | {:.0} | {} |\n",
            f.scene,
            f.prims,
            f.width,
            f.height,
            f.load_s,
            f.build_s,
            f.bvh_s,
            f.render_s,
            f.write_s,
            f.total_s,
            rate(f.primary_rays),
            rate(f.shadow_rays),
            rate(f.primary_rays + f.shadow_rays),
            f.shadow_rays,
            f.shadow_rays_skipped,
            f.peak_mb,
            f.geometry_bytes as f64 / f.prims.max(1) as f64,
            load,
        ));
    }
    let threads = args
        .threads
        .map_or("all cores".to_string(), |t| format!("{t} threads"));
    s.push_str(&format!(
        "\nMedians of {} runs per scene, {threads}; each run in a process of its own (peak MB = the largest VmHWM of the runs). \
build s is the whole build phase (ECS extraction and geometry); BVH s is its BVH part \
(binned SAH, collapse to 8-wide nodes, leaf order), timed inside the geometry build. \
Ray rates are rays / render s, with shading included. load avg = the machine's 1-minute load \
average when the scene started (other jobs share the 2 cores).\n",
        args.runs
    ));
    s
}
