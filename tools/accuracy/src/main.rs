//! `lumen-accuracy`: speed against error for lumen's sampling settings.
//!
//! For each scene and setting (f32 and f64; one centre ray, stratified 4 and 16, adaptive at
//! several thresholds) it renders `--runs` times, keeps the median time, and compares the
//! image with a converged f64 reference (stratified 256 rays per pixel, `--precision f64`):
//! RMSE, largest absolute error and the share of pixels whose 8-bit PNG value differs. It writes a markdown table
//! (`docs/accuracy.md`) and a plot of time against RMSE (`docs/images/accuracy.svg`, drawn by
//! lumen-plots from that table; `cargo run -p lumen-plots` redraws it without measuring).
//!
//! ```text
//! cargo run --release -p lumen-accuracy -- --runs 5
//! ```

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use bevy_ecs::world::World;
use glam::Vec3;
use lumen_render::sampling::Sampling;
use lumen_render::systems::LastRenderStats;
use lumen_render::{Frame, Precision, RenderOptions, RenderSettings};

const REFERENCE_SPP: u32 = 256;

struct Row {
    scene: String,
    setting: String,
    seconds: f64,
    mrays: f64,
    rmse: f64,
    max_abs: f32,
    differ_8bit: f64,
    /// Largest difference from the other precision's image at the same setting: the
    /// rounding error alone, with the sampling error taken out.
    vs_other_precision: f32,
}

/// The settings measured, grouped by precision (each switch of precision rebuilds the BVH).
fn settings() -> Vec<(String, Precision, Sampling)> {
    let mut s = Vec::new();
    for precision in [Precision::F32, Precision::F64] {
        let p = match precision {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        };
        s.push((format!("{p} spp 1 (centre)"), precision, Sampling::Center));
        s.push((format!("{p} spp 4"), precision, Sampling::Stratified(4)));
        s.push((format!("{p} spp 16"), precision, Sampling::Stratified(16)));
        for t in [0.2f32, 0.05, 0.01] {
            s.push((
                format!("{p} adaptive {t} (max 16)"),
                precision,
                Sampling::Adaptive {
                    max_spp: 16,
                    threshold: t,
                },
            ));
        }
    }
    s
}

/// Renders the world's scene with these settings; returns the frame, the rays traced and the
/// seconds the render took (the BVH for the precision is built by an untimed first run).
fn render(world: &mut World, precision: Precision, sampling: Sampling) -> (Frame, u64, f64) {
    let warm = world
        .get_resource::<RenderSettings>()
        .is_some_and(|s| s.options.precision == precision);
    if !warm {
        world.insert_resource(RenderSettings {
            options: RenderOptions {
                threads: None,
                sampling: Sampling::Center,
                precision,
            },
        });
        lumen_render::run(world);
    }
    world.insert_resource(RenderSettings {
        options: RenderOptions {
            threads: None,
            sampling,
            precision,
        },
    });
    let start = Instant::now();
    lumen_render::run(world);
    let seconds = start.elapsed().as_secs_f64();
    let stats = world.resource::<LastRenderStats>().0;
    (
        world.resource::<Frame>().clone(),
        stats.primary_rays + stats.shadow_rays,
        seconds,
    )
}

fn compare(a: &Frame, reference: &Frame) -> (f64, f32, f64) {
    let mut sq = 0.0f64;
    let mut max_abs = 0.0f32;
    let mut differ = 0usize;
    for (p, q) in a.pixels.iter().zip(&reference.pixels) {
        let d = *p - *q;
        sq += (d * d).element_sum() as f64;
        max_abs = max_abs.max(d.abs().max_element());
        let eight = |v: Vec3| [Frame::to_u8(v.x), Frame::to_u8(v.y), Frame::to_u8(v.z)];
        differ += (eight(*p) != eight(*q)) as usize;
    }
    let n = a.pixels.len().max(1) as f64;
    ((sq / (3.0 * n)).sqrt(), max_abs, differ as f64 / n)
}

fn measure(path: &Path, runs: usize) -> Result<Vec<Row>, String> {
    let desc = lumen_scene::load(path).map_err(|e| e.to_string())?;
    let mut world = desc.to_world();
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut measured = Vec::new();
    for (label, precision, sampling) in settings() {
        let mut times = Vec::new();
        let mut last = None;
        for _ in 0..runs.max(1) {
            let (frame, rays, secs) = render(&mut world, precision, sampling);
            times.push(secs);
            last = Some((frame, rays));
        }
        times.sort_by(f64::total_cmp);
        let median = times[times.len() / 2];
        let (frame, rays) = last.ok_or("no run")?;
        eprintln!("{name}: {label} done");
        measured.push((label, precision, median, rays, frame));
    }
    // Last, so that the f64 BVH of the f64 settings is reused.
    let (reference, _, _) = render(
        &mut world,
        Precision::F64,
        Sampling::Stratified(REFERENCE_SPP),
    );
    // The settings come in the same order for each precision.
    let half = measured.len() / 2;
    let other: Vec<f32> = (0..measured.len())
        .map(|k| {
            let twin = if k < half { k + half } else { k - half };
            compare(&measured[k].4, &measured[twin].4).1
        })
        .collect();
    Ok(measured
        .into_iter()
        .zip(other)
        .map(
            |((setting, _precision, seconds, rays, frame), vs_other_precision)| {
                let (rmse, max_abs, differ_8bit) = compare(&frame, &reference);
                Row {
                    scene: name.clone(),
                    setting,
                    seconds,
                    mrays: rays as f64 / seconds / 1e6,
                    rmse,
                    max_abs,
                    differ_8bit,
                    vs_other_precision,
                }
            },
        )
        .collect())
}

fn table(rows: &[Row], runs: usize) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Speed against error\n");
    let _ = writeln!(
        s,
        "Generated by `cargo run --release -p lumen-accuracy -- --runs {runs}` on this project's 2-core machine \
         (median of {runs} runs, all cores). Reference: the same scene at {REFERENCE_SPP} stratified rays per \
         pixel in f64 (`--precision f64`, the same renderer in double precision). Errors are in linear luminance; \
         \"8-bit differ\" is the share of pixels whose PNG value differs from the reference's; the last \
         column compares the f32 and f64 images of the same setting, which isolates the rounding \
         error from the sampling error.\n"
    );
    let _ = writeln!(
        s,
        "| scene | setting | time (s) | Mrays/s | RMSE | max abs error | 8-bit differ | max abs f32 vs f64, same setting |"
    );
    let _ = writeln!(s, "|---|---|---:|---:|---:|---:|---:|---:|");
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {:.3} | {:.1} | {:.2e} | {:.3} | {:.1} % | {:.1e} |",
            r.scene,
            r.setting,
            r.seconds,
            r.mrays,
            r.rmse,
            r.max_abs,
            100.0 * r.differ_8bit,
            r.vs_other_precision
        );
    }
    let _ = writeln!(s, "\n![time against RMSE](images/accuracy.svg)");
    s
}

fn main() -> std::process::ExitCode {
    let mut runs = 3;
    let mut scenes: Vec<PathBuf> = Vec::new();
    let mut out = PathBuf::from("docs");
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--runs" => runs = args.next().and_then(|v| v.parse().ok()).unwrap_or(3),
            "--out" => out = args.next().map(PathBuf::from).unwrap_or(out),
            other => scenes.push(PathBuf::from(other)),
        }
    }
    if scenes.is_empty() {
        scenes = ["showcase.ron", "spot.ron", "mesh.ron"]
            .iter()
            .map(|s| Path::new("scenes").join(s))
            .collect();
    }
    let mut rows = Vec::new();
    for s in &scenes {
        match measure(s, runs) {
            Ok(r) => rows.extend(r),
            Err(e) => {
                eprintln!("lumen-accuracy: {e}");
                return std::process::ExitCode::FAILURE;
            }
        }
    }
    let md = table(&rows, runs);
    let images = out.join("images");
    let written = std::fs::create_dir_all(&images)
        .map_err(|e| e.to_string())
        .and_then(|_| std::fs::write(out.join("accuracy.md"), &md).map_err(|e| e.to_string()))
        .and_then(|_| lumen_plots::accuracy(&md, &images.join("accuracy.svg")));
    match written {
        Ok(()) => {
            print!("{md}");
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("lumen-accuracy: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
