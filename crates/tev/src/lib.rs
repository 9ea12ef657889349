//! A client for the IPC protocol of [tev](https://github.com/Tom94/tev), the HDR image viewer.
//!
//! tev listens on TCP (by default `127.0.0.1:14158`) for length-prefixed little-endian packets
//! that create an image with named channels, fill rectangles of it with `f32` values, and
//! close, open or reload images. This crate encodes those packets ([`packet`]) and sends them
//! ([`Client`]); it knows nothing about what the pixels mean. Renderers such as pbrt-v4 and
//! Mitsuba use the same protocol to show an image while it renders.
//!
//! ```no_run
//! let mut tev = lumen_tev::Client::connect("127.0.0.1:14158")?;
//! tev.create_image("render", 2, 1, &["R", "G", "B"], true)?;
//! let pixels = [1.0, 0.5, 0.25, 0.0, 0.0, 1.0]; // two RGB pixels, interleaved
//! tev.update_image("render", &["R", "G", "B"], lumen_tev::Rect::whole(2, 1), &pixels, false)?;
//! # Ok::<(), lumen_tev::TevError>(())
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

use std::io::Write;
use std::net::{TcpStream, ToSocketAddrs};

pub mod packet;

pub use packet::Rect;

/// Side of the square tiles [`Client::update_image`] splits an image into (tev's own Python
/// client uses 128 too: a tile is then at most 128·128·channels floats per packet).
pub const TILE: u32 = 128;

/// What can go wrong talking to tev.
#[derive(Debug, thiserror::Error)]
pub enum TevError {
    /// The connection could not be made, or broke while sending.
    #[error("tev at {addr}: {source}")]
    Io {
        /// The address as given.
        addr: String,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The request cannot be encoded (bad name, wrong amount of data, too large a packet).
    #[error(transparent)]
    Packet(#[from] packet::PacketError),
}

/// A connection to a running tev, or to anything that speaks its protocol.
pub struct Client<W: Write = TcpStream> {
    out: W,
    addr: String,
}

impl Client<TcpStream> {
    /// Connects to tev at `addr` (`HOST:PORT`).
    pub fn connect(addr: &str) -> Result<Self, TevError> {
        let io = |source| TevError::Io {
            addr: addr.to_string(),
            source,
        };
        let addrs = addr.to_socket_addrs().map_err(io)?;
        let stream = TcpStream::connect(&addrs.collect::<Vec<_>>()[..]).map_err(io)?;
        // Tiles are whole packets: send each one at once rather than waiting to fill segments.
        stream.set_nodelay(true).map_err(io)?;
        Ok(Client::new(stream, addr))
    }
}

impl<W: Write> Client<W> {
    /// A client writing packets to `out`; `addr` names it in errors.
    pub fn new(out: W, addr: &str) -> Self {
        Client {
            out,
            addr: addr.to_string(),
        }
    }

    /// The writer, back (for tests that collect the bytes).
    pub fn into_inner(self) -> W {
        self.out
    }

    fn send(&mut self, bytes: &[u8]) -> Result<(), TevError> {
        self.out.write_all(bytes).map_err(|source| TevError::Io {
            addr: self.addr.clone(),
            source,
        })
    }

    /// Creates (or replaces) an empty image `name` of `width`x`height` with these channels.
    pub fn create_image(
        &mut self,
        name: &str,
        width: u32,
        height: u32,
        channels: &[&str],
        grab_focus: bool,
    ) -> Result<(), TevError> {
        self.send(&packet::create_image(
            name, width, height, channels, grab_focus,
        )?)
    }

    /// Sets the pixels of `rect` in image `name`: `data` holds `rect.width * rect.height`
    /// pixels, row-major from the top, each with one value per channel in `channels`' order.
    /// Sent as tiles of at most [`TILE`]x[`TILE`] pixels, like tev's own client.
    pub fn update_image(
        &mut self,
        name: &str,
        channels: &[&str],
        rect: Rect,
        data: &[f32],
        grab_focus: bool,
    ) -> Result<(), TevError> {
        let n = channels.len();
        let expected = rect.width as usize * rect.height as usize * n;
        if data.len() != expected {
            return Err(packet::PacketError::DataSize {
                expected,
                got: data.len(),
            }
            .into());
        }
        let row = rect.width as usize * n;
        let mut tile = Vec::new();
        for ty in (0..rect.height).step_by(TILE as usize) {
            for tx in (0..rect.width).step_by(TILE as usize) {
                let (w, h) = (TILE.min(rect.width - tx), TILE.min(rect.height - ty));
                tile.clear();
                for y in ty..ty + h {
                    let start = y as usize * row + tx as usize * n;
                    tile.extend_from_slice(&data[start..start + w as usize * n]);
                }
                let part = Rect {
                    x: rect.x + tx,
                    y: rect.y + ty,
                    width: w,
                    height: h,
                };
                self.send(&packet::update_image(
                    name, channels, part, &tile, grab_focus,
                )?)?;
            }
        }
        Ok(())
    }

    /// Closes image `name`.
    pub fn close_image(&mut self, name: &str) -> Result<(), TevError> {
        self.send(&packet::close_image(name)?)
    }

    /// Asks tev to open the file at `path` (on tev's machine), showing `channel_selector`.
    pub fn open_image(
        &mut self,
        path: &str,
        channel_selector: &str,
        grab_focus: bool,
    ) -> Result<(), TevError> {
        self.send(&packet::open_image(path, channel_selector, grab_focus)?)
    }

    /// Asks tev to read image `name` from its file again.
    pub fn reload_image(&mut self, name: &str, grab_focus: bool) -> Result<(), TevError> {
        self.send(&packet::reload_image(name, grab_focus)?)
    }
}
