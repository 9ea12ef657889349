//! The per-pixel luminance pass: one ray per pixel, the nearest hit, the five terms there.

use std::sync::atomic::{AtomicU64, Ordering};

use glam::Vec3;
use lumen_geometry::{Hit, Ray};
use lumen_shading::{face_forward, light_terms, shade, Terms};
use rayon::prelude::*;

use crate::data::SceneView;
use crate::frame::Frame;

/// How to run the pass.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RenderOptions {
    /// Worker threads; `None` uses rayon's global pool (all cores).
    pub threads: Option<usize>,
}

/// Ray counts of one pass.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RenderStats {
    /// Camera rays traced.
    pub primary_rays: u64,
    /// Shadow rays traced.
    pub shadow_rays: u64,
    /// Shadow rays not traced because the light could not contribute there.
    pub shadow_rays_skipped: u64,
}

impl RenderStats {
    fn add(self, o: RenderStats) -> RenderStats {
        RenderStats {
            primary_rays: self.primary_rays + o.primary_rays,
            shadow_rays: self.shadow_rays + o.shadow_rays,
            shadow_rays_skipped: self.shadow_rays_skipped + o.shadow_rays_skipped,
        }
    }
}

/// Everything the pass found along one camera ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PixelTrace {
    /// The nearest hit, if any.
    pub hit: Option<Hit>,
    /// Index of the object hit (into [`crate::RenderGeometry::objects`]).
    pub object: Option<u32>,
    /// The five luminance terms at the hit (all zero on a miss).
    pub terms: Terms,
    /// The pixel value: the luminance, or the background on a miss.
    pub value: Vec3,
}

/// Traces one camera ray and computes the luminance where it lands.
pub fn trace(view: &SceneView<'_>, ray: &Ray) -> PixelTrace {
    trace_counted(view, ray, &mut RenderStats::default())
}

fn trace_counted(view: &SceneView<'_>, ray: &Ray, stats: &mut RenderStats) -> PixelTrace {
    stats.primary_rays += 1;
    let Some(hit) = view.geometry.geometry.intersect(ray) else {
        return PixelTrace {
            hit: None,
            object: None,
            terms: Terms::default(),
            value: view.camera.background,
        };
    };
    let object = view.geometry.object_of(hit.prim);
    let m = &view.materials[object as usize];
    let v = ray.dir;
    let n = face_forward(hit.normal, v);
    let lit = view.lights.iter().filter_map(|light| {
        let sample = light.sample(hit.point)?;
        let t = light_terms(m, n, v, &sample);
        // A light that adds nothing here needs no shadow ray.
        if t.is_zero() {
            stats.shadow_rays_skipped += 1;
            return None;
        }
        stats.shadow_rays += 1;
        let blocked = view
            .geometry
            .geometry
            .occluded(&hit, -sample.ld, sample.distance);
        (!blocked).then_some(t)
    });
    let terms = shade(m, view.camera.ambient, lit);
    PixelTrace {
        hit: Some(hit),
        object: Some(object),
        terms,
        value: terms.total(),
    }
}

/// The value of pixel column `i`, row `j`.
pub fn shade_pixel(view: &SceneView<'_>, i: u32, j: u32) -> Vec3 {
    trace(view, &view.camera.camera.pixel_ray(i, j)).value
}

/// Renders the whole image.
///
/// Rows are independent work items, so the image is the same bit for bit whatever the
/// number of threads. `rows_done` is incremented after each row, for progress display.
pub fn render_frame(
    view: &SceneView<'_>,
    options: &RenderOptions,
    rows_done: Option<&AtomicU64>,
) -> (Frame, RenderStats) {
    let cam = &view.camera.camera;
    let (width, height) = (cam.width(), cam.height());
    let mut frame = Frame::filled(width, height, Vec3::ZERO);
    let pass = |frame: &mut Frame| {
        frame
            .pixels
            .par_chunks_mut(width as usize)
            .enumerate()
            .map(|(j, row)| {
                let mut stats = RenderStats::default();
                for (i, px) in row.iter_mut().enumerate() {
                    let ray = cam.pixel_ray(i as u32, j as u32);
                    *px = trace_counted(view, &ray, &mut stats).value;
                }
                if let Some(done) = rows_done {
                    done.fetch_add(1, Ordering::Relaxed);
                }
                stats
            })
            .reduce(RenderStats::default, RenderStats::add)
    };
    let stats = match options.threads {
        Some(n) => match rayon::ThreadPoolBuilder::new().num_threads(n).build() {
            Ok(pool) => pool.install(|| pass(&mut frame)),
            // A pool that cannot be made (no threads left) still renders, on the global pool.
            Err(_) => pass(&mut frame),
        },
        None => pass(&mut frame),
    };
    (frame, stats)
}
