//! `lumen serve`: a live lighting debugger on a local web page.
//!
//! This crate is the HTTP side only: connections, routing, Server-Sent Events, wire formats
//! and the page's assets. The scene is a [`Backend`] the caller implements (the binary, with
//! a live `lumen_session` that watches, reloads and renders), whose answers are wire-ready;
//! it tells the page what it published through a [`Notifier`]. The page and scripts use a
//! small HTTP API ([`http`]; the contract is in the README): the state, pixel probes, layers,
//! the image, in-memory edits and Server-Sent Events, served by hyper on a small tokio
//! runtime ([`conn`]). It knows no scene, image or render type.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

use std::net::{IpAddr, SocketAddr, TcpListener};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

mod assets;
pub mod backend;
pub mod conn;
pub mod http;
mod query;
pub mod sse;
pub mod wire;

pub use backend::{Backend, ImageFormat, Layer, Notifier, Pixel, Refusal};
pub use conn::MAX_CONNECTIONS;

/// Where to serve.
#[derive(Clone, Debug)]
pub struct ServeOptions {
    /// The address to listen on (loopback unless the user asked otherwise).
    pub bind: IpAddr,
    /// The port; 0 picks a free one.
    pub port: u16,
}

/// Why the server could not start or stopped.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// The address could not be bound.
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        /// The address.
        addr: SocketAddr,
        /// Why.
        source: std::io::Error,
    },
    /// The connections could not be served (the runtime could not start).
    #[error("cannot serve on {addr}: {source}")]
    Serve {
        /// The address.
        addr: SocketAddr,
        /// Why.
        source: std::io::Error,
    },
}

/// A bound listener and the backend it answers from.
pub struct Server {
    listener: TcpListener,
    shared: Arc<backend::Shared>,
    hosts: Arc<http::Hosts>,
    addr: SocketAddr,
}

impl Server {
    /// Listens on the options' address; `notifier` is the one the backend tells.
    pub fn start(
        options: &ServeOptions,
        backend: Arc<dyn Backend>,
        notifier: &Notifier,
    ) -> Result<Server, ServeError> {
        let addr = SocketAddr::new(options.bind, options.port);
        let bind_error = |source| ServeError::Bind { addr, source };
        let listener = TcpListener::bind(addr).map_err(bind_error)?;
        let addr = listener.local_addr().map_err(bind_error)?;
        Ok(Server {
            listener,
            hosts: Arc::new(http::Hosts::new(options.bind, addr.port())),
            shared: Arc::new(backend::Shared {
                backend,
                hub: Arc::clone(&notifier.hub),
            }),
            addr,
        })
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

    /// Answers requests until `stop` is set.
    pub fn run(self, stop: &AtomicBool) -> Result<(), ServeError> {
        conn::serve(self.listener, self.shared, self.hosts, stop).map_err(|source| {
            ServeError::Serve {
                addr: self.addr,
                source,
            }
        })
    }
}
