//! What a front end asks of a render (rays per pixel, adaptive threshold, precision, size,
//! threads, AOVs), checked once against the limits every front end shares, and turned into
//! [`RenderOptions`]: the command line's flags, `lumen serve` and the Python package's keyword
//! arguments all go through [`RenderRequest::check`].

use std::fmt;
use std::str::FromStr;

use crate::aov::Aov;
use crate::pass::{Precision, RenderOptions};
use crate::sampling::Sampling;

/// Largest image side, as the scene format allows.
pub const MAX_SIDE: u32 = lumen_scene::MAX_IMAGE_SIZE;
/// Most camera rays per pixel.
pub const MAX_SPP: u32 = 4096;
/// Most worker threads.
pub const MAX_THREADS: u32 = 1024;
/// Rays per pixel where adaptive sampling refines, when the request names none.
pub const ADAPTIVE_SPP: u32 = 16;

/// A render as a front end asks for it; `None` (or empty) is the default. Whole numbers are
/// taken as given (`i64`), so that a value out of range is refused with its argument's name
/// rather than wrapped.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RenderRequest {
    /// Camera rays per pixel (`1..=MAX_SPP`); with `adaptive`, the count where it refines.
    pub spp: Option<i64>,
    /// Adaptive antialiasing: refine where a neighbour differs by more than this.
    pub adaptive: Option<f64>,
    /// The float type of the beauty image (default f32).
    pub precision: Option<Precision>,
    /// Width override (`1..=MAX_SIDE`).
    pub width: Option<i64>,
    /// Height override (`1..=MAX_SIDE`).
    pub height: Option<i64>,
    /// Worker threads (`1..=MAX_THREADS`; default all cores).
    pub threads: Option<i64>,
    /// Term images to render beside the beauty image.
    pub aovs: Vec<Aov>,
    /// With `aovs`: also each light's share of the per-light terms.
    pub per_light: bool,
}

/// A checked [`RenderRequest`].
#[derive(Clone, Debug, PartialEq)]
pub struct RenderPlan {
    /// Sampling, precision and threads of the pass.
    pub options: RenderOptions,
    /// Width and height overrides (`None` keeps the camera's).
    pub size: (Option<u32>, Option<u32>),
    /// The term images asked for.
    pub aovs: Vec<Aov>,
    /// Whether each light's terms are asked for too.
    pub per_light: bool,
}

/// Why a request was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RequestError {
    /// A whole number outside its range.
    #[error("{argument}: {value} is not in 1..={max}")]
    OutOfRange {
        /// The argument (`spp`, `width`, `height`, `threads`).
        argument: &'static str,
        /// The value given.
        value: i64,
        /// The largest value allowed.
        max: u32,
    },
    /// The adaptive threshold is not one.
    #[error("adaptive: {0}")]
    Threshold(NotAThreshold<f64>),
    /// Term images were asked for in double precision, which only the beauty image has.
    #[error("AOV images are computed in f32 only")]
    AovsInF64,
}

/// A threshold that is negative, not finite, or (in f64) too large for f32.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("{0} is not a threshold: use a finite number >= 0")]
pub struct NotAThreshold<T: fmt::Display + fmt::Debug>(pub T);

/// `t` as an adaptive threshold: finite and `>= 0`.
pub fn threshold_f32(t: f32) -> Result<f32, NotAThreshold<f32>> {
    if t.is_finite() && t >= 0.0 {
        Ok(t)
    } else {
        Err(NotAThreshold(t))
    }
}

/// `t` as an adaptive threshold: finite and `>= 0`, and finite in f32 (which the render uses).
pub fn threshold(t: f64) -> Result<f32, NotAThreshold<f64>> {
    if t.is_finite() && t >= 0.0 && (t as f32).is_finite() {
        Ok(t as f32)
    } else {
        Err(NotAThreshold(t))
    }
}

/// `value` within `1..=max`, for the argument `argument`.
fn whole(
    argument: &'static str,
    value: Option<i64>,
    max: u32,
) -> Result<Option<u32>, RequestError> {
    match value {
        None => Ok(None),
        Some(v) if (1..=i64::from(max)).contains(&v) => Ok(Some(v as u32)),
        Some(value) => Err(RequestError::OutOfRange {
            argument,
            value,
            max,
        }),
    }
}

impl RenderRequest {
    /// Checks every argument (in the order spp, threads, width, height, adaptive) and makes
    /// the options: `adaptive` refines with `spp` rays ([`ADAPTIVE_SPP`] by default), `spp`
    /// alone above 1 is stratified, otherwise one ray through the pixel centre.
    pub fn check(&self) -> Result<RenderPlan, RequestError> {
        let spp = whole("spp", self.spp, MAX_SPP)?;
        let threads = whole("threads", self.threads, MAX_THREADS)?;
        let size = (
            whole("width", self.width, MAX_SIDE)?,
            whole("height", self.height, MAX_SIDE)?,
        );
        let adaptive = self
            .adaptive
            .map(threshold)
            .transpose()
            .map_err(RequestError::Threshold)?;
        let precision = self.precision.unwrap_or_default();
        if !self.aovs.is_empty() && precision == Precision::F64 {
            return Err(RequestError::AovsInF64);
        }
        let sampling = match (adaptive, spp) {
            (Some(threshold), spp) => Sampling::Adaptive {
                max_spp: spp.unwrap_or(ADAPTIVE_SPP),
                threshold,
            },
            (None, Some(n)) if n > 1 => Sampling::Stratified(n),
            (None, _) => Sampling::Center,
        };
        Ok(RenderPlan {
            options: RenderOptions {
                threads: threads.map(|n| n as usize),
                sampling,
                precision,
            },
            size,
            aovs: self.aovs.clone(),
            per_light: self.per_light,
        })
    }
}

/// A precision name that is neither `f32` nor `f64`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0:?} is not a precision: use \"f32\" or \"f64\"")]
pub struct UnknownPrecision(pub String);

impl FromStr for Precision {
    type Err = UnknownPrecision;
    fn from_str(s: &str) -> Result<Precision, UnknownPrecision> {
        match s {
            "f32" => Ok(Precision::F32),
            "f64" => Ok(Precision::F64),
            other => Err(UnknownPrecision(other.to_string())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(r: RenderRequest) -> Result<RenderPlan, RequestError> {
        r.check()
    }

    #[test]
    fn defaults_are_the_command_lines() {
        let c = check(RenderRequest::default()).unwrap();
        assert_eq!(c.options, RenderOptions::default());
        assert_eq!(c.size, (None, None));
    }

    #[test]
    fn sampling_follows_the_flags() {
        let spp = |spp, adaptive| {
            check(RenderRequest {
                spp,
                adaptive,
                ..RenderRequest::default()
            })
            .unwrap()
            .options
            .sampling
        };
        assert_eq!(spp(Some(1), None), Sampling::Center);
        assert_eq!(spp(Some(4), None), Sampling::Stratified(4));
        assert_eq!(
            spp(None, Some(0.05)),
            Sampling::Adaptive {
                max_spp: 16,
                threshold: 0.05
            }
        );
        assert_eq!(
            spp(Some(4), Some(0.5)),
            Sampling::Adaptive {
                max_spp: 4,
                threshold: 0.5
            }
        );
        let c = check(RenderRequest {
            precision: Some("f64".parse().unwrap()),
            width: Some(320),
            height: Some(180),
            threads: Some(2),
            ..RenderRequest::default()
        })
        .unwrap();
        assert_eq!(c.options.precision, Precision::F64);
        assert_eq!(
            (c.options.threads, c.size),
            (Some(2), (Some(320), Some(180)))
        );
    }

    #[test]
    fn bad_values_name_the_argument() {
        let bad = |r: RenderRequest| check(r).unwrap_err().to_string();
        let r = RenderRequest::default;
        assert_eq!(
            bad(RenderRequest {
                width: Some(0),
                ..r()
            }),
            "width: 0 is not in 1..=16384"
        );
        assert_eq!(
            bad(RenderRequest {
                height: Some(16385),
                ..r()
            }),
            "height: 16385 is not in 1..=16384"
        );
        assert_eq!(
            bad(RenderRequest {
                spp: Some(-3),
                ..r()
            }),
            "spp: -3 is not in 1..=4096"
        );
        assert_eq!(
            bad(RenderRequest {
                threads: Some(0),
                ..r()
            }),
            "threads: 0 is not in 1..=1024"
        );
        for t in [f64::NAN, f64::INFINITY, -1.0, 1e300] {
            let e = bad(RenderRequest {
                adaptive: Some(t),
                ..r()
            });
            assert!(e.starts_with("adaptive: "), "{e}");
        }
        assert_eq!(
            "f16".parse::<Precision>().unwrap_err().to_string(),
            "\"f16\" is not a precision: use \"f32\" or \"f64\""
        );
        assert_eq!(
            bad(RenderRequest {
                precision: Some(Precision::F64),
                aovs: vec![Aov::Diffuse],
                ..r()
            }),
            "AOV images are computed in f32 only"
        );
    }

    #[test]
    fn thresholds_are_finite_and_not_negative_in_either_width() {
        assert_eq!(threshold_f32(0.0), Ok(0.0));
        assert_eq!(
            threshold_f32(-0.5).unwrap_err().to_string(),
            "-0.5 is not a threshold: use a finite number >= 0"
        );
        assert!(threshold_f32(f32::NAN).is_err());
        assert_eq!(threshold(0.25), Ok(0.25));
        // Finite in f64, not in the f32 the render uses.
        assert!(threshold(1e300).is_err());
    }
}
