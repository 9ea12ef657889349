//! `lumen`: render, check and inspect lumen scenes from the command line.
//!
//! This is the only crate that knows about the command line; every error of the libraries
//! is reported here, once, as `lumen: error: ...` with a non-zero exit status.
#![forbid(unsafe_code)]

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

mod backend;
mod convert;
mod display;
mod frames;
mod inspect;
mod live;
mod load;
mod progress;
mod shard;
mod signals;

use bevy_ecs::world::World;
use clap::{Parser, Subcommand};
use lumen_render::output::{self, OutputFormat};
use lumen_render::request::{RenderRequest, RequestError, MAX_SIDE, MAX_SPP, MAX_THREADS};
use lumen_render::sampling::Sampling;
use lumen_render::Precision;
use lumen_render::{Frame, Progress, RenderSettings};
use lumen_scene::{Camera, SceneDesc};
use progress::ProgressBar;

#[derive(Parser)]
#[command(
    name = "lumen",
    // The package version and, when built from a git checkout, the commit (see build.rs).
    version = env!("LUMEN_VERSION"),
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
    /// Render with the lighting vectors (n, ld, dr) of sample pixels drawn on top.
    Debug(DebugArgs),
    /// Print everything about one pixel: ray, hit, and every light's vectors and terms.
    Probe(ProbeArgs),
    /// Join the shards of `render --shard` into the whole image (.png or .exr).
    Merge(shard::MergeArgs),
    /// Write any scene (.ron, .rhai, .ray, .glb or .gltf) as a RON scene file, or as glTF 2.0
    /// (-o OUT.glb / OUT.gltf).
    Convert(convert::ConvertArgs),
    /// Serve the live lighting debugger: a local page that re-renders on every save.
    Serve(live::ServeArgs),
    /// Validate a scene and say what is wrong with it, without rendering.
    Check {
        /// The scene file (.ron, .rhai, .ray, .glb or .gltf).
        scene: PathBuf,
        #[command(flatten)]
        input: load::InputArgs,
    },
}

#[derive(clap::Args)]
struct RenderArgs {
    /// The scene file (.ron, .rhai, .ray, .glb or .gltf).
    scene: PathBuf,
    /// Output image; the extension (.png or .exr) chooses the format.
    #[arg(short, long)]
    output: PathBuf,
    /// Worker threads (default: all cores). The image is the same for every count.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_THREADS as i64))]
    threads: Option<u32>,
    #[command(flatten)]
    size: load::SizeArgs,
    /// Print nothing but errors.
    #[arg(short, long)]
    quiet: bool,
    /// Also write term images next to the output, e.g. `--aov diffuse,specular,normal`:
    /// emission, ambient, diffuse, specular, transmission, normal, depth, shadow, object,
    /// clip (OUT.NAME.exr with the values, OUT.NAME.png to look at).
    #[arg(long, value_delimiter = ',')]
    aov: Vec<lumen_render::aov::Aov>,
    /// Camera rays per pixel, through the centres of a grid of cells (box filter). With
    /// --adaptive, the count used where the image needs it. Default 1: the pixel centre.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_SPP as i64))]
    spp: Option<u32>,
    /// Adaptive antialiasing: one ray per pixel, then --spp rays (default 16) wherever a
    /// pixel differs from a neighbour by more than this (in any channel, linear units).
    #[arg(long, value_parser = parse_threshold)]
    adaptive: Option<f32>,
    /// The float type of the render: f32 (the default, fast) or f64 (the reference path: the
    /// same code in double precision, about 1.2-1.4x the time; not with --aov).
    #[arg(long, value_enum, default_value_t = PrecisionArg::F32)]
    precision: PrecisionArg,
    /// With --aov: also one diffuse/specular/transmission image per light (OUT.diffuse.L0.exr, ...).
    #[arg(long)]
    aov_per_light: bool,
    /// Render frames A..B (both included), one image each: -o out.png writes out_0001.png, ...
    #[arg(long, value_parser = frames::parse_frames)]
    frames: Option<frames::Frames>,
    /// Keep running: re-render OUT after every save of the scene or a file it reads.
    #[arg(long)]
    watch: bool,
    /// Also show the image (and the --aov layers, as channels) in a running tev image viewer
    /// at HOST:PORT (tev listens on 127.0.0.1:14158 by default).
    #[arg(long, value_name = "HOST:PORT")]
    display_server: Option<String>,
    #[command(flatten)]
    input: load::InputArgs,
    #[command(flatten)]
    shard: shard::ShardArgs,
}

#[derive(clap::Args)]
struct DebugArgs {
    /// The scene file (.ron, .rhai, .ray, .glb or .gltf).
    scene: PathBuf,
    /// Output image (.png).
    #[arg(short, long)]
    output: PathBuf,
    /// Spacing of the grid of sample pixels.
    #[arg(long, default_value_t = 64, value_parser = clap::value_parser!(u32).range(lumen_render::overlay::MIN_SPACING as i64..=MAX_SIDE as i64))]
    spacing: u32,
    /// Sample these pixels instead of a grid: `X,Y` (repeat the flag for more).
    #[arg(long = "pixel", value_parser = inspect::parse_pixel)]
    pixels: Vec<(u32, u32)>,
    /// Arrow length on screen, in pixels.
    #[arg(long, default_value_t = 24.0)]
    length: f32,
    /// Draw only these lights (indices or names, comma-separated).
    #[arg(long, value_delimiter = ',')]
    lights: Vec<String>,
    /// Do not draw the legend.
    #[arg(long)]
    no_legend: bool,
    /// Do not draw markers for the lights themselves.
    #[arg(long)]
    no_light_markers: bool,
    #[command(flatten)]
    size: load::SizeArgs,
    #[command(flatten)]
    input: load::InputArgs,
}

#[derive(clap::Args)]
struct ProbeArgs {
    /// The scene file (.ron, .rhai, .ray, .glb or .gltf).
    scene: PathBuf,
    /// The pixel: `X,Y` (column from the left, row from the top).
    #[arg(long, value_parser = inspect::parse_pixel)]
    pixel: (u32, u32),
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    size: load::SizeArgs,
    #[command(flatten)]
    input: load::InputArgs,
}

/// Everything that can stop a command, reported once by `main`.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error(transparent)]
    Scene(#[from] lumen_scene::SceneError),
    #[error(transparent)]
    Output(#[from] output::OutputError),
    #[error(transparent)]
    Load(#[from] lumen_load::LoadError),
    #[error(transparent)]
    Shard(#[from] shard::ShardError),
    #[error(transparent)]
    Display(#[from] lumen_tev::TevError),
    #[error(transparent)]
    Request(#[from] RequestError),
    #[error(transparent)]
    Serve(#[from] lumen_serve::ServeError),
    #[error(transparent)]
    Watch(#[from] lumen_session::watch::WatchError),
    #[error(transparent)]
    Overlay(#[from] lumen_render::overlay::OverlayError),
    #[error(transparent)]
    Save(#[from] lumen_scene::SaveError),
    /// The render failed: the scene's file and why.
    #[error("{}: {source}", scene.display())]
    Render {
        scene: PathBuf,
        source: lumen_render::RenderError,
    },
    #[error("{}: {source}", path.display())]
    Gltf {
        path: PathBuf,
        source: lumen_gltf::WriteError,
    },
    #[error("cannot start {threads} threads: {source}")]
    Threads {
        threads: usize,
        source: rayon::ThreadPoolBuildError,
    },
    #[error("the scene produced no image")]
    NoImage,
    #[error("the scene has no render data")]
    NoRenderData,
    #[error("the render was abandoned")]
    Abandoned,
    #[error("--lights: there is no light {index} (the scene has {count})")]
    NoLight { index: usize, count: usize },
    #[error("--lights: no light is named {0:?}")]
    NoLightNamed(String),
    #[error("--pixel {i},{j} is outside the {width}x{height} image")]
    PixelOutside {
        i: u32,
        j: u32,
        width: u32,
        height: u32,
    },
    #[error("{}: the debug view is an 8-bit picture: write it as .png", .0.display())]
    DebugNotPng(PathBuf),
    /// What the live session published when a reload or render of `--watch` failed.
    #[error("{0}")]
    Watched(String),
    /// Flags that do not go together (the message says which).
    #[error("{0}")]
    Flags(&'static str),
}

impl From<lumen_session::RenderFailure> for CliError {
    fn from(e: lumen_session::RenderFailure) -> CliError {
        match e {
            lumen_session::RenderFailure::Cancelled => CliError::Abandoned,
            lumen_session::RenderFailure::Scene { origin, source } => CliError::Render {
                scene: origin,
                source,
            },
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => render(&args),
        Command::Debug(args) => debug(&args),
        Command::Probe(args) => probe(&args),
        Command::Merge(args) => shard::merge(&args),
        Command::Convert(args) => convert::convert(&args),
        Command::Serve(args) => live::serve(&args),
        Command::Check { scene, input } => check(&scene, &input),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("lumen: error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn check(scene: &Path, input: &load::InputArgs) -> Result<(), CliError> {
    let desc = load::load_scene_with(scene, input, 0)?;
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

/// `--precision`'s values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum PrecisionArg {
    /// Single precision.
    F32,
    /// Double precision.
    F64,
}

fn render(args: &RenderArgs) -> Result<(), CliError> {
    // Refuse a bad output path before spending time on the render.
    OutputFormat::from_path(&args.output)?;
    let options = render_options(args)?;
    signals::clean_up_on_interrupt(&args.output);
    if args.watch {
        return live::render_watch(args, options);
    }
    if let Some(range) = args.frames {
        return frames::render_frames(args, range);
    }
    if let Some(part) = shard::part_of(&args.shard)? {
        return shard::render_part(args, part);
    }
    let start = Instant::now();
    let desc = load::load_scene_with(&args.scene, &args.input.quiet(args.quiet), 0)?;
    // Connected before the render, so that a wrong address fails at once.
    let mut display = args
        .display_server
        .as_deref()
        .map(display::Display::connect)
        .transpose()?;
    let mut world = world_for(&desc, args.size, args.threads);
    apply_options(&mut world, args)?;
    let frame = render_world(&mut world, &args.scene, !args.quiet)?;
    output::write(&frame, &args.output)?;
    let mut written = vec![args.output.clone()];
    let mut aovs = Vec::new();
    if !args.aov.is_empty() {
        let options = world.resource::<RenderSettings>().options;
        aovs = inspect::aov_images(&world, &args.aov, args.aov_per_light, &options)?;
        written.extend(inspect::write_aovs(&aovs, &args.output)?);
    }
    if let Some(display) = &mut display {
        let mut layers = vec![("beauty", &frame)];
        layers.extend(aovs.iter().map(|(name, values, _)| (name.as_str(), values)));
        display.show(&display::image_name(&args.scene), &layers)?;
    }
    if !args.quiet {
        eprintln!(
            "lumen: wrote {} ({}x{}) in {:.2} s",
            written
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", "),
            frame.width,
            frame.height,
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

/// Runs the render schedule on `world`, with a progress bar if `progress`, and takes the frame.
fn render_world(world: &mut World, scene: &Path, progress: bool) -> Result<Frame, CliError> {
    let camera = *world.resource::<Camera>();
    let rows = Progress::default();
    world.insert_resource(rows.clone());
    let bar = progress.then(|| ProgressBar::start(rows, camera.height));
    lumen_render::run(world);
    drop(bar);
    if let Some(e) = world.get_resource::<lumen_render::RenderError>() {
        return Err(CliError::Render {
            scene: scene.to_path_buf(),
            source: e.clone(),
        });
    }
    // Taken out rather than cloned: a second 1080p frame would be 25 MB more at the peak.
    world.remove_resource::<Frame>().ok_or(CliError::NoImage)
}

fn debug(args: &DebugArgs) -> Result<(), CliError> {
    OutputFormat::from_path(&args.output)?;
    let desc = load::load_scene_with(&args.scene, &args.input, 0)?;
    let mut world = world_for(&desc, args.size, None);
    let frame = render_world(&mut world, &args.scene, true)?;
    let lights = if args.lights.is_empty() {
        None
    } else {
        Some(inspect::select_lights(&world, &args.lights)?)
    };
    let options = lumen_render::overlay::OverlayOptions {
        spacing: args.spacing,
        pixels: args.pixels.clone(),
        length: args.length,
        lights,
        light_markers: !args.no_light_markers,
        legend: !args.no_legend,
    };
    inspect::write_debug(&world, &frame, &options, &args.output)
}

fn probe(args: &ProbeArgs) -> Result<(), CliError> {
    let desc = load::load_scene_with(&args.scene, &args.input, 0)?;
    let mut world = world_for(&desc, args.size, None);
    lumen_render::run(&mut world);
    let view = inspect::view(&world)?;
    let cam = &view.camera.camera;
    let (i, j) = args.pixel;
    if i >= cam.width() || j >= cam.height() {
        return Err(CliError::PixelOutside {
            i,
            j,
            width: cam.width(),
            height: cam.height(),
        });
    }
    let p = lumen_render::probe(&view, i, j);
    let text = if args.json {
        lumen_render::probe::json::probe_json(&world, view.lights, &p)
    } else {
        inspect::probe_text(&world, view.lights, &p)
    };
    println!("{text}");
    Ok(())
}

fn parse_threshold(s: &str) -> Result<f32, String> {
    let t = s.parse::<f32>().map_err(|e| format!("{s:?}: {e}"))?;
    lumen_render::request::threshold_f32(t).map_err(|e| e.to_string())
}

/// Sets the antialiasing and precision the command line asks for (one image or each frame).
fn apply_options(world: &mut World, args: &RenderArgs) -> Result<(), CliError> {
    let options = render_options(args)?;
    let mut settings = world.resource_mut::<RenderSettings>();
    settings.options.sampling = options.sampling;
    settings.options.precision = options.precision;
    Ok(())
}

/// The render options the command line asks for, checked as every front end's are.
fn render_options(args: &RenderArgs) -> Result<lumen_render::RenderOptions, CliError> {
    let precision = match args.precision {
        PrecisionArg::F32 => Precision::F32,
        PrecisionArg::F64 => Precision::F64,
    };
    let request = RenderRequest {
        spp: args.spp.map(i64::from),
        adaptive: args.adaptive.map(f64::from),
        precision: Some(precision),
        width: args.size.width.map(i64::from),
        height: args.size.height.map(i64::from),
        threads: args.threads.map(i64::from),
        aovs: args.aov.clone(),
        per_light: args.aov_per_light,
    };
    match request.check() {
        Ok(plan) => Ok(plan.options),
        Err(RequestError::AovsInF64) => Err(CliError::Flags(
            "--aov images are computed in f32 only: drop --precision f64, or render the AOVs separately",
        )),
        Err(e) => Err(e.into()),
    }
}

/// The scene's world with the command line's overrides applied.
fn world_for(desc: &SceneDesc, size: load::SizeArgs, threads: Option<u32>) -> World {
    let mut world = desc.to_world();
    let mut camera = *world.resource::<Camera>();
    camera.width = size.width.unwrap_or(camera.width);
    camera.height = size.height.unwrap_or(camera.height);
    world.insert_resource(camera);
    world.insert_resource(RenderSettings {
        options: lumen_render::RenderOptions {
            threads: threads.map(|n| n as usize),
            sampling: Sampling::Center,
            precision: Precision::F32,
        },
    });
    world
}
