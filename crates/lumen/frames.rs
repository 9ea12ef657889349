//! `--frames A..B`: one image per frame, the script reading `frame`.
//!
//! Frame `n` of `-o out.png` is written to `out_NNNN.png` (at least four digits, so
//! `out_0001.png`, ..., `out_12345.png`). When there are at least as many frames as
//! threads, frames render side by side, one thread each (splitting an image is not worth
//! it then); otherwise one after the other, each image split over all threads. The images
//! are the same either way.

use std::ops::RangeInclusive;
use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;

use crate::load::load_scene_with;
use crate::{CliError, RenderArgs};

/// Most frames one command renders.
pub const MAX_FRAMES: u64 = 100_000;

/// A range of frames: `A..B` (both included) or a single `N`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Frames {
    /// First frame.
    pub first: i64,
    /// Last frame (included).
    pub last: i64,
}

impl Frames {
    /// The frames in order.
    pub fn range(&self) -> RangeInclusive<i64> {
        self.first..=self.last
    }
}

/// Parses `A..B` or `A..=B` (B included either way) or `N`.
pub fn parse_frames(s: &str) -> Result<Frames, String> {
    let (a, b) = match s.split_once("..") {
        Some((a, b)) => (a, b.strip_prefix('=').unwrap_or(b)),
        None => (s, s),
    };
    let number = |t: &str| {
        t.trim()
            .parse::<i64>()
            .map_err(|e| format!("{t:?} is not a frame number: {e}"))
    };
    let (first, last) = (number(a)?, number(b)?);
    if first < 0 || last < first {
        return Err(format!(
            "{s:?}: expected A..B with 0 <= A <= B (frames A to B, both included)"
        ));
    }
    if (last - first) as u64 >= MAX_FRAMES {
        return Err(format!("{s:?}: more than {MAX_FRAMES} frames"));
    }
    Ok(Frames { first, last })
}

/// The output path of `frame`: `out.png` → `out_0007.png`.
pub fn frame_path(output: &Path, frame: i64) -> PathBuf {
    let stem = output
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let name = match output.extension() {
        Some(ext) => format!("{stem}_{frame:04}.{}", ext.to_string_lossy()),
        None => format!("{stem}_{frame:04}"),
    };
    output.with_file_name(name)
}

/// Renders every frame of `frames` to its own file.
pub fn render_frames(args: &RenderArgs, frames: Frames) -> Result<(), CliError> {
    if !args.aov.is_empty() {
        return Err(CliError::Flags(
            "--aov cannot be combined with --frames (render the frames one by one)",
        ));
    }
    let start = Instant::now();
    let threads = args
        .threads
        .map(|n| n as usize)
        .unwrap_or_else(rayon::current_num_threads);
    let all: Vec<i64> = frames.range().collect();
    let mine = crate::shard::frames_of(&all, crate::shard::part_of(&args.shard)?);
    let count = mine.len();
    let one = |frame: i64, threads: u32| -> Result<PathBuf, CliError> {
        // Warnings about the scene are the same for every frame: print them once.
        let quiet = args.quiet || Some(&frame) != mine.first();
        let desc = load_scene_with(&args.scene, &args.input.quiet(quiet), frame)?;
        let mut world = crate::world_for(&desc, args.size, Some(threads));
        crate::apply_options(&mut world, args)?;
        let path = frame_path(&args.output, frame);
        let camera = *world.resource::<lumen_scene::Camera>();
        if args.shard.skip_existing
            && crate::shard::frame_is_complete(&path, camera.width, camera.height)
        {
            return Ok(path);
        }
        let image = crate::render_world(&mut world, &args.scene, false)?;
        lumen_render::output::write(&image, &path)?;
        if !args.quiet {
            eprintln!("lumen: wrote {}", path.display());
        }
        Ok(path)
    };
    if count >= threads && threads > 1 {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|source| CliError::Threads { threads, source })?;
        pool.install(|| {
            mine.par_iter()
                .map(|&f| one(f, 1))
                .collect::<Result<Vec<_>, _>>()
        })?;
    } else {
        for &frame in &mine {
            one(frame, threads.max(1) as u32)?;
        }
    }
    if !args.quiet {
        eprintln!(
            "lumen: {count} frames in {:.2} s",
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_paths_number_from_the_output_path() {
        assert_eq!(
            frame_path(Path::new("out.png"), 1),
            Path::new("out_0001.png")
        );
        assert_eq!(
            frame_path(Path::new("a/b.c.exr"), 42),
            Path::new("a/b.c_0042.exr")
        );
        assert_eq!(frame_path(Path::new("x"), 12345), Path::new("x_12345"));
    }

    #[test]
    fn frame_ranges_parse() {
        assert_eq!(parse_frames("1..3"), Ok(Frames { first: 1, last: 3 }));
        assert_eq!(parse_frames("1..=3"), Ok(Frames { first: 1, last: 3 }));
        assert_eq!(parse_frames("5"), Ok(Frames { first: 5, last: 5 }));
        assert!(parse_frames("3..1").is_err());
        assert!(parse_frames("-1..2").is_err());
        assert!(parse_frames("a..b").is_err());
        assert!(parse_frames("0..100000").is_err());
    }
}
