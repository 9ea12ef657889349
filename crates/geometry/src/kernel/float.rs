//! Floating-point error helpers (pbrt-v4 conventions).

use super::Real;

/// Unit roundoff of f32: half the distance from 1 to the next float.
const UNIT_ROUNDOFF: Real = Real::EPSILON * 0.5;

/// pbrt's γ(n) = n·u / (1 - n·u): bound on the relative error of `n` chained f32 operations.
#[inline(always)]
pub(crate) const fn gamma(n: i32) -> Real {
    let nu = n as Real * UNIT_ROUNDOFF;
    nu / (1.0 - nu)
}

/// Smallest float strictly greater than `v` (f32::next_up needs Rust 1.86, above our MSRV).
#[inline]
pub(crate) fn next_float_up(v: Real) -> Real {
    if v.is_infinite() && v > 0.0 || v.is_nan() {
        return v;
    }
    // -0.0 and +0.0 both step to the smallest positive subnormal.
    let v = if v == 0.0 { 0.0 } else { v };
    let bits = v.to_bits();
    let bits = if v >= 0.0 { bits + 1 } else { bits - 1 };
    Real::from_bits(bits)
}

/// Largest float strictly smaller than `v`.
#[inline]
pub(crate) fn next_float_down(v: Real) -> Real {
    -next_float_up(-v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn next_float_steps_one_ulp() {
        assert_eq!(next_float_up(1.0), 1.0 + Real::EPSILON);
        assert_eq!(next_float_down(1.0), 1.0 - Real::EPSILON / 2.0);
        assert_eq!(next_float_up(0.0), Real::from_bits(1));
        assert_eq!(next_float_up(-0.0), Real::from_bits(1));
        assert_eq!(next_float_down(0.0), -Real::from_bits(1));
        assert_eq!(next_float_up(-1.0), -1.0 + Real::EPSILON / 2.0);
        assert!(gamma(3) > 3.0 * Real::EPSILON / 2.0);
    }
}
