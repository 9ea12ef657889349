//! `lumen serve`: a live lighting debugger on a local web page.
//!
//! The scene's files are watched ([`watch`]); after a save the loader the caller gave re-reads
//! them and the difference is applied to the existing world ([`lumen_session`], through
//! [`lumen_scene::sync`]), so that only what changed is rebuilt. One worker thread renders
//! the newest state, abandoning a render in progress when a newer state arrives ([`live`]).
//! The page and scripts use a small HTTP API ([`http`]; the contract is in the README):
//! the state, pixel probes, layers, the image, in-memory edits and Server-Sent Events,
//! served by hyper on a small tokio runtime ([`conn`]).
//!
//! This crate knows HTTP; the scene and render crates do not, and it does not know the scene
//! formats other than RON: the binary passes in a [`Loader`].
#![forbid(unsafe_code)]
#![warn(missing_docs)]

use std::net::{IpAddr, SocketAddr, TcpListener};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use lumen_render::preview::PreviewSink;
use lumen_render::{Progress, RenderOptions};

mod assets;
pub mod conn;
pub mod edit_json;
pub mod http;
pub mod live;
pub mod sse;
pub mod state;
pub mod watch;
pub mod wire;

pub use live::DisplayHook;
pub use lumen_scene::Loaded;
pub use lumen_session::{Loader, Session};

pub use conn::MAX_CONNECTIONS;

pub use lumen_render::view;

/// Where and what to serve.
#[derive(Clone, Debug)]
pub struct ServeOptions {
    /// The address to listen on (loopback unless the user asked otherwise).
    pub bind: IpAddr,
    /// The port; 0 picks a free one.
    pub port: u16,
    /// The scene file as the user named it.
    pub scene: PathBuf,
    /// How to render.
    pub render: RenderOptions,
    /// Show a coarse image first when the previous full render took at least this long
    /// (`None`: never).
    pub preview_after: Option<Duration>,
}

/// Why the server could not start.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// The scene could not be loaded the first time.
    #[error("{0}")]
    Load(String),
    /// The address could not be bound.
    #[error("cannot listen on {addr}: {message}")]
    Bind {
        /// The address.
        addr: SocketAddr,
        /// Why.
        message: String,
    },
    /// The connections could not be served (the runtime could not start).
    #[error("cannot serve on {addr}: {message}")]
    Serve {
        /// The address.
        addr: SocketAddr,
        /// Why.
        message: String,
    },
    /// The files could not be watched.
    #[error(transparent)]
    Watch(#[from] watch::WatchError),
}

/// A running server: threads for loading, rendering and watching, and the listener.
pub struct Server {
    listener: TcpListener,
    shared: Arc<Shared>,
    hosts: Arc<http::Hosts>,
    addr: SocketAddr,
    threads: Vec<std::thread::JoinHandle<()>>,
    _watcher: Arc<Mutex<watch::FileWatcher>>,
}

use live::{lock, Shared};

impl Server {
    /// Loads the scene, starts watching its files and listening, and starts the first render.
    pub fn start(options: ServeOptions, loader: Loader) -> Result<Server, ServeError> {
        let loaded = loader().map_err(ServeError::Load)?;
        let files = loaded.files.clone();
        let session = Session::new(loaded, &options.scene, options.render, (None, None));
        let summary = lumen_session::summary::Summary {
            scene: options.scene.display().to_string(),
            info: lumen_session::summary::SceneSummary::of(&session),
            ..Default::default()
        };
        let shared = Arc::new(Shared {
            session: Mutex::new(session),
            loader,
            published: Mutex::new(state::Published {
                summary,
                ..Default::default()
            }),
            progress: Progress::default(),
            files_changed: live::Signal::default(),
            dirty: live::Signal::default(),
            hub: sse::Hub::default(),
            quit: AtomicBool::new(false),
            layers: Mutex::new(None),
            png: Mutex::new(None),
            shown: live::Signal::default(),
            preview: Mutex::new(None),
        });
        if let Some(after) = options.preview_after {
            // Weak: the sink lives in the session, which lives in `shared`.
            let weak = Arc::downgrade(&shared);
            let sink = PreviewSink(Arc::new(move |frame: lumen_render::Frame| {
                if let Some(shared) = weak.upgrade() {
                    shared.publish_preview(frame);
                }
            }));
            lock(&shared.session).set_preview(after, sink);
        }
        let notify = Arc::clone(&shared);
        let mut watcher = watch::FileWatcher::new(move || notify.files_changed.raise())?;
        watcher.watch(&files)?;
        let watcher = Arc::new(Mutex::new(watcher));
        let addr = SocketAddr::new(options.bind, options.port);
        let bind_error = |e: std::io::Error| ServeError::Bind {
            addr,
            message: e.to_string(),
        };
        let listener = TcpListener::bind(addr).map_err(bind_error)?;
        let addr = listener.local_addr().map_err(bind_error)?;
        let mut threads = Vec::new();
        let s = Arc::clone(&shared);
        threads.push(std::thread::spawn(move || s.render_thread()));
        let (s, w) = (Arc::clone(&shared), Arc::clone(&watcher));
        threads.push(std::thread::spawn(move || s.loader_thread(&w)));
        shared.dirty.raise();
        Ok(Server {
            listener,
            hosts: Arc::new(http::Hosts::new(options.bind, addr.port())),
            shared,
            addr,
            threads,
            _watcher: watcher,
        })
    }

    /// Hands every new image and its AOVs to `hook` from now on, on a thread of its own
    /// (the image already rendered, if any, first).
    pub fn display(&mut self, hook: DisplayHook) {
        let s = Arc::clone(&self.shared);
        self.threads
            .push(std::thread::spawn(move || s.display_thread(hook)));
    }

    /// The page's URL, `http://127.0.0.1:PORT/` (or the bound address).
    pub fn url(&self) -> String {
        let ip = if self.addr.ip().is_unspecified() {
            IpAddr::from([127, 0, 0, 1])
        } else {
            self.addr.ip()
        };
        format!("http://{}/", SocketAddr::new(ip, self.addr.port()))
    }

    /// Answers requests until `stop` is set, then stops every thread.
    pub fn run(self, stop: &AtomicBool) -> Result<(), ServeError> {
        let served = conn::serve(self.listener, Arc::clone(&self.shared), self.hosts, stop);
        self.shared.quit.store(true, Ordering::Relaxed);
        self.shared.progress.cancel.store(true, Ordering::Relaxed);
        for t in self.threads {
            let _ = t.join();
        }
        drop(lock(&self.shared.published));
        served.map_err(|e| ServeError::Serve {
            addr: self.addr,
            message: e.to_string(),
        })
    }
}
