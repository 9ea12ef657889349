//! The geometry in f64: the reference path (`--precision f64`).
//!
//! The same source as the f32 items at the crate root, compiled with `Real = f64`: shapes, the BVH and its
//! traversal, the camera. Scenes are described in f32 (the [`TriangleMesh`](crate::TriangleMesh)
//! positions, the scene file's numbers); this path widens those values exactly and computes
//! everything after that in f64. The BVH topology is built from f32 boxes rounded outwards, so
//! every box still contains its f64 primitives; the node boxes themselves are tested in f64.
// The shared source converts and casts between f32-specific types that are all f64 here.
#![allow(clippy::useless_conversion, clippy::unnecessary_cast)]

/// The working float type of this instantiation.
pub type Real = f64;
/// 3-vector of [`Real`].
pub type Vec3 = glam::DVec3;
/// Affine map of [`Real`] (points by the matrix and translation, normals by its inverse transpose).
pub type Affine = glam::DAffine3;
/// 3x3 matrix of [`Real`].
pub(crate) type Mat3 = glam::DMat3;
/// The 3-vector the matrices multiply.
pub(crate) type Vec3A = glam::DVec3;
/// Four lanes of [`Real`]: one half of the eight child boxes' distances of a BVH node test.
pub(crate) type Vec4 = glam::DVec4;

/// The scene's f32 vector in this precision (exact).
#[inline(always)]
pub(crate) fn real3(v: glam::Vec3) -> Vec3 {
    v.as_dvec3()
}

/// The computations that widen to f64 in the f32 path stay in f64 here.
#[inline(always)]
pub(crate) fn wide3(v: Vec3) -> glam::DVec3 {
    v
}

/// Back from [`wide3`]'s precision (the identity here).
#[inline(always)]
pub(crate) fn narrow3(v: glam::DVec3) -> Vec3 {
    v
}

/// An f64 matrix in this precision (rounded to f32 in the f32 path).
#[inline(always)]
pub(crate) fn narrow_mat3(m: glam::DMat3) -> Mat3 {
    m
}

/// `a·b - c·d` to within about one ulp, sign included unless the exact value is within an ulp
/// of zero (Kahan's algorithm: the rounding error of `c·d` is recovered with a fused multiply-add).
#[inline]
pub(crate) fn diff_of_products(a: Real, b: Real, c: Real, d: Real) -> Real {
    let cd = c * d;
    let err = (-c).mul_add(d, cd);
    a.mul_add(b, -cd) + err
}

/// The f32 box the BVH builder sees: the f64 bounds rounded outwards, so it contains them.
#[inline]
pub(crate) fn f32_box(lo: Vec3, hi: Vec3) -> obvhs::aabb::Aabb {
    let down = |x: f64| {
        let f = x as f32;
        if f64::from(f) > x {
            crate::single::float::next_float_down(f)
        } else {
            f
        }
    };
    let up = |x: f64| {
        let f = x as f32;
        if f64::from(f) < x {
            crate::single::float::next_float_up(f)
        } else {
            f
        }
    };
    obvhs::aabb::Aabb::new(
        glam::Vec3A::new(down(lo.x), down(lo.y), down(lo.z)),
        glam::Vec3A::new(up(hi.x), up(hi.y), up(hi.z)),
    )
}

/// Widens an f32 sphere exactly.
impl From<crate::single::Sphere> for Sphere {
    fn from(s: crate::single::Sphere) -> Self {
        Sphere {
            center: real3(s.center),
            radius: f64::from(s.radius),
        }
    }
}

/// Widens an f32 plane exactly.
impl From<crate::single::Plane> for Plane {
    fn from(p: crate::single::Plane) -> Self {
        Plane {
            point: real3(p.point),
            normal: real3(p.normal),
        }
    }
}

/// Widens an f32 triangle exactly.
impl From<crate::single::Triangle> for Triangle {
    fn from(t: crate::single::Triangle) -> Self {
        Triangle {
            v: t.v.map(real3),
            normals: t.normals.map(|n| n.map(real3)),
        }
    }
}

/// Widens an f32 affine map exactly.
pub fn affine(a: glam::Affine3A) -> Affine {
    Affine::from_mat3_translation(
        glam::Mat3::from(a.matrix3).as_dmat3(),
        glam::Vec3::from(a.translation).as_dvec3(),
    )
}

crate::kernel!();
