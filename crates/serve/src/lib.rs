//! `lumen serve`: a live lighting debugger on a local web page.
//!
//! A [`lumen_session::live::Live`] watches the scene's files, re-reads them with the loader
//! the caller gave after a save, applies the difference to the world (only what changed is
//! rebuilt) and renders the newest state, abandoning a render in progress when a newer state
//! arrives; this crate tells the page what it publishes ([`live`]).
//! The page and scripts use a small HTTP API ([`http`]; the contract is in the README):
//! the state, pixel probes, layers, the image, in-memory edits and Server-Sent Events,
//! served by hyper on a small tokio runtime ([`conn`]).
//!
//! This crate knows HTTP; the scene and render crates do not, and it does not know the scene
//! formats other than RON: the binary passes in a [`lumen_session::Loader`].
#![forbid(unsafe_code)]
#![warn(missing_docs)]

use std::net::{IpAddr, SocketAddr, TcpListener};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use lumen_render::RenderOptions;

mod assets;
pub mod conn;
pub mod edit_json;
pub mod http;
pub mod live;
pub mod sse;
pub mod state;
pub mod wire;

pub use live::DisplayHook;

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
    Watch(#[from] lumen_session::watch::WatchError),
}

/// A running server: threads for loading, rendering and watching, and the listener.
pub struct Server {
    listener: TcpListener,
    shared: Arc<Shared>,
    hosts: Arc<http::Hosts>,
    addr: SocketAddr,
    threads: Vec<std::thread::JoinHandle<()>>,
}

use live::Shared;
use lumen_session::live::{Live, Signal};
use lumen_session::{Loader, Session};

impl Server {
    /// Loads the scene, starts watching its files and listening, and starts the first render.
    pub fn start(options: ServeOptions, loader: Loader) -> Result<Server, ServeError> {
        let loaded = loader().map_err(ServeError::Load)?;
        let session = Session::new(loaded, &options.scene, options.render, (None, None));
        let (hub, shown) = (Arc::new(sse::Hub::default()), Arc::new(Signal::default()));
        let live = Live::start(
            session,
            loader,
            options.scene.display().to_string(),
            options.preview_after,
            live::listener(&hub, &shown),
        )?;
        let shared = Arc::new(Shared {
            live,
            hub,
            layers: Mutex::new(None),
            png: Mutex::new(None),
            shown,
        });
        let addr = SocketAddr::new(options.bind, options.port);
        let bind_error = |e: std::io::Error| ServeError::Bind {
            addr,
            message: e.to_string(),
        };
        let listener = TcpListener::bind(addr).map_err(bind_error)?;
        let addr = listener.local_addr().map_err(bind_error)?;
        let threads = Vec::new();
        Ok(Server {
            listener,
            hosts: Arc::new(http::Hosts::new(options.bind, addr.port())),
            shared,
            addr,
            threads,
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
        self.shared.live.stop();
        self.shared.shown.raise();
        for t in self.threads {
            let _ = t.join();
        }
        served.map_err(|e| ServeError::Serve {
            addr: self.addr,
            message: e.to_string(),
        })
    }
}
