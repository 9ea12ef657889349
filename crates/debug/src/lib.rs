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
//!
//! ```
//! use lumen_debug::{ArrowStyle, Color, Overlay, VectorKind};
//! use glam::Vec3;
//!
//! let (w, h) = (64, 64);
//! let black = vec![0u8; (w * h * 3) as usize];
//! let mut overlay = Overlay::from_rgb8(w, h, &black)?;
//!
//! // An arrow in image coordinates.
//! overlay.arrow((10.0, 32.0), (50.0, 32.0), &ArrowStyle::new(Color::RED));
//!
//! // A world vector through an orthographic projection, 20 pixels long on screen.
//! let project = |p: Vec3| Some((p.x * 10.0 + 32.0, 32.0 - p.y * 10.0));
//! let drawn = overlay.vector(&project, Vec3::ZERO, Vec3::Y, 20.0, &VectorKind::Normal.style(false));
//! assert!(drawn);
//!
//! let rgb = overlay.to_rgb8();
//! let at = |x: usize, y: usize| &rgb[(y * w as usize + x) * 3..][..3];
//! assert_eq!(at(25, 32), &[255, 0, 0]); // on the arrow
//! assert_eq!(at(40, 50), &[0, 0, 0]); // untouched
//!
//! // A legend of the vector kinds' colours (top-left corner).
//! overlay.legend(&VectorKind::legend_entries());
//! # Ok::<(), lumen_debug::OverlayError>(())
//! ```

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
