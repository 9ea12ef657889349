//! `lumen`: render, check and inspect lumen scenes from the command line.
//!
//! This is the only crate that knows about the command line; every error of the libraries
//! is reported here, once, as `lumen: error: ...` with a non-zero exit status.
#![forbid(unsafe_code)]

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::Ordering;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use clap::{Parser, Subcommand};
use lumen_render::output::{self, OutputFormat};
use lumen_render::{Frame, Progress, RenderSettings};
use lumen_scene::{Camera, SceneDesc};

/// Largest image side lumen renders, as the scene format allows.
const MAX_SIDE: u32 = 16384;

#[derive(Parser)]
#[command(
    name = "lumen",
    version,
    about = "A CPU ray caster for the five-term luminance model"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene to a .png or .exr image.
    Render(RenderArgs),
    /// Validate a scene and say what is wrong with it, without rendering.
    Check {
        /// The scene file (.ron).
        scene: PathBuf,
    },
}

#[derive(clap::Args)]
struct RenderArgs {
    /// The scene file (.ron).
    scene: PathBuf,
    /// Output image; the extension (.png or .exr) chooses the format.
    #[arg(short, long)]
    output: PathBuf,
    /// Worker threads (default: all cores). The image is the same for every count.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    threads: Option<u32>,
    /// Image width in pixels, overriding the scene's camera.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_SIDE as i64))]
    width: Option<u32>,
    /// Image height in pixels, overriding the scene's camera.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_SIDE as i64))]
    height: Option<u32>,
    /// Print nothing but errors.
    #[arg(short, long)]
    quiet: bool,
}

/// Everything that can stop a command, reported once by `main`.
#[derive(Debug, thiserror::Error)]
enum CliError {
    #[error(transparent)]
    Scene(#[from] lumen_scene::SceneError),
    #[error(transparent)]
    Output(#[from] output::OutputError),
    #[error("{0}")]
    Render(String),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => render(&args),
        Command::Check { scene } => check(&scene),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("lumen: error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn check(scene: &Path) -> Result<(), CliError> {
    let desc = lumen_scene::load(scene)?;
    let c = desc.camera;
    println!(
        "{}: ok: {} objects, {} lights, {} materials, {}x{} pixels",
        scene.display(),
        desc.objects.len(),
        desc.lights.len(),
        desc.materials.len(),
        c.width,
        c.height
    );
    Ok(())
}

fn render(args: &RenderArgs) -> Result<(), CliError> {
    // Refuse a bad output path before spending time on the render.
    OutputFormat::from_path(&args.output)?;
    let start = Instant::now();
    let desc = lumen_scene::load(&args.scene)?;
    let mut world = world_for(&desc, args);
    let camera = *world.resource::<Camera>();
    let progress = Progress::default();
    world.insert_resource(progress.clone());
    let bar = (!args.quiet).then(|| ProgressBar::start(progress, camera.height));
    lumen_render::run(&mut world);
    drop(bar);
    if let Some(e) = world.get_resource::<lumen_render::RenderError>() {
        return Err(CliError::Render(format!("{}: {e}", args.scene.display())));
    }
    let frame = world
        .remove_resource::<Frame>()
        .ok_or_else(|| CliError::Render("the scene produced no image".into()))?;
    output::write(&frame, &args.output)?;
    if !args.quiet {
        eprintln!(
            "lumen: wrote {} ({}x{}) in {:.2} s",
            args.output.display(),
            frame.width,
            frame.height,
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

/// The scene's world with the command line's overrides applied.
fn world_for(desc: &SceneDesc, args: &RenderArgs) -> bevy_ecs::world::World {
    let mut world = desc.to_world();
    let mut camera = *world.resource::<Camera>();
    camera.width = args.width.unwrap_or(camera.width);
    camera.height = args.height.unwrap_or(camera.height);
    world.insert_resource(camera);
    let threads = args.threads.map(|n| n as usize);
    world.insert_resource(RenderSettings {
        options: lumen_render::RenderOptions { threads },
    });
    world
}

/// A progress bar on stderr that appears only if the render takes more than a moment.
struct ProgressBar {
    stop: Option<mpsc::Sender<()>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl ProgressBar {
    fn start(progress: Progress, rows: u32) -> ProgressBar {
        let (stop, stopped) = mpsc::channel::<()>();
        let thread = std::thread::spawn(move || {
            // Quick renders finish before the bar would show: no flicker.
            let waited = stopped.recv_timeout(Duration::from_millis(400));
            if !matches!(waited, Err(mpsc::RecvTimeoutError::Timeout)) {
                return;
            }
            let bar = indicatif::ProgressBar::new(rows as u64);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{spinner} rendering [{bar:40}] {pos}/{len} rows, {eta} left",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            loop {
                bar.set_position(progress.rows_done.load(Ordering::Relaxed));
                match stopped.recv_timeout(Duration::from_millis(100)) {
                    Err(mpsc::RecvTimeoutError::Timeout) => continue,
                    _ => break,
                }
            }
            bar.finish_and_clear();
        });
        ProgressBar {
            stop: Some(stop),
            thread: Some(thread),
        }
    }
}

impl Drop for ProgressBar {
    fn drop(&mut self) {
        drop(self.stop.take());
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
