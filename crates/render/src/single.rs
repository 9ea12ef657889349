//! The pass in f32: the default, and the only precision of probes, AOVs and overlays
//! (re-exported at the crate root).
//!
//! The files of `kernel/` are compiled once here and once in
//! [`crate::double`], over the matching instantiations of `lumen-geometry` and
//! `lumen-shading`, so the f64 reference runs the very same shading routine.
// The shared source converts and casts between types that differ only in the f64 build.
#![allow(clippy::useless_conversion, clippy::unnecessary_cast)]

use lumen_geometry::single as geometry;
use lumen_shading::single as shading;

/// The working float type of this instantiation.
pub type Real = f32;
/// 3-vector of [`Real`].
pub type Vec3 = glam::Vec3;

/// The image's f32 value (the identity here).
#[inline(always)]
fn to_f32(v: Vec3) -> glam::Vec3 {
    v
}

/// An f64 scene value (made relative to the camera first) rounded to this precision.
#[inline(always)]
fn real(x: f64) -> Real {
    x as f32
}

/// An f64 scene vector (made relative to the camera first) rounded to this precision.
#[inline(always)]
fn real3(v: glam::DVec3) -> Vec3 {
    v.as_vec3()
}

/// An f64 affine map (made relative to the camera first) rounded to this precision.
#[inline(always)]
fn affine(m: glam::DAffine3) -> geometry::Affine {
    glam::Affine3A::from_mat3_translation(m.matrix3.as_mat3(), m.translation.as_vec3())
}

crate::kernel!();
