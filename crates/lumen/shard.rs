//! `--shard K/N`, `--shard auto` and `--skip-existing`: one part of a render, started by a
//! batch engine (or by hand), to be joined by `lumen merge`.
//!
//! `auto` reads the part from the engine's environment: a Slurm job array
//! (`SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN` of `SLURM_ARRAY_TASK_COUNT`, step 1), a
//! Kubernetes Indexed Job (`JOB_COMPLETION_INDEX`, with `--shard-count`), or an AWS Batch
//! array job (`AWS_BATCH_JOB_ARRAY_INDEX` of `AWS_BATCH_JOB_ARRAY_SIZE`). Environment values
//! are user input: anything unexpected is an error message, never a panic.

use std::path::Path;
use std::time::Instant;

use lumen_render::sampling::Sampling;
use lumen_render::shard::{self, ShardMeta, LAYOUT};
use lumen_render::{Precision, Progress, RenderRows, RenderSettings, RowFrame};
use lumen_scene::{format, SceneDesc};

use crate::load::InputArgs;
use crate::progress::ProgressBar;
use crate::{CliError, RenderArgs};

/// The command line's options for rendering one part (flattened into `render`).
#[derive(clap::Args, Clone, Debug, Default)]
pub struct ShardArgs {
    /// Render only part K of N (0-based, `K/N`) as an EXR shard for `lumen merge`, or `auto`
    /// to take K and N from a Slurm array, Kubernetes Indexed Job or AWS Batch array job.
    /// With --frames: only the part's share of the frames, each whole.
    #[arg(long, value_parser = parse_shard)]
    pub shard: Option<ShardSpec>,
    /// The number of parts for `--shard auto` under Kubernetes (which gives only the index):
    /// the Indexed Job's `completions`.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub shard_count: Option<u32>,
    /// Keep an output that is already there and valid: a shard of this very render, or with
    /// --frames a readable image of the frame's size. Anything else is rendered again.
    #[arg(long)]
    pub skip_existing: bool,
}

/// `--shard`'s value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShardSpec {
    /// Part `k` of `n`.
    Part {
        /// The part, `0..n`.
        k: u32,
        /// The number of parts.
        n: u32,
    },
    /// From the batch engine's environment.
    Auto,
}

/// Parses `K/N` (0 <= K < N) or `auto`.
pub fn parse_shard(s: &str) -> Result<ShardSpec, String> {
    if s == "auto" {
        return Ok(ShardSpec::Auto);
    }
    let usage = || format!("{s:?}: expected K/N with 0 <= K < N (part K of N, from 0), or auto");
    let (k, n) = s.split_once('/').ok_or_else(usage)?;
    let (k, n) = (k.trim().parse::<u32>(), n.trim().parse::<u32>());
    match (k, n) {
        (Ok(k), Ok(n)) if k < n => Ok(ShardSpec::Part { k, n }),
        _ => Err(usage()),
    }
}

/// Why the part to render could not be found out.
#[derive(Debug, thiserror::Error)]
pub enum ShardError {
    /// A batch engine's variable is malformed or inconsistent.
    #[error("--shard auto: {0}")]
    Engine(String),
    /// No engine's variables are set.
    #[error("--shard auto: no batch engine found: none of SLURM_ARRAY_TASK_ID (Slurm job arrays), JOB_COMPLETION_INDEX (Kubernetes Indexed Jobs) and AWS_BATCH_JOB_ARRAY_INDEX (AWS Batch array jobs) is set; pass --shard K/N instead")]
    NoEngine,
    /// The options do not fit a shard.
    #[error("--shard: {0}")]
    Usage(String),
    /// The shard file could not be written or read.
    #[error(transparent)]
    File(#[from] shard::ShardError),
    /// The shards could not be merged.
    #[error(transparent)]
    Merge(#[from] shard::MergeError),
    /// The scene could not be hashed.
    #[error(transparent)]
    Hash(#[from] lumen_scene::HashError),
}

/// The part `(k, n)` that `spec` names, reading an engine's variables through `env`.
pub fn resolve(
    spec: ShardSpec,
    count: Option<u32>,
    env: &dyn Fn(&str) -> Option<String>,
) -> Result<(u32, u32), ShardError> {
    if let ShardSpec::Part { k, n } = spec {
        return Ok((k, n));
    }
    let var = |name: &str| -> Result<Option<u64>, ShardError> {
        match env(name) {
            None => Ok(None),
            Some(v) => v.trim().parse::<u64>().map(Some).map_err(|_| {
                ShardError::Engine(format!("{name}={v:?} is not a whole number >= 0"))
            }),
        }
    };
    let need = |name: &str, engine: &str| -> Result<u64, ShardError> {
        var(name)?
            .ok_or_else(|| ShardError::Engine(format!("{engine} sets {name}, but it is not set")))
    };
    let (k, n, engine) = if let Some(id) = var("SLURM_ARRAY_TASK_ID")? {
        let slurm = "a Slurm job array";
        if let Some(step) = var("SLURM_ARRAY_TASK_STEP")? {
            if step != 1 {
                return Err(ShardError::Engine(format!(
                    "SLURM_ARRAY_TASK_STEP={step}: an array with a step leaves gaps in the parts; submit --array=0-{{N-1}} (step 1)"
                )));
            }
        }
        let min = need("SLURM_ARRAY_TASK_MIN", slurm)?;
        let count = need("SLURM_ARRAY_TASK_COUNT", slurm)?;
        let k = id.checked_sub(min).ok_or_else(|| {
            ShardError::Engine(format!(
                "SLURM_ARRAY_TASK_ID={id} is below SLURM_ARRAY_TASK_MIN={min}"
            ))
        })?;
        (
            k,
            count,
            "SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN of SLURM_ARRAY_TASK_COUNT",
        )
    } else if let Some(index) = var("JOB_COMPLETION_INDEX")? {
        let n = count.ok_or_else(|| {
            ShardError::Engine(format!(
                "JOB_COMPLETION_INDEX={index} (Kubernetes Indexed Job) gives no count: pass --shard-count N (the Job's completions)"
            ))
        })?;
        (index, u64::from(n), "JOB_COMPLETION_INDEX of --shard-count")
    } else if let Some(index) = var("AWS_BATCH_JOB_ARRAY_INDEX")? {
        let size = need("AWS_BATCH_JOB_ARRAY_SIZE", "an AWS Batch array job")?;
        (
            index,
            size,
            "AWS_BATCH_JOB_ARRAY_INDEX of AWS_BATCH_JOB_ARRAY_SIZE",
        )
    } else {
        return Err(ShardError::NoEngine);
    };
    if let Some(c) = count {
        if u64::from(c) != n {
            return Err(ShardError::Engine(format!(
                "--shard-count {c} disagrees with the engine's count {n} ({engine})"
            )));
        }
    }
    if n == 0 || k >= n || n > u64::from(u32::MAX) {
        return Err(ShardError::Engine(format!(
            "part {k} of {n} ({engine}) is not a part: the array must be contiguous, 0..N-1 after its first index"
        )));
    }
    Ok((k as u32, n as u32))
}

/// The part `--shard` asks for, if any, from the process environment.
pub fn part_of(args: &ShardArgs) -> Result<Option<(u32, u32)>, ShardError> {
    match args.shard {
        None if args.shard_count.is_some() => {
            Err(ShardError::Usage("--shard-count needs --shard auto".into()))
        }
        None => Ok(None),
        Some(spec) => resolve(spec, args.shard_count, &|name| std::env::var(name).ok()).map(Some),
    }
}

/// The frames of part `(k, n)` of `frames`: every `n`-th, from the `k`-th.
pub fn frames_of(frames: &[i64], part: Option<(u32, u32)>) -> Vec<i64> {
    match part {
        None => frames.to_vec(),
        Some((k, n)) => frames
            .iter()
            .enumerate()
            .filter(|(i, _)| *i as u64 % u64::from(n) == u64::from(k))
            .map(|(_, &f)| f)
            .collect(),
    }
}

/// The render options that change pixels, as shard files record them.
fn options_text(settings: &RenderSettings) -> String {
    let sampling = match settings.options.sampling {
        Sampling::Center | Sampling::Stratified(0 | 1) => "spp=1".to_string(),
        Sampling::Stratified(n) => format!("spp={n}"),
        Sampling::Adaptive { max_spp, threshold } => {
            format!("adaptive={threshold:?} spp={max_spp}")
        }
    };
    let precision = match settings.options.precision {
        Precision::F32 => "f32",
        Precision::F64 => "f64",
    };
    format!("{sampling} precision={precision}")
}

/// The checked scene and its format types (what the content hash covers), reading it once.
fn load_both(path: &Path, input: &InputArgs) -> Result<(SceneDesc, format::Scene), CliError> {
    let meshes = std::sync::Arc::new(lumen_scene::MeshCache::new());
    let loaded = crate::load::load_all(path, input, &meshes)?;
    Ok((loaded.desc, loaded.scene))
}

/// `lumen render SCENE -o OUT.exr --shard K/N`: renders part `k` of `n` to `OUT.exr`.
pub fn render_part(args: &RenderArgs, (k, n): (u32, u32)) -> Result<(), CliError> {
    let start = Instant::now();
    if lumen_render::output::OutputFormat::from_path(&args.output)?
        != lumen_render::output::OutputFormat::Exr
    {
        let why =
            "a shard is an EXR file: write it to a .exr path (merge it to PNG with `lumen merge`)";
        return Err(ShardError::Usage(why.into()).into());
    }
    if !args.aov.is_empty() {
        return Err(ShardError::Usage("--aov cannot be combined with --shard".into()).into());
    }
    let (desc, scene) = load_both(&args.scene, &args.input.quiet(args.quiet))?;
    let mut world = crate::world_for(&desc, args.size, args.threads);
    crate::apply_options(&mut world, args)?;
    let camera = *world.resource::<lumen_scene::Camera>();
    let meta = ShardMeta {
        scene: lumen_scene::content_hash(&scene, &args.scene).map_err(ShardError::from)?,
        options: options_text(world.resource::<RenderSettings>()),
        width: camera.width,
        height: camera.height,
        k,
        n,
        layout: LAYOUT.name(),
        version: env!("CARGO_PKG_VERSION").to_string(),
    };
    let out = args.output.display();
    if args.shard.skip_existing && args.output.exists() {
        match shard::read_shard(&args.output) {
            Ok((found, _)) if found == meta => {
                if !args.quiet {
                    eprintln!(
                        "lumen: {out}: part {k}/{n} is already there and valid: kept (0 rendered)"
                    );
                }
                return Ok(());
            }
            Ok(_) => eprintln!("lumen: {out}: a shard of another render: rendering it again"),
            Err(e) => eprintln!("lumen: {e}: rendering it again"),
        }
    }
    let rows = meta.rows();
    let count = rows.len() as u32;
    world.insert_resource(RenderRows(rows));
    let progress = Progress::default();
    world.insert_resource(progress.clone());
    let bar = (!args.quiet).then(|| ProgressBar::start(progress, count));
    lumen_render::run(&mut world);
    drop(bar);
    if let Some(e) = world.get_resource::<lumen_render::RenderError>() {
        return Err(CliError::Render {
            scene: args.scene.clone(),
            source: e.clone(),
        });
    }
    let part = world
        .remove_resource::<RowFrame>()
        .ok_or(CliError::NoImage)?;
    shard::write_shard(&args.output, &meta, &part).map_err(ShardError::from)?;
    if !args.quiet {
        eprintln!(
            "lumen: wrote {out} (part {k}/{n}: {count} of {} rows of {}x{}) in {:.2} s",
            meta.height,
            meta.width,
            meta.height,
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

/// `lumen merge`'s arguments.
#[derive(clap::Args)]
pub struct MergeArgs {
    /// The whole image; the extension (.png or .exr) chooses the format.
    #[arg(short, long)]
    pub output: std::path::PathBuf,
    /// The shard files, every part exactly once, in any order.
    #[arg(required = true)]
    pub shards: Vec<std::path::PathBuf>,
    /// Print nothing but errors.
    #[arg(short, long)]
    pub quiet: bool,
}

/// `lumen merge -o OUT SHARD...`: checks the parts and writes the whole image atomically.
pub fn merge(args: &MergeArgs) -> Result<(), CliError> {
    let start = Instant::now();
    lumen_render::output::OutputFormat::from_path(&args.output)?;
    let frame = shard::merge(&args.shards).map_err(ShardError::from)?;
    // Quantised (for PNG) only now, from the whole image, exactly as `render` does.
    lumen_render::output::write(&frame, &args.output)?;
    if !args.quiet {
        eprintln!(
            "lumen: merged {} parts into {} ({}x{}) in {:.2} s",
            args.shards.len(),
            args.output.display(),
            frame.width,
            frame.height,
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

/// Whether `path` holds a complete image of `width x height` (what `--skip-existing` keeps
/// of a frame).
pub fn frame_is_complete(path: &Path, width: u32, height: u32) -> bool {
    lumen_render::shard::image_is_complete(path, width, height)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |name| {
            vars.iter()
                .find(|(n, _)| *n == name)
                .map(|(_, v)| v.to_string())
        }
    }

    fn auto(vars: &[(&str, &str)], count: Option<u32>) -> Result<(u32, u32), String> {
        resolve(ShardSpec::Auto, count, &env(vars)).map_err(|e| e.to_string())
    }

    #[test]
    fn shard_specs_parse() {
        assert_eq!(parse_shard("2/7"), Ok(ShardSpec::Part { k: 2, n: 7 }));
        assert_eq!(parse_shard("auto"), Ok(ShardSpec::Auto));
        for bad in ["7/7", "1", "-1/3", "a/b", "1/0", "", "1/2/3"] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn engines_give_the_part() {
        let slurm = [
            ("SLURM_ARRAY_TASK_ID", "12"),
            ("SLURM_ARRAY_TASK_MIN", "10"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
            ("SLURM_ARRAY_TASK_STEP", "1"),
        ];
        assert_eq!(auto(&slurm, None), Ok((2, 4)));
        assert_eq!(auto(&[("JOB_COMPLETION_INDEX", "3")], Some(5)), Ok((3, 5)));
        let aws = [
            ("AWS_BATCH_JOB_ARRAY_INDEX", "0"),
            ("AWS_BATCH_JOB_ARRAY_SIZE", "2"),
        ];
        assert_eq!(auto(&aws, None), Ok((0, 2)));
    }

    #[test]
    fn bad_engine_variables_are_messages() {
        let e = auto(&[], None).unwrap_err();
        for name in [
            "SLURM_ARRAY_TASK_ID",
            "JOB_COMPLETION_INDEX",
            "AWS_BATCH_JOB_ARRAY_INDEX",
        ] {
            assert!(e.contains(name), "{e}");
        }
        let stepped = [
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
            ("SLURM_ARRAY_TASK_STEP", "2"),
        ];
        assert!(auto(&stepped, None)
            .unwrap_err()
            .contains("SLURM_ARRAY_TASK_STEP=2"));
        let gap = [
            ("SLURM_ARRAY_TASK_ID", "7"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_COUNT", "5"),
        ];
        assert!(auto(&gap, None).unwrap_err().contains("contiguous"));
        let e = auto(&[("JOB_COMPLETION_INDEX", "1")], None).unwrap_err();
        assert!(e.contains("--shard-count"), "{e}");
        let e = auto(&[("JOB_COMPLETION_INDEX", "x1")], Some(3)).unwrap_err();
        assert!(e.contains("JOB_COMPLETION_INDEX=\"x1\""), "{e}");
        let e = auto(&[("JOB_COMPLETION_INDEX", "3")], Some(3)).unwrap_err();
        assert!(e.contains("not a part"), "{e}");
        let e = auto(&[("AWS_BATCH_JOB_ARRAY_INDEX", "1")], None).unwrap_err();
        assert!(e.contains("AWS_BATCH_JOB_ARRAY_SIZE"), "{e}");
        let huge = [("AWS_BATCH_JOB_ARRAY_INDEX", "99999999999999999999999")];
        assert!(auto(&huge, None).unwrap_err().contains("whole number"));
        let below = [
            ("SLURM_ARRAY_TASK_ID", "1"),
            ("SLURM_ARRAY_TASK_MIN", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "2"),
        ];
        assert!(auto(&below, None).unwrap_err().contains("below"));
    }

    #[test]
    fn frames_are_dealt_round_robin() {
        let frames: Vec<i64> = (1..=10).collect();
        assert_eq!(frames_of(&frames, Some((1, 4))), vec![2, 6, 10]);
        assert_eq!(frames_of(&frames, Some((0, 1))), frames);
        assert!(frames_of(&frames[..2], Some((3, 4))).is_empty());
    }
}
