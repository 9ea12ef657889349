//! `lumen-far`: error against offset. Random scenes of the foundation's kind
//! (`lumen_tools::far`) are moved as a whole by 10^k (k = 0..=7, a different sign per axis) and
//! rendered by the `lumen` binaries given, in f32 and in f64; each image is compared with the
//! same binary's image of the unmoved scene on the pixels whose outcome does not change under
//! a 0.01-pixel jitter (as lumen-render's `tests/far.rs` does), at 2e-3 abs + 2e-3 rel.
//!
//! ```text
//! cargo run --release -p lumen-accuracy --bin lumen-far -- \
//!     --lumen target/release/lumen --before /tmp/base/target/release/lumen
//! ```
//! prints the markdown table of `docs/accuracy.md` ("Far from the origin").

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use lumen_render::{double, Precision, RenderOptions, RenderSettings};
use lumen_scene::format::Scene;
use lumen_tools::far::{moved, random_scene};

/// One binary and precision: a column of the table.
struct Column {
    label: String,
    lumen: PathBuf,
    f64: bool,
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("lumen-far: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), String> {
    let mut args = std::env::args().skip(1);
    let (mut lumen, mut before, mut seeds) = (None, None, 3u64);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--lumen" => lumen = args.next().map(PathBuf::from),
            "--before" => before = args.next().map(PathBuf::from),
            "--seeds" => {
                seeds = args
                    .next()
                    .and_then(|s| s.parse().ok())
                    .ok_or("--seeds N")?
            }
            other => return Err(format!("unknown argument {other}")),
        }
    }
    let lumen = lumen.ok_or("--lumen PATH is required")?;
    let mut columns = Vec::new();
    if let Some(b) = before {
        columns.push(Column {
            label: "f32 before".into(),
            lumen: b,
            f64: false,
        });
    }
    columns.push(Column {
        label: "f32".into(),
        lumen: lumen.clone(),
        f64: false,
    });
    columns.push(Column {
        label: "f64".into(),
        lumen,
        f64: true,
    });
    let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
    let meshes = dir.path().join("meshes");
    std::fs::create_dir_all(&meshes).map_err(|e| e.to_string())?;
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    std::fs::copy(root.join("scenes/meshes/blob.obj"), meshes.join("blob.obj"))
        .map_err(|e| format!("copy the mesh: {e}"))?;
    // rows[k][c] = (wrong stable pixels, stable pixels, largest error) over all seeds.
    let mut rows = vec![vec![(0usize, 0usize, 0.0f32); columns.len()]; 8];
    for seed in 1..=seeds {
        let scene = random_scene(seed);
        let stable = stable_pixels(&scene, dir.path())?;
        for (c, column) in columns.iter().enumerate() {
            let origin = render(column, &scene, dir.path(), "origin")?;
            for (k, row) in rows.iter_mut().enumerate() {
                let o = 10f64.powi(k as i32);
                let far = render(
                    column,
                    &moved(&scene, (o, -0.7 * o, 0.4 * o)),
                    dir.path(),
                    "far",
                )?;
                let (wrong, count, worst) = compare(&far, &origin, &stable);
                let cell = &mut row[c];
                *cell = (cell.0 + wrong, cell.1 + count, cell.2.max(worst));
            }
        }
    }
    print_table(&columns, &rows, seeds);
    Ok(())
}

fn print_table(columns: &[Column], rows: &[Vec<(usize, usize, f32)>], seeds: u64) {
    let mut head = String::from("| offset |");
    let mut rule = String::from("|---|");
    for c in columns {
        head.push_str(&format!(
            " {}: wrong pixels | {}: largest error |",
            c.label, c.label
        ));
        rule.push_str("---|---|");
    }
    println!("{head}\n{rule}");
    for (k, row) in rows.iter().enumerate() {
        let mut line = format!("| 1e{k} |");
        for (wrong, count, worst) in row {
            let share = 100.0 * *wrong as f64 / (*count).max(1) as f64;
            line.push_str(&format!(" {share:.3} % | {worst:.1e} |"));
        }
        println!("{line}");
    }
    println!("\n({seeds} random scenes of 160x120; offset (o, -0.7 o, 0.4 o) for o = 10^k.)");
}

/// Renders `scene` with one column's binary into an EXR and reads it back.
fn render(column: &Column, scene: &Scene, dir: &Path, name: &str) -> Result<Vec<f32>, String> {
    let ron = lumen_scene::format::to_string(scene).map_err(|e| e.to_string())?;
    let path = dir.join(format!("{name}.ron"));
    std::fs::write(&path, ron).map_err(|e| e.to_string())?;
    let out = dir.join(format!("{name}.exr"));
    let mut cmd = Command::new(&column.lumen);
    cmd.arg("render")
        .arg(&path)
        .arg("-o")
        .arg(&out)
        .arg("--quiet");
    if column.f64 {
        cmd.args(["--precision", "f64"]);
    }
    let status = cmd
        .status()
        .map_err(|e| format!("{}: {e}", column.lumen.display()))?;
    if !status.success() {
        return Err(format!(
            "{} failed on {}",
            column.lumen.display(),
            path.display()
        ));
    }
    let image = image::open(&out).map_err(|e| e.to_string())?;
    Ok(image.to_rgb32f().into_raw())
}

/// Pixels whose object and occlusions are the same under a 0.01-pixel jitter (f64, at the origin).
fn stable_pixels(scene: &Scene, dir: &Path) -> Result<Vec<bool>, String> {
    let desc = lumen_scene::check(scene, &dir.join("origin.ron")).map_err(|e| e.to_string())?;
    let mut world = desc.to_world();
    world.insert_resource(RenderSettings {
        options: RenderOptions {
            precision: Precision::F64,
            ..Default::default()
        },
    });
    lumen_render::run(&mut world);
    double::with_view(&world, |view| double::stable_pixels(view, 0.01))
        .ok_or_else(|| "no f64 render data".to_string())
}

/// Wrong stable pixels, stable pixels, and the largest channel error on them.
fn compare(a: &[f32], b: &[f32], stable: &[bool]) -> (usize, usize, f32) {
    let (mut wrong, mut count, mut worst) = (0, 0, 0.0f32);
    for (k, s) in stable.iter().enumerate() {
        if !s {
            continue;
        }
        count += 1;
        let mut bad = false;
        for c in 0..3 {
            let (x, y) = (a[3 * k + c], b[3 * k + c]);
            let err = (x - y).abs();
            worst = worst.max(err);
            bad |= err > 2e-3 + 2e-3 * y.abs() || err.is_nan();
        }
        wrong += usize::from(bad);
    }
    (wrong, count, worst)
}
