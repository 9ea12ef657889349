//! The geometry in f32: the fast path every render uses by default.
//!
//! The modules below are shared, source for source, with [`crate::double`]: each is compiled
//! once per precision with `Real` and the vector types set here, so the two paths cannot drift
//! apart. The crate root re-exports this module's items.

/// The working float type of this instantiation.
pub type Real = f32;
/// 3-vector of [`Real`].
pub type Vec3 = glam::Vec3;
/// Affine map of [`Real`] (points by the matrix and translation, normals by its inverse transpose).
pub type Affine = glam::Affine3A;
/// 3x3 matrix of [`Real`].
pub(crate) type Mat3 = glam::Mat3A;
/// The SIMD-aligned 3-vector the matrices multiply.
pub(crate) type Vec3A = glam::Vec3A;
/// Four lanes of [`Real`]: one half of the eight child boxes' distances of a BVH node test.
pub(crate) type Vec4 = glam::Vec4;

/// The scene's f32 vector in this precision (the identity here).
#[inline(always)]
pub(crate) fn real3(v: glam::Vec3) -> Vec3 {
    v
}

/// Widens to f64, for the few computations that need more than the working precision.
#[inline(always)]
pub(crate) fn wide3(v: Vec3) -> glam::DVec3 {
    v.as_dvec3()
}

/// Back from [`wide3`]'s precision.
#[inline(always)]
pub(crate) fn narrow3(v: glam::DVec3) -> Vec3 {
    v.as_vec3()
}

/// An f64 matrix in this precision (rounded to f32 in the f32 path).
#[inline(always)]
pub(crate) fn narrow_mat3(m: glam::DMat3) -> Mat3 {
    glam::Mat3A::from(m.as_mat3())
}

/// `a·b - c·d` with its sign exact: f32 products are exact in f64.
#[inline]
pub(crate) fn diff_of_products(a: Real, b: Real, c: Real, d: Real) -> Real {
    (f64::from(a) * f64::from(b) - f64::from(c) * f64::from(d)) as Real
}

/// The f32 box the BVH builder sees: the primitive's own bounds.
#[inline]
pub(crate) fn f32_box(lo: Vec3, hi: Vec3) -> obvhs::aabb::Aabb {
    obvhs::aabb::Aabb::new(lo.into(), hi.into())
}

crate::kernel!();
