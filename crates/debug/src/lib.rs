#![doc = include_str!("../README.md")]
//!
//! # Design
//!
//! Debug overlays: antialiased arrows for the vectors of the luminance model (`n`, the
//! face-forwarded unit normal; `ld`, the unit vector the light falls along; `dr`, `ld`
//! mirrored about the surface), markers, text and a legend, drawn with
//! [tiny-skia](tiny_skia) onto a caller's RGB or RGBA buffer.
//!
//! The crate knows nothing of scenes, cameras or renderers: [`Overlay::vector`] takes a
//! projection closure (world point → image `(x, y)`, `None` behind the camera), so any
//! program can draw the vectors of its own chosen points onto its own render.
//!
//! Image coordinates: x to the right, y down, the centre of pixel `(i, j)` at
//! `(i + 0.5, j + 0.5)`. Colours are straight-alpha sRGB bytes ([`Color`]); a colour's
//! alpha fades a whole arrow or marker uniformly. Nothing drawn here panics on bad input:
//! non-finite coordinates draw nothing and shapes far outside the image are clipped.

#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod color;
mod font;
mod overlay;

pub use color::{ArrowStyle, Color, Corner, MarkerShape, VectorKind, OCCLUDED_ALPHA};
pub use font::text_size;
pub use overlay::{Overlay, OverlayError};
/// The tiny-skia version the overlay draws with (see [`Overlay::pixmap_mut`]).
pub use tiny_skia;
