//! Rays and hit records.

use super::{Real, Vec3};
use crate::PrimId;

/// A ray `origin + t * dir`; `dir` is unit length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Where the ray starts.
    pub origin: Vec3,
    /// Unit direction.
    pub dir: Vec3,
}

impl Ray {
    /// A ray from `origin` along `dir`, normalised here (a zero `dir` stays zero and hits nothing).
    pub fn new(origin: Vec3, dir: Vec3) -> Ray {
        Ray {
            origin,
            dir: dir.normalize_or_zero(),
        }
    }

    /// The point at distance `t` along the ray.
    pub fn at(&self, t: Real) -> Vec3 {
        self.origin + t * self.dir
    }
}

/// The nearest intersection of a ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Distance along the ray.
    pub t: Real,
    /// Which primitive was hit.
    pub prim: PrimId,
    /// The hit point.
    pub point: Vec3,
    /// Unit shading normal as the primitive defines it (not face-forwarded).
    pub normal: Vec3,
    /// Unit geometric normal (not face-forwarded); used to offset secondary rays.
    pub geometric_normal: Vec3,
    /// Absolute error bound of `point`, per axis.
    pub error: Vec3,
}
