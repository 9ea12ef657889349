//! The five-term luminance model of lumen as pure functions.
//!
//! Emission, ambient, diffuse, specular and transmission, for directional,
//! point and spot lights, exactly as lumen's scene contract states them
//! (`docs/scene-format.md`). Nothing here knows about rays, geometry, the ECS
//! or files: the caller brings the unit normal `n` at the hit, the unit
//! direction `v` of the incoming ray and, per light, whether it is occluded.
//!
//! ```
//! use lumen_shading::{face_forward, shade, Light, Material, PointLight, Attenuation};
//! use glam::Vec3;
//!
//! let red = Material { diffuse: Vec3::new(0.8, 0.0, 0.0), ..Material::default() };
//! let lamp = Light::Point(PointLight {
//!     position: Vec3::new(0.0, 2.0, 0.0),
//!     color: Vec3::ONE,
//!     attenuation: Attenuation::new(1.0, 0.0, 0.0),
//! });
//! // A point on the floor seen from straight above, the lamp 2 units above it.
//! let p = Vec3::ZERO;
//! let v = Vec3::NEG_Y;
//! let n = face_forward(Vec3::Y, v);
//! let sample = lamp.sample(p).expect("the lamp is not at p");
//! let terms = shade(&red, Vec3::ZERO, [lamp.terms(&red, n, v, &sample)]);
//! assert_eq!(terms.total(), Vec3::new(0.8, 0.0, 0.0));
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]
// `single` and `double` compile the same model file, once per precision: that is the point.
#![allow(clippy::duplicate_mod)]

pub mod double;
pub mod single;

pub use single::*;

#[cfg(test)]
mod tests;
