//! A render call's keyword arguments, checked as the command line checks its flags, and turned
//! into the same [`RenderOptions`] `lumen render` makes of them.

use lumen_render::sampling::Sampling;
use lumen_render::{Precision, RenderOptions};

/// Largest image side, as the scene format and `--width` allow.
pub const MAX_SIDE: u32 = lumen_scene::MAX_IMAGE_SIZE;
/// Most rays per pixel, as `--spp` allows.
pub const MAX_SPP: u32 = 4096;
/// Most threads, as `--threads` allows.
pub const MAX_THREADS: u32 = 1024;

/// What a render call asks for; `None` is the command line's default.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Request {
    /// `--spp`.
    pub spp: Option<i64>,
    /// `--adaptive`.
    pub adaptive: Option<f64>,
    /// `--precision`: `"f32"` or `"f64"`.
    pub precision: Option<String>,
    /// `--width`.
    pub width: Option<i64>,
    /// `--height`.
    pub height: Option<i64>,
    /// `--threads`.
    pub threads: Option<i64>,
}

/// A checked [`Request`]: the pass options (threads left to the caller's pool, see
/// [`crate::pool`]), the thread count, and the size overrides.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Checked {
    /// Sampling and precision; `threads` is `None`, since the pass runs on the pool it is in.
    pub options: RenderOptions,
    /// The pool's thread count (`None`: all cores).
    pub threads: Option<usize>,
    /// Width and height overrides.
    pub size: (Option<u32>, Option<u32>),
}

/// Why a request was refused: the argument and what is wrong, as the command line says it.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{argument}: {problem}")]
pub struct RequestError {
    /// The keyword argument.
    pub argument: &'static str,
    /// What is wrong with its value.
    pub problem: String,
}

fn refuse(argument: &'static str, problem: String) -> RequestError {
    RequestError { argument, problem }
}

/// `value` within `1..=max`, for the argument `name`.
fn whole(name: &'static str, value: Option<i64>, max: u32) -> Result<Option<u32>, RequestError> {
    match value {
        None => Ok(None),
        Some(v) if (1..=i64::from(max)).contains(&v) => Ok(Some(v as u32)),
        Some(v) => Err(refuse(name, format!("{v} is not in 1..={max}"))),
    }
}

impl Request {
    /// Checks every argument; the options are those `lumen render` makes of the same flags.
    pub fn check(&self) -> Result<Checked, RequestError> {
        let spp = whole("spp", self.spp, MAX_SPP)?;
        let threads = whole("threads", self.threads, MAX_THREADS)?;
        let size = (
            whole("width", self.width, MAX_SIDE)?,
            whole("height", self.height, MAX_SIDE)?,
        );
        let adaptive = match self.adaptive {
            Some(t) if t.is_finite() && t >= 0.0 && (t as f32).is_finite() => Some(t as f32),
            Some(t) => {
                let problem = format!("{t} is not a threshold: use a finite number >= 0");
                return Err(refuse("adaptive", problem));
            }
            None => None,
        };
        let precision = match self.precision.as_deref() {
            None | Some("f32") => Precision::F32,
            Some("f64") => Precision::F64,
            Some(other) => {
                let problem = format!("{other:?} is not a precision: use \"f32\" or \"f64\"");
                return Err(refuse("precision", problem));
            }
        };
        // As the command line: --adaptive takes --spp as its most (16 by default); --spp alone
        // above 1 is stratified; otherwise the pixel centre.
        let sampling = match (adaptive, spp) {
            (Some(threshold), spp) => Sampling::Adaptive {
                max_spp: spp.unwrap_or(16),
                threshold,
            },
            (None, Some(n)) if n > 1 => Sampling::Stratified(n),
            (None, _) => Sampling::Center,
        };
        Ok(Checked {
            options: RenderOptions {
                threads: None,
                sampling,
                precision,
            },
            threads: threads.map(|n| n as usize),
            size,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(r: Request) -> Result<Checked, String> {
        r.check().map_err(|e| e.to_string())
    }

    #[test]
    fn defaults_are_the_command_lines() {
        let c = check(Request::default()).unwrap();
        assert_eq!(c.options, RenderOptions::default());
        assert_eq!((c.threads, c.size), (None, (None, None)));
    }

    #[test]
    fn sampling_follows_the_flags() {
        let spp = |spp, adaptive| {
            check(Request {
                spp,
                adaptive,
                ..Request::default()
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
        let c = check(Request {
            precision: Some("f64".into()),
            width: Some(320),
            height: Some(180),
            threads: Some(2),
            ..Request::default()
        })
        .unwrap();
        assert_eq!(c.options.precision, Precision::F64);
        assert_eq!((c.threads, c.size), (Some(2), (Some(320), Some(180))));
    }

    #[test]
    fn bad_values_name_the_argument() {
        let bad = |r: Request| check(r).unwrap_err();
        let r = Request::default;
        assert_eq!(
            bad(Request {
                width: Some(0),
                ..r()
            }),
            "width: 0 is not in 1..=16384"
        );
        assert_eq!(
            bad(Request {
                height: Some(16385),
                ..r()
            }),
            "height: 16385 is not in 1..=16384"
        );
        assert_eq!(
            bad(Request {
                spp: Some(-3),
                ..r()
            }),
            "spp: -3 is not in 1..=4096"
        );
        assert_eq!(
            bad(Request {
                threads: Some(0),
                ..r()
            }),
            "threads: 0 is not in 1..=1024"
        );
        for t in [f64::NAN, f64::INFINITY, -1.0, 1e300] {
            let e = bad(Request {
                adaptive: Some(t),
                ..r()
            });
            assert!(e.starts_with("adaptive: "), "{e}");
        }
        assert_eq!(
            bad(Request {
                precision: Some("f16".into()),
                ..r()
            }),
            "precision: \"f16\" is not a precision: use \"f32\" or \"f64\""
        );
    }
}
