//! `shard-balance`: how evenly the part layouts split a render. Loads a scene once, builds its
//! render data once, then renders every part `k/n` of each layout alone (the rows
//! `lumen render --shard k/n` renders) and reports each part's render time, the mean, the
//! slowest, and slowest / mean (1.00 is a perfect split): medians of `--runs`.
//!
//! ```text
//! cargo run --release -p lumen-bench --bin shard-balance -- SCENE.ron [--parts 4] [--runs 3]
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use lumen_render::shard::{Layout, LAYOUT};
use lumen_render::{RenderRows, RowFrame};

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let (mut scene, mut parts, mut runs) = (None, 4u32, 3usize);
    while let Some(a) = args.next() {
        let mut number = |what: &str| -> Option<usize> {
            let v = args.next().and_then(|v| v.parse().ok());
            if v.is_none() {
                eprintln!("shard-balance: {what} needs a whole number");
            }
            v
        };
        match a.as_str() {
            "--parts" => match number("--parts") {
                Some(n) if n >= 1 => parts = n as u32,
                _ => return ExitCode::FAILURE,
            },
            "--runs" => match number("--runs") {
                Some(n) if n >= 1 => runs = n,
                _ => return ExitCode::FAILURE,
            },
            _ => scene = Some(PathBuf::from(a)),
        }
    }
    let Some(scene) = scene else {
        eprintln!("usage: shard-balance SCENE.ron [--parts N] [--runs N]");
        return ExitCode::FAILURE;
    };
    let desc = match lumen_scene::load(&scene) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("shard-balance: {e}");
            return ExitCode::FAILURE;
        }
    };
    let mut world = desc.to_world();
    let camera = *world.resource::<lumen_scene::Camera>();
    // Build the render data (BVH, tables) once with one row; every part after re-renders only.
    world.insert_resource(RenderRows(vec![0]));
    lumen_render::run(&mut world);
    println!(
        "{} at {}x{}, {parts} parts, medians of {runs} runs (render only, data built once)\n",
        scene.display(),
        camera.width,
        camera.height
    );
    println!("| layout | time of each part (s) | mean (s) | slowest (s) | slowest / mean |");
    println!("|---|---|---|---|---|");
    let layouts = [
        Layout::Bands,
        Layout::Interleaved { rows: 32 },
        LAYOUT,
        Layout::Interleaved { rows: 1 },
    ];
    for layout in layouts {
        let mut times = Vec::new();
        for k in 0..parts {
            let rows = layout.rows(camera.height, parts, k);
            let mut samples: Vec<f64> = (0..runs)
                .map(|_| {
                    world.insert_resource(RenderRows(rows.clone()));
                    let t = Instant::now();
                    lumen_render::run(&mut world);
                    let took = t.elapsed().as_secs_f64();
                    world.remove_resource::<RowFrame>();
                    took
                })
                .collect();
            samples.sort_by(f64::total_cmp);
            times.push(samples[samples.len() / 2]);
        }
        let mean = times.iter().sum::<f64>() / times.len() as f64;
        let slowest = times.iter().copied().fold(0.0, f64::max);
        let each: Vec<String> = times.iter().map(|t| format!("{t:.3}")).collect();
        println!(
            "| {} | {} | {mean:.3} | {slowest:.3} | {:.2} |",
            layout.name(),
            each.join(", "),
            slowest / mean
        );
    }
    ExitCode::SUCCESS
}
