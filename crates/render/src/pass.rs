//! The parts of the pass that do not depend on the float type: options, ray counts, and the
//! parallel loop over the pixels.

use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;

use crate::sampling::Sampling;

/// How to run the pass.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RenderOptions {
    /// Worker threads; `None` uses rayon's global pool (all cores).
    pub threads: Option<usize>,
    /// Camera rays per pixel (antialiasing) for the beauty image.
    pub sampling: Sampling,
    /// The float type the beauty image is computed in.
    pub precision: Precision,
}

/// The float type of the render: f32 (the fast path) or f64 (the reference).
///
/// Both run the same source (`single` and `double` instantiations of the geometry, shading
/// and pass); only the beauty image has an f64 path (probes, AOVs and overlays are f32).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Precision {
    /// Single precision: the default.
    #[default]
    F32,
    /// Double precision, for reference images.
    F64,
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

/// Runs `per_pixel(i, j, stats)` for every pixel of a `width × height` image (column `i`, row `j`), in parallel, and
/// collects the results row by row from the top.
///
/// Rows are independent work items, so the result is the same bit for bit whatever the
/// number of threads. `rows_done` is incremented after each row, for progress display.
pub fn run_pass<T, F>(
    width: u32,
    height: u32,
    options: &RenderOptions,
    rows_done: Option<&AtomicU64>,
    per_pixel: F,
) -> (Vec<T>, RenderStats)
where
    T: Send,
    F: Fn(u32, u32, &mut RenderStats) -> T + Sync,
{
    let pass = || {
        let rows: Vec<(Vec<T>, RenderStats)> = (0..height)
            .into_par_iter()
            .map(|j| {
                let mut stats = RenderStats::default();
                let row = (0..width).map(|i| per_pixel(i, j, &mut stats)).collect();
                if let Some(done) = rows_done {
                    done.fetch_add(1, Ordering::Relaxed);
                }
                (row, stats)
            })
            .collect();
        let mut pixels = Vec::with_capacity(width as usize * height as usize);
        let mut stats = RenderStats::default();
        for (row, s) in rows {
            pixels.extend(row);
            stats = stats.add(s);
        }
        (pixels, stats)
    };
    match options.threads {
        Some(n) => match rayon::ThreadPoolBuilder::new().num_threads(n).build() {
            Ok(pool) => pool.install(pass),
            // A pool that cannot be made (no threads left) still renders, on the global pool.
            Err(_) => pass(),
        },
        None => pass(),
    }
}
