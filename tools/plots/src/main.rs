//! `lumen-plots`: redraws every figure of lumen's docs from the data files the tools wrote.
//!
//! ```text
//! cargo run -p lumen-plots -- [--docs DIR] [--out IMAGES]
//! ```
//!
//! Reads `DIR/accuracy.md` (written by lumen-accuracy), `DIR/benchmarks.md` (lumen-bench's
//! table and `tools/bench/peers.sh`'s) and `DIR/data/lights.json` (lumen-bench's JSON of the
//! light sweep), and writes `DIR/images/accuracy.svg`, `render-time.svg`, `peak-memory.svg`
//! and `lights.svg` (into `IMAGES` instead with `--out`). A missing data file skips its figures
//! with a message.
#![forbid(unsafe_code)]

use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn main() -> ExitCode {
    let mut docs = PathBuf::from("docs");
    let mut out = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match (a.as_str(), args.next()) {
            ("--docs", Some(dir)) => docs = dir.into(),
            ("--out", Some(dir)) => out = Some(PathBuf::from(dir)),
            _ => {
                eprintln!("usage: lumen-plots [--docs DIR] [--out IMAGES]");
                return ExitCode::FAILURE;
            }
        }
    }
    let images = out.unwrap_or_else(|| docs.join("images"));
    if let Err(e) = std::fs::create_dir_all(&images) {
        eprintln!("lumen-plots: {}: {e}", images.display());
        return ExitCode::FAILURE;
    }
    let read = |name: &str| -> Option<String> {
        let path = docs.join(name);
        match std::fs::read_to_string(&path) {
            Ok(text) => Some(text),
            Err(e) => {
                eprintln!(
                    "lumen-plots: {}: {e} (its figures are skipped)",
                    path.display()
                );
                None
            }
        }
    };
    let mut jobs: Vec<(PathBuf, Result<(), String>)> = Vec::new();
    if let Some(md) = read("accuracy.md") {
        let out = images.join("accuracy.svg");
        jobs.push((out.clone(), lumen_plots::accuracy(&md, &out)));
    }
    if let Some(md) = read("benchmarks.md") {
        let (time, memory) = (
            images.join("render-time.svg"),
            images.join("peak-memory.svg"),
        );
        jobs.push((time.clone(), lumen_plots::render_time(&md, &time)));
        jobs.push((memory.clone(), lumen_plots::peak_memory(&md, &memory)));
    }
    if let Some(json) = read("data/lights.json") {
        let out = images.join("lights.svg");
        jobs.push((out.clone(), lumen_plots::lights(&json, &out)));
    }
    let mut failed = false;
    for (path, result) in jobs {
        match result {
            Ok(()) => println!("wrote {}", show(&path)),
            Err(e) => {
                eprintln!("lumen-plots: {}: {e}", show(&path));
                failed = true;
            }
        }
    }
    if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

fn show(p: &Path) -> String {
    p.display().to_string()
}
