//! The per-pixel luminance pass: one ray per pixel, the nearest hit, the five terms there.
//!
//! There is one shading routine, [`trace_observed`]. The term images (AOVs), the probe, the
//! debug overlay and the beauty pass's samples all call it; they differ only in what they keep
//! of each pixel (an observer closure sees every light's evaluation), so they cannot drift
//! apart. The beauty pass's centre samples take `tile.rs`, which gives the same values a tile
//! at a time (tested pixel for pixel against this routine).

use std::cell::Cell;

use super::geometry::{Hit, OccluderHint, Ray, ScreenBins};
use super::shading::{
    face_forward, light_terms, reflect, shade, LightSample, LightTerms, Terms,
};
use super::{to_f32, Real, Vec3};
use super::data::SceneView;
use super::tile::centre_tile;
use crate::frame::Frame;
use crate::pass::{
    camera_binning, in_pool, packet_tiles, run_pass, run_pass_rows, run_pass_tiles, CameraBinning,
    Progress, RenderOptions, RenderStats,
};
use crate::sampling::{needs_more_rows, offsets, Sampling};

/// Everything the pass found along one camera ray (the default is a miss on a black background).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PixelTrace {
    /// The nearest hit, if any.
    pub hit: Option<Hit>,
    /// Index of the object hit (into [`crate::RenderGeometry::objects`]).
    pub object: Option<u32>,
    /// The face-forwarded unit normal `n` used for shading (zero on a miss).
    pub normal: Vec3,
    /// Whether the surface's normal was turned to face the ray (its back side is seen).
    pub flipped: bool,
    /// How many lights would contribute here but are occluded.
    pub occluded_lights: u32,
    /// The five luminance terms at the hit (all zero on a miss).
    pub terms: Terms,
    /// The pixel value: the luminance, or the background on a miss.
    pub value: Vec3,
}

/// One light's evaluation at a hit point, as the observer of [`trace_observed`] sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightEval {
    /// Index of the light in [`SceneView::lights`].
    pub light: usize,
    /// `ld`, `d`, `A`, `SP` and the colour; `None` when the light sits exactly at `P`.
    pub sample: Option<LightSample>,
    /// `dr = ld + 2(-ld · n) n`.
    pub dr: Vec3,
    /// `R_D`, `R_S`, `R_T` as if unoccluded.
    pub terms: LightTerms,
    /// Whether a shadow ray was traced (it is not when the light adds nothing here).
    pub shadow_ray: bool,
    /// Whether the light is occluded (only tested when `shadow_ray`).
    pub occluded: bool,
}

impl LightEval {
    /// What this light adds to the luminance: its terms, or zero when occluded.
    pub fn contribution(&self) -> LightTerms {
        if self.occluded || self.sample.is_none() {
            LightTerms::default()
        } else {
            self.terms
        }
    }
}

thread_local! {
    /// Each thread's last blocker of each light (by index), kept from pixel to pixel: the shadow
    /// rays of neighbouring pixels towards one light are mostly blocked by the same primitive,
    /// which is then found without a search. Hints only save time; the answers do not depend on
    /// them.
    static OCCLUDERS: Cell<Vec<OccluderHint>> = const { Cell::new(Vec::new()) };
}

/// Traces one camera ray and computes the luminance where it lands.
pub fn trace(view: &SceneView<'_>, ray: &Ray) -> PixelTrace {
    trace_observed(view, ray, &mut RenderStats::default(), |_| {})
}

/// The one shading routine: nearest hit, then every light in order, then the five terms.
///
/// `observe` is called once per light with its full evaluation (for probes, AOVs and
/// overlays); the beauty pass passes a no-op closure, which the compiler removes.
pub fn trace_observed(
    view: &SceneView<'_>,
    ray: &Ray,
    stats: &mut RenderStats,
    observe: impl FnMut(&LightEval),
) -> PixelTrace {
    let hit = view.geometry.geometry.intersect(ray);
    trace_hit(view, ray, hit, stats, observe)
}

/// [`trace_observed`] from the camera ray's nearest hit, found already.
fn trace_hit(
    view: &SceneView<'_>,
    ray: &Ray,
    hit: Option<Hit>,
    stats: &mut RenderStats,
    mut observe: impl FnMut(&LightEval),
) -> PixelTrace {
    stats.primary_rays += 1;
    let Some(hit) = hit else {
        return PixelTrace {
            value: view.camera.background,
            ..PixelTrace::default()
        };
    };
    let object = view.geometry.object_of(hit.prim);
    let m = &view.materials[object as usize];
    let v = ray.dir;
    let n = face_forward(hit.normal, v);
    let mut occluded_lights = 0;
    let mut hints = OCCLUDERS.take();
    if hints.len() < view.lights.len() {
        hints.resize(view.lights.len(), OccluderHint::default());
    }
    let lit = view.lights.iter().enumerate().filter_map(|(index, light)| {
        let mut eval = LightEval {
            light: index,
            sample: light.sample(hit.point),
            dr: Vec3::ZERO,
            terms: LightTerms::default(),
            shadow_ray: false,
            occluded: false,
        };
        if let Some(sample) = eval.sample {
            eval.dr = reflect(sample.ld, n);
            eval.terms = light_terms(m, n, v, &sample);
            // A light that adds nothing here needs no shadow ray.
            if eval.terms.is_zero() {
                stats.shadow_rays_skipped += 1;
            } else {
                stats.shadow_rays += 1;
                eval.shadow_ray = true;
                let geometry = &view.geometry.geometry;
                let (dir, hint) = (-sample.ld, &mut hints[index]);
                eval.occluded = geometry.occluded_hinted(&hit, dir, sample.distance, hint);
                occluded_lights += eval.occluded as u32;
            }
        }
        observe(&eval);
        (eval.shadow_ray && !eval.occluded).then_some(eval.terms)
    });
    let terms = shade(m, view.camera.ambient, lit);
    OCCLUDERS.set(hints);
    PixelTrace {
        hit: Some(hit),
        object: Some(object),
        normal: n,
        flipped: n != hit.normal,
        occluded_lights,
        terms,
        value: terms.total(),
    }
}

/// The value of pixel column `i`, row `j`.
pub fn shade_pixel(view: &SceneView<'_>, i: u32, j: u32) -> Vec3 {
    trace(view, &view.camera.camera.pixel_ray(i, j)).value
}

/// The centre samples of the listed image rows, tile by tile as packets when
/// [`packet_tiles`] is on (pixel by pixel otherwise): the same values either way.
fn centre_rows(
    view: &SceneView<'_>,
    bins: Option<&ScreenBins>,
    options: &RenderOptions,
    rows: &[u32],
    progress: Option<&Progress>,
) -> (Vec<glam::Vec3>, RenderStats) {
    let cam = &view.camera.camera;
    if packet_tiles() {
        run_pass_tiles(cam.width(), rows, options, progress, |tile, stats, out| {
            centre_tile(view, bins, tile, stats, out)
        })
    } else {
        run_pass_rows(cam.width(), rows, options, progress, |i, j, stats| {
            let (x, y) = (i as Real + 0.5, j as Real + 0.5);
            let (ray, hit) = view.camera_hit(bins, x, y);
            to_f32(trace_hit(view, &ray, hit, stats, |_| {}).value)
        })
    }
}

/// The screen bins of the camera rays through `rows`, when binning pays ([`CameraBinning`]).
///
/// Measured (`docs/performance-notes.md`): binning is faster where spheres and ellipsoids
/// make most of the scene (their tree tests are one primitive at a time, their footprints
/// compact), slower on triangle meshes (the tree tests a leaf's four triangles at once, and
/// a mesh's footprints overlap, so a pixel tests several candidates), hence the rule.
fn camera_bins(view: &SceneView<'_>, options: &RenderOptions, rows: &[u32]) -> Option<ScreenBins> {
    let geometry = &view.geometry.geometry;
    let cam = &view.camera.camera;
    let wanted = match camera_binning() {
        CameraBinning::Always => true,
        CameraBinning::Never => false,
        CameraBinning::Auto => 2 * geometry.triangle_count() < geometry.prim_count(),
    };
    wanted.then(|| in_pool(options, || ScreenBins::build(geometry, cam, rows)))
}

/// Runs `per_pixel(i, j, stats)` for every pixel of the view's camera (column `i`, row `j`),
/// in parallel, and collects the results row by row from the top; see [`run_pass`].
pub fn render_pass<T, F>(
    view: &SceneView<'_>,
    options: &RenderOptions,
    progress: Option<&Progress>,
    per_pixel: F,
) -> (Vec<T>, RenderStats)
where
    T: Send + Default,
    F: Fn(u32, u32, &mut RenderStats) -> T + Sync,
{
    let cam = &view.camera.camera;
    run_pass(cam.width(), cam.height(), options, progress, per_pixel)
}

/// Renders the beauty image: the luminance of every pixel, sampled as `options.sampling` says.
///
/// A whole frame is the row range `0..height` of [`render_rows`]: one sampling path for
/// frames and shards alike.
pub fn render_frame(
    view: &SceneView<'_>,
    options: &RenderOptions,
    progress: Option<&Progress>,
) -> (Frame, RenderStats) {
    let cam = &view.camera.camera;
    let (width, height) = (cam.width(), cam.height());
    let all: Vec<u32> = (0..height).collect();
    let (pixels, stats) = render_rows(view, options, &all, progress);
    let frame = Frame {
        width,
        height,
        pixels,
    };
    (frame, stats)
}

/// The beauty image's pixels of the listed rows only (each `< height`), one row after another
/// in the list's order: the same values, bit for bit, as [`render_frame`] gives those rows.
///
/// Every pixel is a function of its own rays; adaptive sampling also looks at the centre
/// values of the 4-neighbours, so it first traces the rows with a one-row halo above and below.
pub fn render_rows(
    view: &SceneView<'_>,
    options: &RenderOptions,
    rows: &[u32],
    progress: Option<&Progress>,
) -> (Vec<glam::Vec3>, RenderStats) {
    match options.sampling {
        Sampling::Center | Sampling::Stratified(0 | 1) => {
            let bins = camera_bins(view, options, rows);
            centre_rows(view, bins.as_ref(), options, rows, progress)
        }
        Sampling::Stratified(n) => {
            let width = view.camera.camera.width();
            let bins = camera_bins(view, options, rows);
            let per_pixel = stratified(view, bins.as_ref(), n);
            run_pass_rows(width, rows, options, progress, per_pixel)
        }
        Sampling::Adaptive { max_spp, threshold } => {
            adaptive_rows(view, options, rows, progress, (max_spp, threshold))
        }
    }
}

/// The value of a pixel as the mean of `n` stratified rays (see [`offsets`]).
fn stratified<'a>(
    view: &'a SceneView<'_>,
    bins: Option<&'a ScreenBins>,
    n: u32,
) -> impl Fn(u32, u32, &mut RenderStats) -> glam::Vec3 + Sync + 'a {
    let cells = offsets(n);
    let scale = 1.0 / cells.len() as Real;
    move |i, j, stats| {
        let mut sum = Vec3::ZERO;
        for &(dx, dy) in &cells {
            let (x, y) = (i as Real + dx as Real, j as Real + dy as Real);
            let (ray, hit) = view.camera_hit(bins, x, y);
            sum += trace_hit(view, &ray, hit, stats, |_| {}).value;
        }
        to_f32(sum * scale)
    }
}

/// Adaptive sampling of the listed rows: the centre image of the rows and their neighbours
/// (the halo), then `max_spp` stratified rays where [`needs_more_rows`] marks a pixel.
fn adaptive_rows(
    view: &SceneView<'_>,
    options: &RenderOptions,
    rows: &[u32],
    progress: Option<&Progress>,
    (max_spp, threshold): (u32, f32),
) -> (Vec<glam::Vec3>, RenderStats) {
    let cam = &view.camera.camera;
    let (width, height) = (cam.width(), cam.height());
    let last = height.saturating_sub(1);
    let mut halo: Vec<u32> = rows
        .iter()
        .flat_map(|&j| [j.saturating_sub(1), j, (j + 1).min(last)])
        .collect();
    halo.sort_unstable();
    halo.dedup();
    // The halo's rows count for no progress (only the rows asked for do), but a cancel
    // stops them too.
    let quiet = progress.map(|p| Progress {
        rows_done: Default::default(),
        cancel: p.cancel.clone(),
    });
    // One set of bins for the halo's centre rays and the refined pixels' rays.
    let bins = camera_bins(view, options, &halo);
    let (first, stats) = centre_rows(view, bins.as_ref(), options, &halo, quiet.as_ref());
    let marks = needs_more_rows(&first, width, &halo, threshold);
    // Where each image row sits in the halo (every listed row and its neighbours are there).
    let mut at = vec![u32::MAX; height as usize];
    for (r, &j) in halo.iter().enumerate() {
        at[j as usize] = r as u32;
    }
    let w = width as usize;
    let refine = stratified(view, bins.as_ref(), max_spp);
    let (refined, more) = run_pass_rows(width, rows, options, progress, |i, j, s| {
        let k = at[j as usize] as usize * w + i as usize;
        if marks[k] {
            refine(i, j, s)
        } else {
            first[k]
        }
    });
    (refined, stats.add(more))
}
