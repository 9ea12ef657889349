//! Term images (AOVs): each luminance term, the normal, depth, shadows and object ids as
//! images of their own, from the same shading routine as the beauty image.

use std::fmt;
use std::str::FromStr;

use glam::Vec3;
use lumen_shading::LightTerms;

use crate::frame::Frame;
use crate::SceneView;
use crate::{render_pass, trace_observed, PixelTrace, RenderOptions};

/// One kind of term image.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Aov {
    /// `me`.
    Emission,
    /// `a · ma`.
    Ambient,
    /// `(1 - k_trans) · Σ R_D`.
    Diffuse,
    /// `Σ R_S`.
    Specular,
    /// `Σ R_T`.
    Transmission,
    /// The face-forwarded normal `n` (values in -1..1; previewed as `0.5 n + 0.5`).
    Normal,
    /// Distance `t` along the camera ray (0 on a miss; previewed scaled to the farthest hit).
    Depth,
    /// Share of the lights that would light the point but are occluded (0..1).
    Shadow,
    /// Object index + 1 (0 on a miss; previewed in false colour).
    Object,
    /// Pixels above 1 in some channel (clipped in PNG) in red, non-finite ones in magenta,
    /// the rest as a dimmed beauty image.
    Clip,
}

impl Aov {
    /// Every AOV, in the order `--aov` lists them.
    pub const ALL: [Aov; 10] = [
        Aov::Emission,
        Aov::Ambient,
        Aov::Diffuse,
        Aov::Specular,
        Aov::Transmission,
        Aov::Normal,
        Aov::Depth,
        Aov::Shadow,
        Aov::Object,
        Aov::Clip,
    ];

    /// The name used on the command line and in file names.
    pub fn name(self) -> &'static str {
        match self {
            Aov::Emission => "emission",
            Aov::Ambient => "ambient",
            Aov::Diffuse => "diffuse",
            Aov::Specular => "specular",
            Aov::Transmission => "transmission",
            Aov::Normal => "normal",
            Aov::Depth => "depth",
            Aov::Shadow => "shadow",
            Aov::Object => "object",
            Aov::Clip => "clip",
        }
    }

    /// Whether the AOV is one of the per-light terms (diffuse, specular, transmission).
    pub fn is_light_term(self) -> bool {
        matches!(self, Aov::Diffuse | Aov::Specular | Aov::Transmission)
    }
}

impl fmt::Display for Aov {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// An AOV name that lumen does not know.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown AOV {0:?} (known: emission, ambient, diffuse, specular, transmission, normal, depth, shadow, object, clip)")]
pub struct UnknownAov(pub String);

impl FromStr for Aov {
    type Err = UnknownAov;
    fn from_str(s: &str) -> Result<Aov, UnknownAov> {
        Aov::ALL
            .into_iter()
            .find(|a| a.name() == s.trim())
            .ok_or_else(|| UnknownAov(s.to_string()))
    }
}

/// The traces of every pixel, from which any AOV image is taken.
#[derive(Clone, Debug)]
pub struct AovSet {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The renderer's trace of each pixel, row-major from the top.
    pub traces: Vec<PixelTrace>,
    /// Per pixel and light: that light's contribution (zero when occluded), with the
    /// diffuse part already scaled by `1 - k_trans`, so per-light images sum to the totals.
    pub per_light: Option<Vec<Vec<LightTerms>>>,
    /// Number of lights of the scene.
    pub light_count: usize,
}

/// Renders the traces behind every AOV; with `per_light`, also each light's terms.
pub fn render_aovs(view: &SceneView<'_>, options: &RenderOptions, per_light: bool) -> AovSet {
    let cam = &view.camera.camera;
    let (traces, per): (Vec<PixelTrace>, Vec<Vec<LightTerms>>) =
        render_pass(view, options, None, |i, j, stats| {
            let mut lights = Vec::new();
            let trace = trace_observed(view, &cam.pixel_ray(i, j), stats, |e| {
                if per_light {
                    lights.push(e.contribution());
                }
            });
            if let Some(o) = trace.object {
                let k = view.materials[o as usize].k_trans;
                for l in &mut lights {
                    l.diffuse *= 1.0 - k;
                }
            }
            (trace, lights)
        })
        .0
        .into_iter()
        .unzip();
    AovSet {
        width: cam.width(),
        height: cam.height(),
        traces,
        per_light: per_light.then_some(per),
        light_count: view.lights.len(),
    }
}

fn term(t: &PixelTrace, aov: Aov) -> Vec3 {
    match aov {
        Aov::Emission => t.terms.emission,
        Aov::Ambient => t.terms.ambient,
        Aov::Diffuse => t.terms.diffuse,
        Aov::Specular => t.terms.specular,
        Aov::Transmission => t.terms.transmission,
        _ => Vec3::ZERO,
    }
}

impl AovSet {
    fn frame(&self, f: impl Fn(&PixelTrace) -> Vec3) -> Frame {
        Frame {
            width: self.width,
            height: self.height,
            pixels: self.traces.iter().map(f).collect(),
        }
    }

    /// The AOV's values (for EXR): terms in luminance units, normal, depth, shadow share,
    /// object index + 1, or for `Clip` the beauty values themselves.
    pub fn values(&self, aov: Aov) -> Frame {
        let lights = self.light_count.max(1) as f32;
        self.frame(|t| match aov {
            Aov::Normal => t.normal,
            Aov::Depth => Vec3::splat(t.hit.map_or(0.0, |h| h.t)),
            Aov::Shadow => Vec3::splat(t.occluded_lights as f32 / lights),
            Aov::Object => Vec3::splat(t.object.map_or(0.0, |o| o as f32 + 1.0)),
            Aov::Clip => t.value,
            _ => term(t, aov),
        })
    }

    /// One light's share of a per-light term (`Diffuse`, `Specular` or `Transmission`), if
    /// the set was rendered with `per_light`.
    pub fn light_values(&self, aov: Aov, light: usize) -> Option<Frame> {
        let per = self.per_light.as_ref()?;
        if !aov.is_light_term() || light >= self.light_count {
            return None;
        }
        Some(Frame {
            width: self.width,
            height: self.height,
            pixels: per
                .iter()
                .map(|l| match (aov, l.get(light)) {
                    (Aov::Diffuse, Some(t)) => t.diffuse,
                    (Aov::Specular, Some(t)) => t.specular,
                    (Aov::Transmission, Some(t)) => t.transmission,
                    _ => Vec3::ZERO,
                })
                .collect(),
        })
    }

    /// A frame to look at (for PNG): terms as they are, normals mapped to `0.5 n + 0.5`,
    /// depth scaled to the farthest hit, objects in false colour, clipping marked.
    pub fn preview(&self, aov: Aov) -> Frame {
        match aov {
            Aov::Normal => self.frame(|t| {
                if t.hit.is_some() {
                    0.5 * t.normal + Vec3::splat(0.5)
                } else {
                    Vec3::ZERO
                }
            }),
            Aov::Depth => {
                let far = self
                    .traces
                    .iter()
                    .filter_map(|t| t.hit.map(|h| h.t))
                    .fold(0.0f32, f32::max);
                let far = if far > 0.0 { far } else { 1.0 };
                // Near is bright, far is dark; a miss is black.
                self.frame(|t| Vec3::splat(t.hit.map_or(0.0, |h| 1.0 - 0.9 * h.t / far)))
            }
            Aov::Object => self.frame(|t| t.object.map_or(Vec3::ZERO, false_colour)),
            Aov::Clip => self.frame(|t| {
                let v = t.value;
                if !v.is_finite() {
                    Vec3::new(1.0, 0.0, 1.0)
                } else if v.max_element() > 1.0 {
                    Vec3::new(1.0, 0.0, 0.0)
                } else {
                    0.5 * v
                }
            }),
            _ => self.values(aov),
        }
    }
}

/// A bright, well-separated colour for an object index (golden-ratio hue steps).
pub fn false_colour(index: u32) -> Vec3 {
    let hue = (index as f32 * 0.618_034).fract() * 6.0;
    let x = 1.0 - (hue % 2.0 - 1.0).abs();
    let (r, g, b) = match hue as u32 {
        0 => (1.0, x, 0.0),
        1 => (x, 1.0, 0.0),
        2 => (0.0, 1.0, x),
        3 => (0.0, x, 1.0),
        4 => (x, 0.0, 1.0),
        _ => (1.0, 0.0, x),
    };
    Vec3::new(0.2 + 0.8 * r, 0.2 + 0.8 * g, 0.2 + 0.8 * b)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace(value: Vec3) -> PixelTrace {
        PixelTrace {
            value,
            ..PixelTrace::default()
        }
    }

    #[test]
    fn clip_marks_non_finite_magenta_and_above_one_red() {
        let set = AovSet {
            width: 4,
            height: 1,
            traces: [
                Vec3::new(0.2, 0.4, 0.6),
                Vec3::new(0.2, 1.5, 0.6),
                Vec3::new(f32::NAN, 0.0, 0.0),
                Vec3::new(0.0, f32::INFINITY, 0.0),
            ]
            .map(trace)
            .to_vec(),
            per_light: None,
            light_count: 0,
        };
        let clip = set.preview(Aov::Clip).pixels;
        assert_eq!(clip[0], Vec3::new(0.1, 0.2, 0.3));
        assert_eq!(clip[1], Vec3::new(1.0, 0.0, 0.0));
        assert_eq!(clip[2], Vec3::new(1.0, 0.0, 1.0));
        assert_eq!(clip[3], Vec3::new(1.0, 0.0, 1.0));
    }

    #[test]
    fn names_round_trip() {
        for aov in Aov::ALL {
            assert_eq!(aov.name().parse::<Aov>(), Ok(aov));
        }
        assert!("glow".parse::<Aov>().is_err());
    }
}
