#![doc = include_str!("../README.md")]
//!
//! # Design
//!
//! The Python package is a thin layer over the libraries the command line and `lumen serve`
//! use: `lumen_load::load` reads a scene by its kind, a [`lumen_session::Session`] keeps its
//! world live (edits sync into it value by value, so a material edit never rebuilds the BVH),
//! and `lumen_render` gives the image, the AOVs, the probe's JSON and the PNG/EXR bytes. What
//! is particular to Python lives here:
//!
//! - [`pool`]: every parallel call runs on a pool this process made (fork safety);
//! - keyword arguments are checked by `lumen_render::RenderRequest`, as the command line's
//!   flags are;
//! - [`image`]: the frame's buffer handed to numpy without a copy;
//! - [`paths`]: mesh paths that do not depend on the working directory;
//! - `py` (feature `python`): the pyo3 module `lumen_rt._lumen` itself.
//!
//! `deny`, not `forbid`, `unsafe_code`: pyo3's macros mark the code they generate
//! `#[allow(unsafe_code)]`, which `forbid` would refuse. This crate writes no `unsafe`.
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod image;
pub mod paths;
pub mod pool;

#[cfg(feature = "python")]
mod py;
