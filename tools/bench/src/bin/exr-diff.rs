//! Compares two renders of one scene with a reference render of it:
//! `exr-diff BEFORE.exr AFTER.exr REFERENCE.exr` prints one line,
//! `identical|changed  max|after-before|  max|before-ref|  max|after-ref|  rms before  rms after`,
//! so that a change of the renderer can show each image unchanged or closer to its reference.

use std::process::ExitCode;

fn read(path: &str) -> Result<(u32, u32, Vec<f32>), String> {
    let image = image::open(path).map_err(|e| format!("{path}: {e}"))?;
    let rgb = image.to_rgb32f();
    Ok((rgb.width(), rgb.height(), rgb.into_raw()))
}

/// Largest absolute difference and root mean square difference of two images.
fn diff(a: &[f32], b: &[f32]) -> (f64, f64) {
    let mut max = 0.0f64;
    let mut sum = 0.0f64;
    for (x, y) in a.iter().zip(b) {
        let d = f64::from(*x) - f64::from(*y);
        max = max.max(d.abs());
        sum += d * d;
    }
    (max, (sum / a.len().max(1) as f64).sqrt())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [before, after, reference] = args.as_slice() else {
        eprintln!("usage: exr-diff BEFORE.exr AFTER.exr REFERENCE.exr");
        return ExitCode::from(2);
    };
    let images: Result<Vec<_>, String> =
        [before, after, reference].iter().map(|p| read(p)).collect();
    let images = match images {
        Ok(i) => i,
        Err(e) => {
            eprintln!("exr-diff: {e}");
            return ExitCode::FAILURE;
        }
    };
    if images
        .iter()
        .any(|i| (i.0, i.1) != (images[0].0, images[0].1))
    {
        eprintln!("exr-diff: the images differ in size");
        return ExitCode::FAILURE;
    }
    let (change, _) = diff(&images[0].2, &images[1].2);
    let (before_max, before_rms) = diff(&images[0].2, &images[2].2);
    let (after_max, after_rms) = diff(&images[1].2, &images[2].2);
    let verdict = if images[0].2 == images[1].2 {
        "identical"
    } else if after_rms <= before_rms {
        "closer"
    } else {
        "FARTHER"
    };
    println!(
        "{verdict:9} change {change:.2e}  max to ref {before_max:.2e} -> {after_max:.2e}  rms to ref {before_rms:.3e} -> {after_rms:.3e}"
    );
    ExitCode::SUCCESS
}
