//! Spheres, planes and triangles, and their ray tests.
//!
//! The tests are split in two: a cheap `*_t` function that only finds the distance (run for every
//! candidate during traversal) and a `*_hit` function that works out point, normals and error bound
//! for the single winner. Both the BVH and the brute-force path call the same `*_t` functions, so
//! their distances agree bit for bit.

use glam::DVec3;

use super::{diff_of_products, narrow3, wide3, Real, Vec3, Vec4};

use super::float::gamma;

/// A sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// Centre.
    pub center: Vec3,
    /// Radius, > 0.
    pub radius: Real,
}

impl Sphere {
    /// A sphere of centre `center` and radius `radius`.
    pub fn new(center: Vec3, radius: Real) -> Sphere {
        Sphere { center, radius }
    }

    /// Whether the sphere can be hit at all (finite centre, finite radius > 0).
    pub fn is_valid(&self) -> bool {
        self.center.is_finite() && self.radius.is_finite() && self.radius > 0.0
    }
}

/// An infinite plane through `point` with unit `normal`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// A point on the plane.
    pub point: Vec3,
    /// Unit normal.
    pub normal: Vec3,
}

impl Plane {
    /// A plane through `point` with normal `normal` (normalised here).
    pub fn new(point: Vec3, normal: Vec3) -> Plane {
        Plane {
            point,
            normal: normal.normalize_or_zero(),
        }
    }
}

/// A triangle with optional per-vertex normals (interpolated when present).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    /// Vertices.
    pub v: [Vec3; 3],
    /// Per-vertex unit normals, if the source gave them.
    pub normals: Option<[Vec3; 3]>,
}

impl Triangle {
    /// A flat triangle (no vertex normals).
    pub fn new(a: Vec3, b: Vec3, c: Vec3) -> Triangle {
        Triangle {
            v: [a, b, c],
            normals: None,
        }
    }

    /// A triangle whose shading normal interpolates the vertex normals `n`.
    pub fn with_normals(v: [Vec3; 3], n: [Vec3; 3]) -> Triangle {
        Triangle {
            v,
            normals: Some(n),
        }
    }

    /// Unit face normal `normalize((b-a)×(c-a))`, or None for a degenerate (zero-area or non-finite) triangle.
    pub fn face_normal(&self) -> Option<Vec3> {
        face_normal(&self.v)
    }
}

/// Face normal computed in f64 so that thin but valid triangles are not mistaken for degenerate
/// ones by f32 underflow/cancellation in the cross product.
pub(crate) fn face_normal(v: &[Vec3; 3]) -> Option<Vec3> {
    if !(v[0].is_finite() && v[1].is_finite() && v[2].is_finite()) {
        return None;
    }
    let a = wide3(v[0]);
    let n: DVec3 = (wide3(v[1]) - a).cross(wide3(v[2]) - a);
    let len = n.length();
    if !(len > 0.0 && len.is_finite()) {
        return None;
    }
    let n = narrow3(n / len);
    // Guards against a cross product of (exactly) collinear points cast down to zero.
    (n.length_squared() > 0.5).then_some(n)
}

/// Whether [`face_normal`] finds a normal, mostly without its f64 arithmetic (the builder asks
/// this of every face).
///
/// Accepts at once when a component of the cross product, computed in the working precision,
/// is 1e-4 of the sum of its two products' magnitudes or more: its rounding error (edges and
/// products, a few ulps of that sum) is then far smaller than the value, so the exact cross
/// product, and the f64 one `face_normal` computes, is not zero either. The bound on the
/// magnitude keeps underflowed products out of that argument. Everything else gets the full test.
pub(crate) fn has_face_normal(v: &[Vec3; 3]) -> bool {
    if v[0].is_finite() && v[1].is_finite() && v[2].is_finite() {
        let a = v[1] - v[0];
        let b = v[2] - v[0];
        let pairs = [
            (a.y * b.z, a.z * b.y),
            (a.z * b.x, a.x * b.z),
            (a.x * b.y, a.y * b.x),
        ];
        for (p, q) in pairs {
            let c = (p - q).abs();
            if c.is_finite() && c >= 1e-4 * (p.abs() + q.abs()) && c > 1e-30 {
                return true;
            }
        }
    }
    face_normal(v).is_some()
}

/// A ray with everything the primitive tests precompute once per ray.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PreparedRay {
    pub o: Vec3,
    pub d: Vec3,
    /// |d|, for the relative parallel test of planes.
    pub d_len: Real,
    // Watertight test set-up (Woop et al. 2013): the axis of largest |d| becomes z.
    /// Which of the six axis permutations `(kx, ky, kz)` the ray uses: an index into `PERMS`.
    perm: u8,
    sx: Real,
    sy: Real,
    sz: Real,
}

/// The ray-frame axes `(kx, ky, kz)` by `PreparedRay::perm`: kz is the axis of largest |d|,
/// and kx, ky follow it cyclically, swapped when `d[kz] < 0` (which keeps the winding of the
/// projected triangle, so a positive determinant means front-facing).
const PERMS: [(usize, usize, usize); 6] = [
    (1, 2, 0),
    (2, 1, 0),
    (2, 0, 1),
    (0, 2, 1),
    (0, 1, 2),
    (1, 0, 2),
];

impl PreparedRay {
    /// None for a ray that cannot hit anything (non-finite, or zero direction).
    #[inline]
    pub fn new(o: Vec3, d: Vec3) -> Option<PreparedRay> {
        if !(o.is_finite() && d.is_finite()) || d == Vec3::ZERO {
            return None;
        }
        let ad = d.abs();
        let kz = if ad.x >= ad.y && ad.x >= ad.z {
            0
        } else if ad.y >= ad.z {
            1
        } else {
            2
        };
        let da = d.to_array();
        let perm = 2 * kz + usize::from(da[kz] < 0.0);
        let (kx, ky, kz) = PERMS[perm];
        Some(PreparedRay {
            o,
            d,
            d_len: d.length(),
            perm: perm as u8,
            sx: da[kx] / da[kz],
            sy: da[ky] / da[kz],
            sz: 1.0 / da[kz],
        })
    }
}

/// Watertight ray/triangle test (Woop, Benthin, Wald 2013): the edge functions are evaluated in a
/// ray-aligned frame where they only depend on the edge's own two vertices, so a ray crossing a
/// shared edge sees the same sign from both triangles and cannot slip through. Exact zeros are
/// re-evaluated in f64 as in the paper. The final `t > δt` check is pbrt-v4's conservative bound
/// that the hit really is in front of the origin.
///
/// Returns `(t, [b0, b1, b2])` with `b_i` the barycentric weight of vertex `i`.
#[inline(always)]
pub(crate) fn triangle_intersect(r: &PreparedRay, v: &[Vec3; 3]) -> Option<(Real, [Real; 3])> {
    // Constant axes let every `a[kx]` compile to a plain field access instead of a run-time
    // indexed one (the permutation is fixed per ray, so the branch is predicted).
    // (Arms in `PERMS` order.)
    match r.perm {
        0 => triangle_intersect_k::<1, 2, 0>(r, v),
        1 => triangle_intersect_k::<2, 1, 0>(r, v),
        2 => triangle_intersect_k::<2, 0, 1>(r, v),
        3 => triangle_intersect_k::<0, 2, 1>(r, v),
        4 => triangle_intersect_k::<0, 1, 2>(r, v),
        _ => triangle_intersect_k::<1, 0, 2>(r, v),
    }
}

/// [`triangle_intersect`] for the ray-frame axes `KX`, `KY`, `KZ` (`PERMS[r.perm]`).
#[inline(always)]
fn triangle_intersect_k<const KX: usize, const KY: usize, const KZ: usize>(
    r: &PreparedRay,
    v: &[Vec3; 3],
) -> Option<(Real, [Real; 3])> {
    let a = v[0] - r.o;
    let b = v[1] - r.o;
    let c = v[2] - r.o;
    let (kx, ky, kz) = (KX, KY, KZ);
    let ax = a[kx] - r.sx * a[kz];
    let ay = a[ky] - r.sy * a[kz];
    let bx = b[kx] - r.sx * b[kz];
    let by = b[ky] - r.sy * b[kz];
    let cx = c[kx] - r.sx * c[kz];
    let cy = c[ky] - r.sy * c[kz];

    let mut u = cx * by - cy * bx;
    let mut v_ = ax * cy - ay * cx;
    let mut w = bx * ay - by * ax;
    if u == 0.0 || v_ == 0.0 || w == 0.0 {
        // Re-evaluated in higher precision, so the sign of an edge function through a vertex or
        // edge is exact (see `diff_of_products`).
        u = diff_of_products(cx, by, cy, bx);
        v_ = diff_of_products(ax, cy, ay, cx);
        w = diff_of_products(bx, ay, by, ax);
    }
    if (u < 0.0 || v_ < 0.0 || w < 0.0) && (u > 0.0 || v_ > 0.0 || w > 0.0) {
        return None;
    }
    let det = u + v_ + w;
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let az = r.sz * a[kz];
    let bz = r.sz * b[kz];
    let cz = r.sz * c[kz];
    let t_scaled = u * az + v_ * bz + w * cz;
    // t = t_scaled / det must be > 0: same sign (NaN-safe comparisons).
    if det > 0.0 {
        if !(t_scaled > 0.0) {
            return None;
        }
    } else if !(t_scaled < 0.0) {
        return None;
    }
    let inv_det = 1.0 / det;
    let t = t_scaled * inv_det;

    // pbrt-v4: reject t within its own rounding error of 0 (sign of t not certain there).
    let max_zt = az.abs().max(bz.abs()).max(cz.abs());
    let delta_z = gamma(3) * max_zt;
    let max_xt = ax.abs().max(bx.abs()).max(cx.abs());
    let max_yt = ay.abs().max(by.abs()).max(cy.abs());
    let delta_x = gamma(5) * (max_xt + max_zt);
    let delta_y = gamma(5) * (max_yt + max_zt);
    let delta_e = 2.0 * (gamma(2) * max_xt * max_yt + delta_y * max_xt + delta_x * max_yt);
    let max_e = u.abs().max(v_.abs()).max(w.abs());
    let delta_t =
        3.0 * (gamma(3) * max_e * max_zt + delta_e * max_zt + delta_z * max_e) * inv_det.abs();
    if !(t > delta_t) || t == Real::INFINITY {
        return None;
    }
    Some((t, [u * inv_det, v_ * inv_det, w * inv_det]))
}

/// Primitives in a leaf block (structure of arrays, one lane each).
pub(crate) const BLOCK: usize = 4;

/// The vertices of a block's triangles: `v[vertex][axis][lane]`.
pub(crate) type BlockVertices = [[[Real; BLOCK]; 3]; 3];

/// What [`triangles_intersect`] found: bit `l` of `mask` is set when lane `l`'s triangle is
/// hit, at `t[l]` with barycentrics `bary[k][l]` (vertex `k`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct BlockHits {
    pub(crate) mask: u32,
    pub(crate) t: [Real; BLOCK],
    pub(crate) bary: [[Real; BLOCK]; 3],
}

impl BlockHits {
    /// Lane `l`'s hit as [`triangle_intersect`] gives it.
    #[inline(always)]
    pub(crate) fn lane(&self, l: usize) -> (Real, [Real; 3]) {
        (
            self.t[l],
            [self.bary[0][l], self.bary[1][l], self.bary[2][l]],
        )
    }
}

/// [`triangle_intersect`] of the triangles of a block in the lanes of `lanes` (bit `l`: lane
/// `l`) at once, the same answer bit for bit in every lane: each lane runs the scalar test's
/// IEEE operations in its order (Rust neither fuses nor reorders them, whatever the register
/// width), and a lane whose edge functions need the f64 re-evaluation takes the scalar test
/// itself. Lanes whose vertices are NaN (the empty lanes of a block) are never hit.
#[inline(always)]
pub(crate) fn triangles_intersect(r: &PreparedRay, v: &BlockVertices, lanes: u32) -> BlockHits {
    // (Arms in `PERMS` order, as in `triangle_intersect`.)
    match r.perm {
        0 => triangles_intersect_k::<1, 2, 0>(r, v, lanes),
        1 => triangles_intersect_k::<2, 1, 0>(r, v, lanes),
        2 => triangles_intersect_k::<2, 0, 1>(r, v, lanes),
        3 => triangles_intersect_k::<0, 2, 1>(r, v, lanes),
        4 => triangles_intersect_k::<0, 1, 2>(r, v, lanes),
        _ => triangles_intersect_k::<1, 0, 2>(r, v, lanes),
    }
}

/// [`triangles_intersect`] for the ray-frame axes `KX`, `KY`, `KZ`: `triangle_intersect_k`
/// line by line, in four lanes (SSE in the f32 build). The lanes' `max` returns its second
/// operand when either is NaN, where the scalar test's returns the other one; no NaN reaches a
/// `max` of a lane whose result is kept (its edge functions, determinant and scaled distance
/// are all numbers by then, and `abs` makes every zero +0), so the bits agree.
#[inline(always)]
fn triangles_intersect_k<const KX: usize, const KY: usize, const KZ: usize>(
    r: &PreparedRay,
    v: &BlockVertices,
    lanes: u32,
) -> BlockHits {
    let o = r.o.to_array();
    // `a = v[0] - r.o` and so on: only the components the test reads.
    let rel = |k: usize, axis: usize| Vec4::from_array(v[k][axis]) - Vec4::splat(o[axis]);
    let (a_x, a_y, a_z) = (rel(0, KX), rel(0, KY), rel(0, KZ));
    let (b_x, b_y, b_z) = (rel(1, KX), rel(1, KY), rel(1, KZ));
    let (c_x, c_y, c_z) = (rel(2, KX), rel(2, KY), rel(2, KZ));
    let (sx, sy, sz) = (Vec4::splat(r.sx), Vec4::splat(r.sy), Vec4::splat(r.sz));
    let ax = a_x - sx * a_z;
    let ay = a_y - sy * a_z;
    let bx = b_x - sx * b_z;
    let by = b_y - sy * b_z;
    let cx = c_x - sx * c_z;
    let cy = c_y - sy * c_z;

    let u = cx * by - cy * bx;
    let v_ = ax * cy - ay * cx;
    let w = bx * ay - by * ax;
    let zero = Vec4::ZERO;
    // Lanes with an exact zero edge function take the scalar test (its f64 re-evaluation).
    let zeros = (u.cmpeq(zero) | v_.cmpeq(zero) | w.cmpeq(zero)).bitmask() & lanes;
    let negative = u.cmplt(zero) | v_.cmplt(zero) | w.cmplt(zero);
    let positive = u.cmpgt(zero) | v_.cmpgt(zero) | w.cmpgt(zero);
    let outside = (negative & positive).bitmask();
    let det = u + v_ + w;
    let flat = (det.cmpeq(zero) | !det.is_finite_mask()).bitmask();
    let mut hits = BlockHits {
        mask: !(zeros | outside | flat) & lanes,
        t: [Real::INFINITY; BLOCK],
        bary: [[0.0; BLOCK]; 3],
    };
    if hits.mask != 0 {
        let az = sz * a_z;
        let bz = sz * b_z;
        let cz = sz * c_z;
        let t_scaled = u * az + v_ * bz + w * cz;
        let det_positive = det.cmpgt(zero);
        let same_sign =
            (det_positive & t_scaled.cmpgt(zero)) | (!det_positive & t_scaled.cmplt(zero));
        let inv_det = Vec4::ONE / det;
        let t = t_scaled * inv_det;
        let g = |n: i32| Vec4::splat(gamma(n));
        let max_zt = az.abs().max(bz.abs()).max(cz.abs());
        let delta_z = g(3) * max_zt;
        let max_xt = ax.abs().max(bx.abs()).max(cx.abs());
        let max_yt = ay.abs().max(by.abs()).max(cy.abs());
        let delta_x = g(5) * (max_xt + max_zt);
        let delta_y = g(5) * (max_yt + max_zt);
        let delta_e =
            Vec4::splat(2.0) * (g(2) * max_xt * max_yt + delta_y * max_xt + delta_x * max_yt);
        let max_e = u.abs().max(v_.abs()).max(w.abs());
        let delta_t = Vec4::splat(3.0)
            * (g(3) * max_e * max_zt + delta_e * max_zt + delta_z * max_e)
            * inv_det.abs();
        let in_front = t.cmpgt(delta_t) & t.cmpne(Vec4::splat(Real::INFINITY));
        hits.mask &= (same_sign & in_front).bitmask();
        hits.t = t.to_array();
        hits.bary = [u, v_, w].map(|e| (e * inv_det).to_array());
    }
    let mut zeros = zeros;
    while zeros != 0 {
        let l = zeros.trailing_zeros() as usize & (BLOCK - 1);
        zeros &= zeros - 1;
        let tri = block_triangle(v, l);
        if let Some((t, b)) = triangle_intersect_k::<KX, KY, KZ>(r, &tri) {
            hits.mask |= 1 << l;
            hits.t[l] = t;
            for (k, b) in b.into_iter().enumerate() {
                hits.bary[k][l] = b;
            }
        }
    }
    hits
}

/// A triangle test's answer: distance and barycentrics.
#[cfg(test)]
type TriangleHit = Option<(Real, [Real; 3])>;

/// For tests: the lane test of up to four triangles in one block (the other lanes empty), and
/// the scalar test of each, lane by lane as `[lanes, scalar]`; None when the ray cannot hit.
#[cfg(test)]
#[allow(dead_code)] // used by the f32 and f64 tests, not by every build
pub(crate) fn lanes_against_scalar(
    o: Vec3,
    d: Vec3,
    tris: &[[Vec3; 3]],
) -> Option<Vec<[TriangleHit; 2]>> {
    let r = PreparedRay::new(o, d)?;
    let mut v: BlockVertices = [[[Real::NAN; BLOCK]; 3]; 3];
    for (l, t) in tris.iter().enumerate().take(BLOCK) {
        for (k, p) in t.iter().enumerate() {
            for axis in 0..3 {
                v[k][axis][l] = p[axis];
            }
        }
    }
    let hits = triangles_intersect(&r, &v, (1 << BLOCK) - 1);
    let lanes = (0..BLOCK).map(|l| {
        let lane = (hits.mask >> l & 1 != 0).then(|| hits.lane(l));
        [lane, tris.get(l).and_then(|t| triangle_intersect(&r, t))]
    });
    Some(lanes.collect())
}

/// The vertices of lane `l`'s triangle in a block.
#[inline(always)]
pub(crate) fn block_triangle(v: &BlockVertices, l: usize) -> [Vec3; 3] {
    [0, 1, 2].map(|k| Vec3::new(v[k][0][l], v[k][1][l], v[k][2][l]))
}

/// Distance to a triangle, or +inf on a miss.
#[inline(always)]
pub(crate) fn triangle_t(r: &PreparedRay, v: &[Vec3; 3]) -> Real {
    match triangle_intersect(r, v) {
        Some((t, _)) => t,
        None => Real::INFINITY,
    }
}

/// Surface data of a triangle hit: `(point, shading normal, geometric normal, error)`.
///
/// The point is the barycentric combination of the vertices (not `o + t d`), whose error bound
/// (pbrt-v4: γ7 Σ|b_i v_i|) does not grow with the ray length.
#[inline]
pub(crate) fn triangle_hit(
    bary: [Real; 3],
    v: &[Vec3; 3],
    vertex_normals: Option<&[Vec3; 3]>,
) -> (Vec3, Vec3, Vec3, Vec3) {
    let p0 = bary[0] * v[0];
    let p1 = bary[1] * v[1];
    let p2 = bary[2] * v[2];
    let point = p0 + p1 + p2;
    let error = gamma(7) * (p0.abs() + p1.abs() + p2.abs());
    // Only non-degenerate triangles reach here, so the face normal exists.
    let mut ng = face_normal(v).unwrap_or(Vec3::Z);
    let ns = match vertex_normals {
        Some(n) => {
            let ns = (bary[0] * n[0] + bary[1] * n[1] + bary[2] * n[2]).normalize_or_zero();
            if ns == Vec3::ZERO || !ns.is_finite() {
                // Opposing or zero vertex normals: fall back to the face normal.
                ng
            } else {
                // pbrt's convention: the geometric normal lies in the shading normal's hemisphere, so
                // the winding of the source does not matter once normals are given.
                if ng.dot(ns) < 0.0 {
                    ng = -ng;
                }
                ns
            }
        }
        None => ng,
    };
    (point, ns, ng, error)
}

/// Distance to a sphere, or +inf on a miss; the far root when the origin is inside.
///
/// "Precision Improvements for Ray/Sphere Intersection" (Ray Tracing Gems ch. 7): the discriminant
/// is `r² - |l|²` with `l` the vector from the centre to the closest approach, instead of
/// `b² - 4ac` which cancels catastrophically for small or distant spheres; the near root comes
/// from `c/q` so it does not cancel either.
#[inline(always)]
pub(crate) fn sphere_t(r: &PreparedRay, center: Vec3, radius: Real) -> Real {
    let f = r.o - center;
    let a = r.d.dot(r.d);
    let b = f.dot(r.d); // half of the usual b
    let r2 = radius * radius;
    let c = f.dot(f) - r2;
    let l = f - (b / a) * r.d;
    let disc = a * (r2 - l.dot(l)); // = b² - ac
    if !(disc >= 0.0) {
        return Real::INFINITY;
    }
    let q = -(b + disc.sqrt().copysign(b));
    if q == 0.0 {
        // Tangent at the origin itself: t = 0 is not a hit.
        return Real::INFINITY;
    }
    let t0 = c / q;
    let t1 = q / a;
    let (t_near, t_far) = if t0 <= t1 { (t0, t1) } else { (t1, t0) };
    let t = if t_near > 0.0 { t_near } else { t_far };
    if t > 0.0 && t < Real::INFINITY {
        t
    } else {
        Real::INFINITY
    }
}

/// Surface data of a sphere hit: `(point, normal, error)`.
///
/// The point is reprojected onto the sphere (centre + r·n) which removes the error along the normal
/// that `o + t d` carries; the bound is pbrt's γ5|p - c| for the reprojection plus the rounding of
/// the final addition of the centre.
#[inline]
pub(crate) fn sphere_hit(
    r: &PreparedRay,
    t: Real,
    center: Vec3,
    radius: Real,
) -> (Vec3, Vec3, Vec3) {
    // Centre-relative: `r.o + t·d - center` would first round the absolute hit point to the
    // ulps of its coordinates (1e5 away: ~0.008), and the normal with it.
    let v = (r.o - center) + t * r.d;
    let n = {
        let n = v.normalize_or_zero();
        if n == Vec3::ZERO {
            // Unreachable for radius > 0 unless it underflows; any unit vector keeps the output finite.
            -r.d.normalize_or_zero()
        } else {
            n
        }
    };
    let p_rel = n * radius;
    let point = center + p_rel;
    let error = gamma(5) * p_rel.abs() + gamma(2) * point.abs();
    (point, n, error)
}

/// Distance to a plane, or +inf on a miss (including rays parallel to it within f32 precision).
#[inline(always)]
pub(crate) fn plane_t(r: &PreparedRay, point: Vec3, normal: Vec3) -> Real {
    let denom = normal.dot(r.d);
    // Relative test: |cos| below f32 resolution means "parallel"; also rejects NaN.
    if !(denom.abs() > Real::EPSILON * r.d_len) {
        return Real::INFINITY;
    }
    let t = normal.dot(point - r.o) / denom;
    if t > 0.0 && t < Real::INFINITY {
        t
    } else {
        Real::INFINITY
    }
}

/// Surface data of a plane hit: `(point, error)`.
///
/// `o + t d` is projected back onto the plane so that its error along the normal no longer scales
/// with `t`; the bound covers the projection's dot product and the final rounding.
#[inline]
pub(crate) fn plane_hit(r: &PreparedRay, t: Real, p0: Vec3, n: Vec3) -> (Vec3, Vec3) {
    let p = r.o + t * r.d;
    let p = p - n * n.dot(p - p0);
    let an = n.abs();
    let error = gamma(2) * p.abs() + an * (gamma(4) * an.dot((p - p0).abs()));
    (p, error)
}

#[cfg(test)]
mod tests {
    use super::{face_normal, has_face_normal, Real, Vec3};
    use crate::tests::Rng;

    /// The quick test agrees with `face_normal` on random triangles at many scales, on
    /// needles, slivers and nearly collinear points, and on exact degenerates.
    #[test]
    fn has_face_normal_agrees_with_face_normal() {
        let mut rng = Rng::new(7);
        let mut quick = 0;
        let mut degenerate = 0;
        for i in 0..200_000 {
            let scale = (10.0 as Real).powi(rng.int(-30, 30));
            let mut p = || {
                Vec3::new(
                    rng.range(-1.0, 1.0) as Real,
                    rng.range(-1.0, 1.0) as Real,
                    rng.range(-1.0, 1.0) as Real,
                ) * scale
            };
            let (a, b) = (p(), p());
            let c = match i % 5 {
                // Random.
                0 => p(),
                // Nearly on the line ab, by a relative 1e-3 .. 1e-9.
                1 => {
                    let eps = (10.0 as Real).powi(-(3 + i / 5 % 7));
                    a + (b - a) * 0.37 + p() * eps
                }
                // Exactly collinear (when the arithmetic is exact) or a repeated vertex.
                2 => a + (b - a) * 0.5,
                3 => a,
                // A needle: c next to b.
                _ => b + p() * 1e-6,
            };
            let v = [a, b, c];
            let full = face_normal(&v).is_some();
            assert_eq!(has_face_normal(&v), full, "{v:?}");
            quick += full as u32;
            degenerate += !full as u32;
        }
        assert!(
            quick > 100_000 && degenerate > 30_000,
            "{quick} {degenerate}"
        );
        for v in [
            [Vec3::ZERO; 3],
            [Vec3::ZERO, Vec3::X, Vec3::splat(Real::NAN)],
            [Vec3::ZERO, Vec3::X, Vec3::splat(Real::INFINITY)],
            [
                Vec3::splat(Real::MAX),
                -Vec3::splat(Real::MAX),
                Vec3::new(Real::MAX, 0.0, 0.0),
            ],
        ] {
            assert_eq!(has_face_normal(&v), face_normal(&v).is_some(), "{v:?}");
        }
    }
}
