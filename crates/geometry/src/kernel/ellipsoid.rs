//! A sphere under a general affine map: an ellipsoid (or a sheared, rotated, moved sphere).
//!
//! The ray is taken into the sphere's own coordinates with the inverse map and tested there
//! against the plain sphere; since an affine map keeps straight lines and ratios along them,
//! the unnormalised object-space direction gives the same `t` as the world ray. The normal
//! goes back to the world by the inverse transpose, which keeps it perpendicular to the
//! surface under non-uniform scale.

use super::{Affine, Mat3, Real, Vec3, Vec3A};

use super::float::gamma;
use super::shapes::{sphere_hit, sphere_t, PreparedRay};
use super::Sphere;

/// A [`Sphere`] in its own coordinates, placed in the world by `to_world`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ellipsoid {
    /// The sphere before the map.
    pub sphere: Sphere,
    /// Object to world.
    pub to_world: Affine,
    to_object: Affine,
    /// Inverse transpose of the linear part: normals from object to world.
    normal_to_world: Mat3,
}

impl Ellipsoid {
    /// `sphere` placed by `to_world` (a singular or non-finite map makes an ellipsoid that
    /// [`is_valid`](Self::is_valid) rejects and a geometry never hits).
    pub fn new(sphere: Sphere, to_world: Affine) -> Self {
        let to_object = to_world.inverse();
        Ellipsoid {
            sphere,
            to_world,
            to_object,
            normal_to_world: to_object.matrix3.transpose(),
        }
    }

    /// Finite, invertible map and a valid sphere.
    pub fn is_valid(&self) -> bool {
        let det = self.to_world.matrix3.determinant();
        self.sphere.is_valid()
            && det != 0.0
            && det.is_finite()
            && self.to_world.translation.is_finite()
            && self.to_object.matrix3.is_finite()
            && self.to_object.translation.is_finite()
    }

    /// The ray in object coordinates (same `t`), or `None` if it cannot hit.
    fn object_ray(&self, r: &PreparedRay) -> Option<PreparedRay> {
        let o = self.to_object.transform_point3(r.o);
        let d = self.to_object.transform_vector3(r.d);
        PreparedRay::new(o, d)
    }

    /// Distance to the surface along `r`, +inf on a miss.
    pub(crate) fn t(&self, r: &PreparedRay) -> Real {
        match self.object_ray(r) {
            Some(or) => sphere_t(&or, self.sphere.center, self.sphere.radius),
            None => Real::INFINITY,
        }
    }

    /// Surface data of a hit at `t`: `(point, unit normal, error bound of the point)`.
    pub(crate) fn hit(&self, r: &PreparedRay, t: Real) -> (Vec3, Vec3, Vec3) {
        let Some(or) = self.object_ray(r) else {
            return (
                r.o + t * r.d,
                -r.d.normalize_or_zero(),
                Vec3::splat(Real::INFINITY),
            );
        };
        let (p, n, e) = sphere_hit(&or, t, self.sphere.center, self.sphere.radius);
        let point = self.to_world.transform_point3(p);
        let normal = (self.normal_to_world * Vec3A::from(n))
            .normalize_or_zero()
            .into();
        // The object-space bound carried through |M|, plus the rounding of M·p + t.
        let m = self.to_world.matrix3;
        let abs_m = Mat3::from_cols(m.x_axis.abs(), m.y_axis.abs(), m.z_axis.abs());
        let carried = Vec3::from(abs_m * Vec3A::from(e));
        let rounding = gamma(4)
            * (Vec3::from(abs_m * Vec3A::from(p.abs()))
                + Vec3::from(self.to_world.translation.abs()));
        let normal = if normal == Vec3::ZERO {
            -r.d.normalize_or_zero()
        } else {
            normal
        };
        (point, normal, carried + rounding)
    }

    /// Axis-aligned bounds in the world: the sphere's box under the map (exact for an
    /// ellipsoid: the extent along axis k is `r·|row k of M|`).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let c = self.to_world.transform_point3(self.sphere.center);
        let m = self.to_world.matrix3.transpose(); // rows of M as columns
        let extent =
            self.sphere.radius * Vec3::new(m.x_axis.length(), m.y_axis.length(), m.z_axis.length());
        (c - extent, c + extent)
    }

    /// [`bounds`](Self::bounds) widened to contain every point [`t`](Self::t) can report,
    /// for the BVH: the test runs in object coordinates, so its hit points stray from the
    /// surface by a few roundings of the magnitudes involved, magnified up to the map's
    /// condition number. The margin, `2^-10 · cond · (|centre| + extent)` per axis, covers
    /// that for rays from up to several hundred times the ellipsoid's distance from the origin,
    /// and costs at most a slightly larger box.
    pub(crate) fn padded_bounds(&self) -> (Vec3, Vec3) {
        let (lo, hi) = self.bounds();
        let norm = |m: Mat3| {
            let t = m.transpose();
            (t.x_axis.abs().element_sum())
                .max(t.y_axis.abs().element_sum())
                .max(t.z_axis.abs().element_sum())
        };
        let cond = norm(self.to_world.matrix3) * norm(self.to_object.matrix3);
        let size = (hi - lo) * 0.5 + ((lo + hi) * 0.5).abs();
        let pad = size * (cond.max(1.0) * (2.0 as Real).powi(-10));
        (lo - pad, hi + pad)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn prepared(o: Vec3, d: Vec3) -> PreparedRay {
        PreparedRay::new(o, d.normalize()).unwrap()
    }

    #[test]
    fn a_stretched_unit_sphere_is_hit_where_the_ellipsoid_is() {
        // x²/4 + y² + z² = 1, moved to z = -5.
        let e = Ellipsoid::new(
            Sphere {
                center: Vec3::ZERO,
                radius: 1.0,
            },
            Affine::from_translation(Vec3::new(0.0, 0.0, -5.0))
                * Affine::from_scale(Vec3::new(2.0, 1.0, 1.0)),
        );
        // Along x from far away: the tip is at x = -2.
        let r = prepared(Vec3::new(-10.0, 0.0, -5.0), Vec3::X);
        assert_eq!(e.t(&r), 8.0);
        let (p, n, _) = e.hit(&r, 8.0);
        assert_eq!((p, n), (Vec3::new(-2.0, 0.0, -5.0), Vec3::NEG_X));
        // Straight down the z axis from the origin: the near side is at z = -4.
        let r = prepared(Vec3::ZERO, Vec3::NEG_Z);
        assert_eq!(e.t(&r), 4.0);
        // At x = 1 (x²/4 = 1/4): y² + z'² = 3/4, so along -z it meets z' = √0.75.
        let r = prepared(Vec3::new(1.0, 0.0, 0.0), Vec3::NEG_Z);
        let t = e.t(&r);
        assert!((t - (5.0 - (0.75 as Real).sqrt())).abs() < 1e-5, "{t}");
        // The normal there is the gradient (x/4, y, z') = (0.25, 0, √0.75), normalised: not
        // the radial direction (1, 0, √0.75) a plain scaling of the normal would give.
        let (_, n, error) = e.hit(&r, t);
        let want = Vec3::new(0.25, 0.0, (0.75 as Real).sqrt()).normalize();
        assert!((n - want).length() < 1e-5, "{n} vs {want}");
        assert!(error.max_element() < 1e-5 && error.min_element() >= 0.0);
        // Just past the tip in y (the ellipsoid is 1 tall): a miss.
        let r = prepared(Vec3::new(0.0, 1.001, 0.0), Vec3::NEG_Z);
        assert_eq!(e.t(&r), Real::INFINITY);
        let (lo, hi) = e.bounds();
        assert_eq!(
            (lo, hi),
            (Vec3::new(-2.0, -1.0, -6.0), Vec3::new(2.0, 1.0, -4.0))
        );
    }

    #[test]
    fn singular_maps_are_invalid() {
        let s = Sphere {
            center: Vec3::ZERO,
            radius: 1.0,
        };
        assert!(!Ellipsoid::new(s, Affine::from_scale(Vec3::new(1.0, 0.0, 1.0))).is_valid());
        assert!(Ellipsoid::new(s, Affine::from_rotation_z(0.3)).is_valid());
    }
}
