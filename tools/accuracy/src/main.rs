//! `lumen-accuracy`: speed against error for lumen's sampling settings.
//!
//! For each scene and setting (f32 and f64; one centre ray, stratified 4 and 16, adaptive at
//! several thresholds) it renders `--runs` times, keeps the median time, and compares the
//! image with a converged f64 reference (stratified 256 rays per pixel, `--precision f64`):
//! RMSE, largest absolute error and the share of pixels whose 8-bit PNG value differs. It writes a markdown table
//! (`docs/accuracy.md`) and a plot of time against RMSE (`docs/images/accuracy.png`).
//!
//! ```text
//! cargo run --release -p lumen-accuracy -- --runs 5
//! ```

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use bevy_ecs::world::World;
use glam::Vec3;
use lumen_debug::{ArrowStyle, Color, Overlay};
use lumen_render::sampling::Sampling;
use lumen_render::systems::LastRenderStats;
use lumen_render::{Frame, Precision, RenderOptions, RenderSettings};

const REFERENCE_SPP: u32 = 256;

struct Row {
    scene: String,
    precision: Precision,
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
            |((setting, precision, seconds, rays, frame), vs_other_precision)| {
                let (rmse, max_abs, differ_8bit) = compare(&frame, &reference);
                Row {
                    scene: name.clone(),
                    precision,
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
    let _ = writeln!(s, "\n![time against RMSE](images/accuracy.png)");
    s
}

/// A log-log plot of time (x) against RMSE (y), one colour per scene, drawn with lumen-debug.
fn plot(rows: &[Row], path: &Path) -> Result<(), String> {
    let (w, h) = (720u32, 440u32);
    let mut o =
        Overlay::from_rgb8(w, h, &vec![255u8; (w * h * 3) as usize]).map_err(|e| e.to_string())?;
    let (x0, x1, y0, y1) = (70.0f32, w as f32 - 20.0, h as f32 - 50.0, 30.0f32);
    let pts: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (r.seconds.max(1e-6).log10(), r.rmse.max(1e-9).log10()))
        .collect();
    let (lx0, lx1) = pts
        .iter()
        .fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p.0), a.1.max(p.0)));
    let (ly0, ly1) = pts
        .iter()
        .fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p.1), a.1.max(p.1)));
    let (lx0, lx1) = (lx0.floor(), lx1.ceil().max(lx0.floor() + 1.0));
    let (ly0, ly1) = (ly0.floor(), ly1.ceil().max(ly0.floor() + 1.0));
    let sx = |v: f64| x0 + (x1 - x0) * ((v - lx0) / (lx1 - lx0)) as f32;
    let sy = |v: f64| y0 + (y1 - y0) * ((v - ly0) / (ly1 - ly0)) as f32;
    let axis = ArrowStyle::new(Color::BLACK).with_width(1.0).with_head(0.0);
    o.arrow((x0, y0), (x1, y0), &axis);
    o.arrow((x0, y0), (x0, y1), &axis);
    for d in lx0 as i32..=lx1 as i32 {
        o.text(
            (sx(d as f64) - 10.0, y0 + 8.0),
            &format!("1e{d}"),
            Color::BLACK,
            1,
        );
    }
    for d in ly0 as i32..=ly1 as i32 {
        o.text(
            (8.0, sy(d as f64) - 4.0),
            &format!("1e{d}"),
            Color::BLACK,
            1,
        );
    }
    o.text(
        (x1 - 160.0, y0 + 26.0),
        "render time (s), log",
        Color::BLACK,
        1,
    );
    o.text(
        (x0 + 6.0, y1 - 18.0),
        "RMSE vs reference, log",
        Color::BLACK,
        1,
    );
    let colours = [
        Color::RED,
        Color::BLUE,
        Color::rgb(0, 150, 0),
        Color::ORANGE,
        Color::MAGENTA,
    ];
    let mut scenes: Vec<&str> = rows.iter().map(|r| r.scene.as_str()).collect();
    scenes.dedup();
    let mut legend = Vec::new();
    for (k, scene) in scenes.iter().enumerate() {
        let c = colours[k % colours.len()];
        let line = ArrowStyle::new(c).with_width(1.5).with_head(0.0);
        for precision in [Precision::F32, Precision::F64] {
            let mine: Vec<(f32, f32)> = rows
                .iter()
                .zip(&pts)
                .filter(|(r, _)| r.scene == *scene && r.precision == precision)
                .map(|(_, p)| (sx(p.0), sy(p.1)))
                .collect();
            // Uniform spp (the first three) joined by a line; adaptive points as markers only.
            // f32: circles and diamonds; f64: dots and crosses.
            for pair in mine[..mine.len().min(3)].windows(2) {
                o.arrow(pair[0], pair[1], &line);
            }
            for (i, p) in mine.iter().enumerate() {
                let shape = match (precision, i < 3) {
                    (Precision::F32, true) => lumen_debug::MarkerShape::Circle,
                    (Precision::F32, false) => lumen_debug::MarkerShape::Diamond,
                    (Precision::F64, true) => lumen_debug::MarkerShape::Dot,
                    (Precision::F64, false) => lumen_debug::MarkerShape::Cross,
                };
                o.marker(
                    *p,
                    shape,
                    &ArrowStyle::new(c).with_width(1.5).with_head(8.0),
                );
            }
        }
        legend.push((*scene, c));
    }
    legend.push(("f32: circles spp 1/4/16, diamonds adaptive", Color::GRAY));
    legend.push(("f64: dots spp 1/4/16, crosses adaptive", Color::GRAY));
    o.legend_at(lumen_debug::Corner::TopRight, &legend);
    image::save_buffer(path, &o.to_rgb8(), w, h, image::ColorType::Rgb8).map_err(|e| e.to_string())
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
        .and_then(|_| plot(&rows, &images.join("accuracy.png")));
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
