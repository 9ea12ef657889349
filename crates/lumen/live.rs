//! `lumen serve` (the live lighting debugger in a browser) and `lumen render --watch`: both
//! keep one world and re-render it after every save, rebuilding only what changed.

use std::net::IpAddr;
use std::path::PathBuf;
use std::sync::{mpsc, Arc};
use std::time::Instant;

use lumen_render::output;
use lumen_render::{RenderOptions, RenderSettings};
use lumen_serve::{Notifier, ServeOptions, Server};
use lumen_session::live::{Event, Listener, Live, Signal};
use lumen_session::summary::Rebuilds;
use lumen_session::{ms, Loader, Session};

use crate::backend::{self, LiveBackend};
use crate::display::{all_layers, image_name, Display};
use crate::load::{load_all, InputArgs};
use crate::{inspect, CliError, RenderArgs};

/// `lumen serve`'s arguments.
#[derive(clap::Args)]
pub struct ServeArgs {
    /// The scene file (.ron, .rhai or .ray).
    scene: PathBuf,
    /// The port to listen on; 0 picks a free one (the printed URL names it).
    #[arg(long, default_value_t = 8000)]
    port: u16,
    /// Listen on this address instead of 127.0.0.1 (other machines may then reach it).
    #[arg(long)]
    bind: Option<IpAddr>,
    /// Open the page in the desktop's browser (xdg-open).
    #[arg(long)]
    open: bool,
    /// Worker threads of the render (default: all cores).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=lumen_render::request::MAX_THREADS as i64))]
    threads: Option<u32>,
    /// Show a coarse image (one ray per 4x4 pixels) before each full one when the previous
    /// full render took at least this many milliseconds; 0: always.
    #[arg(long, value_name = "MS", default_value_t = 100)]
    preview_after: u64,
    /// Never show coarse images.
    #[arg(long, conflicts_with = "preview_after")]
    no_preview: bool,
    /// Also show every new image, with all the page's layers as channels, in a running tev
    /// at HOST:PORT (tev listens on 127.0.0.1:14158 by default).
    #[arg(long, value_name = "HOST:PORT")]
    display_server: Option<String>,
    #[command(flatten)]
    input: InputArgs,
}

/// The loader the server calls after each save: the scene's files read anew, but for the
/// meshes whose files did not change.
fn loader(path: PathBuf, input: InputArgs) -> Loader {
    let meshes = std::sync::Arc::new(lumen_scene::MeshCache::new());
    Box::new(move || load_all(&path, &input, &meshes))
}

/// Runs the server until Ctrl-C.
pub fn serve(args: &ServeArgs) -> Result<(), CliError> {
    let bind = args.bind.unwrap_or(IpAddr::from([127, 0, 0, 1]));
    if !bind.is_loopback() {
        eprintln!(
            "lumen: warning: listening on {bind}: other machines may reach this server and its scene"
        );
    }
    let options = RenderOptions {
        threads: args.threads.map(|n| n as usize),
        ..RenderOptions::default()
    };
    let preview_after =
        (!args.no_preview).then(|| std::time::Duration::from_millis(args.preview_after));
    // Connected before the first render, so that a wrong address fails at once.
    let display = args
        .display_server
        .as_deref()
        .map(Display::connect)
        .transpose()?;
    let load = loader(args.scene.clone(), args.input.clone());
    let loaded = load()?;
    let session = Session::new(loaded, &args.scene, options, (None, None));
    let (notifier, shown) = (Notifier::default(), Arc::new(Signal::default()));
    let listener = backend::listener(notifier.clone(), Arc::clone(&shown));
    let name = args.scene.display().to_string();
    let live = Live::start(session, load, name, preview_after, listener)?;
    let backend = Arc::new(LiveBackend::new(live));
    let serve_options = ServeOptions {
        bind,
        port: args.port,
    };
    let server = Server::start(&serve_options, Arc::clone(&backend) as Arc<_>, &notifier)?;
    let mut threads = Vec::new();
    if let Some(mut display) = display {
        let name = image_name(&args.scene);
        let (b, shown) = (Arc::clone(&backend), Arc::clone(&shown));
        threads.push(std::thread::spawn(move || {
            b.display(&shown, |frame, set| {
                let layers = all_layers(set);
                let mut shown = vec![("beauty", frame)];
                shown.extend(layers.iter().map(|(n, f)| (n.as_str(), f)));
                // tev closed or gone: the page goes on; the next image tries again.
                if let Err(e) = display.show(&name, &shown) {
                    eprintln!("lumen: warning: {e}");
                }
            })
        }));
    }
    let url = server.url();
    println!("{url}");
    if args.open {
        open(&url);
    }
    let stop = crate::signals::stop_flag();
    let served = server.run(&stop);
    backend.live.stop();
    shown.raise();
    for t in threads {
        let _ = t.join();
    }
    Ok(served?)
}

fn open(url: &str) {
    let status = std::process::Command::new("xdg-open")
        .arg(url)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status();
    match status {
        Ok(s) if s.success() => {}
        Ok(s) => eprintln!("lumen: warning: xdg-open {url} failed ({s}): open the page by hand"),
        Err(e) => eprintln!("lumen: warning: cannot run xdg-open ({e}): open {url} by hand"),
    }
}

/// `lumen render --watch`: renders, then re-renders `OUT` after every save of the scene's
/// files, through one live session (only what changed is rebuilt), until Ctrl-C.
pub fn render_watch(args: &RenderArgs, options: RenderOptions) -> Result<(), CliError> {
    if args.frames.is_some() {
        return Err(CliError::Flags(
            "--watch writes one image (and its AOVs): drop --frames",
        ));
    }
    let mut display = args
        .display_server
        .as_deref()
        .map(Display::connect)
        .transpose()?;
    let load = loader(args.scene.clone(), args.input.quiet(args.quiet));
    let loaded = load()?;
    let session = Session::new(
        loaded,
        &args.scene,
        options,
        (args.size.width, args.size.height),
    );
    // The session's threads tell this one; the files are written here.
    let (tx, rx) = mpsc::channel();
    let listener: Listener = Box::new(move |event| {
        let update = match event {
            Event::Image { started, .. } => Ok(started),
            Event::Error(message) => Err(message.to_string()),
            _ => return,
        };
        let _ = tx.send(update);
    });
    let name = args.scene.display().to_string();
    let live = Live::start(session, load, name, None, listener)?;
    let mut before = Rebuilds::default();
    let mut first = true;
    while let Ok(update) = rx.recv() {
        let written = update
            .map_err(CliError::Watched)
            .and_then(|started| write_update(&live, args, started, &mut before, display.as_mut()));
        match written {
            Ok(()) => {}
            // The first image must be written; after it, the watch goes on.
            Err(e) if first => return Err(e),
            Err(e) => eprintln!("lumen: error: {e}"),
        }
        first = false;
    }
    Ok(())
}

/// Writes the latest image to `OUT` (and the `--aov` images) atomically, shows them in tev
/// if asked, and prints one line: what was rebuilt since `before` and what each step took.
fn write_update(
    live: &Live,
    args: &RenderArgs,
    started: Instant,
    before: &mut Rebuilds,
    display: Option<&mut Display>,
) -> Result<(), CliError> {
    let (frame, summary) = {
        let p = live.published();
        let frame = p.frame.clone().ok_or(CliError::NoImage)?;
        (frame, p.summary.clone())
    };
    output::write(&frame, &args.output)?;
    let mut aovs = Vec::new();
    if !args.aov.is_empty() {
        let session = live.session();
        let options = session.world().resource::<RenderSettings>().options;
        aovs = inspect::aov_images(session.world(), &args.aov, args.aov_per_light, &options)?;
        drop(session);
        inspect::write_aovs(&aovs, &args.output)?;
    }
    if let Some(display) = display {
        let mut layers = vec![("beauty", &*frame)];
        layers.extend(aovs.iter().map(|(name, values, _)| (name.as_str(), values)));
        // tev closed or gone: the watch goes on; the next save tries again.
        if let Err(e) = display.show(&image_name(&args.scene), &layers) {
            eprintln!("lumen: warning: {e}");
        }
    }
    let (b, r) = (*before, summary.rebuilds);
    *before = r;
    let rebuilt: Vec<&str> = [
        ("geometry", r.geometry > b.geometry),
        ("materials", r.materials > b.materials),
        ("lights", r.lights > b.lights),
        ("camera", r.camera > b.camera),
    ]
    .iter()
    .filter(|(_, yes)| *yes)
    .map(|(n, _)| *n)
    .collect();
    let steps: Vec<String> = summary
        .timings
        .iter()
        .map(|s| format!("{} {:.1}", s.step, s.ms))
        .collect();
    println!(
        "lumen: wrote {} in {:.1} ms: rebuilt {} ({} ms)",
        args.output.display(),
        ms(started),
        if rebuilt.is_empty() {
            "nothing".to_string()
        } else {
            rebuilt.join(", ")
        },
        steps.join(", ")
    );
    Ok(())
}
