//! The debug view: the render with the lighting vectors of sample pixels drawn on top.
//!
//! For each sample pixel the renderer's own shading routine is run and its evaluations
//! drawn with `lumen-debug`: the normal `n` (marked when it was flipped to face the viewer),
//! and per light `ld` (arriving at the point) and `dr` (leaving it), dashed and faded when
//! the light is occluded or cannot reach the point. Lights appear as markers: point lights
//! as circles, spot lights as diamonds with their axis and cone, directional lights as an
//! arrow in the corner.

use glam::Vec3;
pub use lumen_debug::OverlayError;
use lumen_debug::{ArrowStyle, Color, Corner, MarkerShape, Overlay, VectorKind};
use lumen_shading::Light;

use crate::frame::Frame;
use crate::SceneView;
use crate::{trace_observed, RenderStats};

/// The smallest grid spacing of sample pixels: arrows closer than this overlap.
pub const MIN_SPACING: u32 = 4;

/// What the debug view draws.
#[derive(Clone, Debug, PartialEq)]
pub struct OverlayOptions {
    /// Spacing of the grid of sample pixels, in pixels (used when `pixels` is empty; at
    /// least [`MIN_SPACING`]).
    pub spacing: u32,
    /// Sample pixels given by the user; when non-empty, the grid is not used.
    pub pixels: Vec<(u32, u32)>,
    /// Length of each arrow on screen, in pixels.
    pub length: f32,
    /// Which lights (indices into the scene's light list) to draw; `None` for all.
    pub lights: Option<Vec<usize>>,
    /// Draw markers for the lights themselves.
    pub light_markers: bool,
    /// Draw the legend.
    pub legend: bool,
}

impl Default for OverlayOptions {
    fn default() -> Self {
        OverlayOptions {
            spacing: 64,
            pixels: Vec::new(),
            length: 24.0,
            lights: None,
            light_markers: true,
            legend: true,
        }
    }
}

impl OverlayOptions {
    /// The sample pixels: the user's, or a grid centred in the image.
    pub fn samples(&self, width: u32, height: u32) -> Vec<(u32, u32)> {
        if !self.pixels.is_empty() {
            return self
                .pixels
                .iter()
                .copied()
                .filter(|&(i, j)| i < width && j < height)
                .collect();
        }
        let s = self.spacing.max(MIN_SPACING);
        let (ox, oy) = ((width % s) / 2 + s / 2, (height % s) / 2 + s / 2);
        let mut out = Vec::new();
        let mut j = oy;
        while j < height {
            let mut i = ox;
            while i < width {
                out.push((i, j));
                i += s;
            }
            j += s;
        }
        out
    }

    fn wants(&self, light: usize) -> bool {
        self.lights.as_ref().is_none_or(|l| l.contains(&light))
    }
}

/// Draws the debug overlay over `frame` (the beauty image of `view`) and returns RGB bytes.
pub fn draw_overlay(
    view: &SceneView<'_>,
    frame: &Frame,
    options: &OverlayOptions,
) -> Result<Vec<u8>, OverlayError> {
    let mut overlay = Overlay::from_rgb8(frame.width, frame.height, &frame.to_rgb8())?;
    let cam = &view.camera.camera;
    let project = |p: Vec3| cam.project(p);
    let len = options.length;
    for (i, j) in options.samples(frame.width, frame.height) {
        let ray = cam.pixel_ray(i, j);
        let mut evals = Vec::new();
        let trace = trace_observed(view, &ray, &mut RenderStats::default(), |e| evals.push(*e));
        let Some(hit) = trace.hit else { continue };
        let p = hit.point;
        for e in evals.iter().filter(|e| options.wants(e.light)) {
            let Some(s) = e.sample else { continue };
            // Faded and dashed: occluded, or unable to reach this side of the surface.
            let blocked = e.occluded || !e.shadow_ray;
            arriving(
                &mut overlay,
                &project,
                p,
                s.ld,
                len,
                &VectorKind::Light.style(blocked),
            );
            if trace.normal.dot(-s.ld) > 0.0 {
                let style = VectorKind::Reflection.style(blocked);
                overlay.vector(&project, p, e.dr, len, &style);
            }
        }
        let kind = if trace.flipped {
            VectorKind::FlippedNormal
        } else {
            VectorKind::Normal
        };
        overlay.vector(&project, p, trace.normal, len, &kind.style(false));
        if trace.flipped {
            if let Some(at) = project(p) {
                overlay.marker(at, MarkerShape::Diamond, &kind.style(false).with_width(1.5));
            }
        }
    }
    if options.light_markers {
        draw_lights(&mut overlay, view, options);
    }
    if options.legend {
        let mut entries: Vec<(&str, Color)> = VectorKind::legend_entries().to_vec();
        entries.push(("dashed: occluded", Color::GRAY));
        overlay.legend_at(Corner::TopLeft, &entries);
    }
    Ok(overlay.to_rgb8())
}

/// The arrows the debug view draws at one pixel, as screen segments `[from, to]`.
#[derive(Clone, Debug, PartialEq)]
pub struct PixelArrows {
    /// The face-forwarded normal `n`.
    pub n: Option<[(f32, f32); 2]>,
    /// The normal was flipped to face the ray.
    pub flipped: bool,
    /// Per light, in scene order.
    pub lights: Vec<LightArrows>,
}

/// One light's arrows at a pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct LightArrows {
    /// The light's index.
    pub index: usize,
    /// `ld`, arriving at the point (ends at it).
    pub ld: Option<[(f32, f32); 2]>,
    /// `dr`, leaving the point (drawn only where the light reaches the side seen).
    pub dr: Option<[(f32, f32); 2]>,
    /// Occluded, or unable to reach the point (drawn dashed).
    pub occluded: bool,
}

/// The arrows [`draw_overlay`] draws at pixel `(i, j)` with arrows `length` pixels long;
/// `None` where the ray hits nothing.
pub fn pixel_arrows(view: &SceneView<'_>, i: u32, j: u32, length: f32) -> Option<PixelArrows> {
    let cam = &view.camera.camera;
    let project = |p: Vec3| cam.project(p);
    let ray = cam.pixel_ray(i, j);
    let mut evals = Vec::new();
    let trace = trace_observed(view, &ray, &mut RenderStats::default(), |e| evals.push(*e));
    let p = trace.hit?.point;
    let lights = evals
        .iter()
        .map(|e| {
            let ld = e.sample.and_then(|s| {
                let head = project(p)?;
                let (dx, dy) = screen_direction(&project, p, -s.ld)?;
                Some([(head.0 + dx * length, head.1 + dy * length), head])
            });
            let dr = e
                .sample
                .filter(|s| trace.normal.dot(-s.ld) > 0.0)
                .and_then(|_| Overlay::vector_segment(&project, p, e.dr, length));
            LightArrows {
                index: e.light,
                ld,
                dr,
                occluded: e.occluded || !e.shadow_ray,
            }
        })
        .collect();
    Some(PixelArrows {
        n: Overlay::vector_segment(&project, p, trace.normal, length),
        flipped: trace.flipped,
        lights,
    })
}

/// `ld` drawn as an arrow that ends at the point, coming from the light's side.
fn arriving(
    overlay: &mut Overlay,
    project: &dyn Fn(Vec3) -> Option<(f32, f32)>,
    p: Vec3,
    ld: Vec3,
    len: f32,
    style: &ArrowStyle,
) -> bool {
    let Some(head) = project(p) else { return false };
    let Some((dx, dy)) = screen_direction(project, p, -ld) else {
        return false;
    };
    overlay.arrow((head.0 + dx * len, head.1 + dy * len), head, style);
    true
}

/// Unit on-screen direction of a world direction `d` at `p`, if it is not along the view.
fn screen_direction(
    project: &dyn Fn(Vec3) -> Option<(f32, f32)>,
    p: Vec3,
    d: Vec3,
) -> Option<(f32, f32)> {
    let a = project(p)?;
    // A step small against the point's size keeps the far end in front of the camera.
    let step = 1e-3 * p.abs().max_element().max(1.0);
    let b = project(p + d * step)?;
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let l = (dx * dx + dy * dy).sqrt();
    (l > 1e-6 && l.is_finite()).then(|| (dx / l, dy / l))
}

fn draw_lights(overlay: &mut Overlay, view: &SceneView<'_>, options: &OverlayOptions) {
    let cam = &view.camera.camera;
    let project = |p: Vec3| cam.project(p);
    let style = ArrowStyle::new(Color::ORANGE).with_width(2.0);
    let mut corner_y = overlay.height() as f32 - 20.0;
    for (index, light) in view.lights.iter().enumerate() {
        if !options.wants(index) {
            continue;
        }
        let label = format!("L{index}");
        match light {
            Light::Point(l) => {
                if let Some(at) = project(l.position) {
                    overlay.marker(at, MarkerShape::Circle, &style.with_head(14.0));
                    overlay.text((at.0 + 9.0, at.1 - 12.0), &label, Color::ORANGE, 1);
                }
            }
            Light::Spot(l) => {
                if let Some(at) = project(l.position) {
                    overlay.marker(at, MarkerShape::Diamond, &style.with_head(14.0));
                    overlay.text((at.0 + 9.0, at.1 - 12.0), &label, Color::ORANGE, 1);
                    overlay.vector(
                        &project,
                        l.position,
                        l.direction,
                        3.0 * options.length,
                        &style,
                    );
                    draw_cone_edges(
                        overlay,
                        &project,
                        l.position,
                        l.direction,
                        l.cos_cutoff,
                        options.length,
                    );
                }
            }
            Light::Directional(l) => {
                // Directional lights have no position: show the direction they fall in a corner.
                let w = overlay.width() as f32;
                let anchor = (w - 40.0, corner_y);
                if let Some((dx, dy)) =
                    screen_direction(&project, cam.eye() + cam_forward(view), l.direction)
                {
                    let tail = (anchor.0 - dx * 14.0, anchor.1 - dy * 14.0);
                    let head = (anchor.0 + dx * 14.0, anchor.1 + dy * 14.0);
                    overlay.arrow(tail, head, &style);
                } else {
                    overlay.marker(anchor, MarkerShape::Cross, &style);
                }
                overlay.text((w - 22.0, corner_y - 4.0), &label, Color::ORANGE, 1);
                corner_y -= 32.0;
            }
        }
    }
}

/// A point one unit in front of the camera, where directional arrows are projected.
fn cam_forward(view: &SceneView<'_>) -> Vec3 {
    let (_, _, w) = view.camera.camera.basis();
    -w
}

/// Two edges of a spot light's cone, in the plane of its axis and the camera's view of it.
fn draw_cone_edges(
    overlay: &mut Overlay,
    project: &dyn Fn(Vec3) -> Option<(f32, f32)>,
    apex: Vec3,
    axis: Vec3,
    cos_cutoff: f32,
    length: f32,
) {
    let sin = (1.0 - cos_cutoff * cos_cutoff).max(0.0).sqrt();
    let side = axis.any_orthonormal_vector();
    let style = ArrowStyle::new(Color::ORANGE.with_alpha(150))
        .with_width(1.0)
        .with_dashed(true)
        .with_head(0.0);
    for s in [-1.0, 1.0] {
        let edge = cos_cutoff * axis + s * sin * side;
        overlay.vector(project, apex, edge, 4.0 * length, &style);
    }
}
