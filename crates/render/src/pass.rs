//! The parts of the pass that do not depend on the float type: options, ray counts, and the
//! parallel loop over the pixels.

use std::sync::atomic::{AtomicBool, AtomicU64, AtomicU8, Ordering};
use std::sync::Arc;

use bevy_ecs::prelude::Resource;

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
    /// The counts of two passes together.
    pub(crate) fn add(self, o: RenderStats) -> RenderStats {
        RenderStats {
            primary_rays: self.primary_rays + o.primary_rays,
            shadow_rays: self.shadow_rays + o.shadow_rays,
            shadow_rays_skipped: self.shadow_rays_skipped + o.shadow_rays_skipped,
        }
    }
}

/// Rows finished by the current render, for progress bars on another thread, and a flag that
/// abandons it: a caller whose input changed mid-render (a newer scene) need not wait for it.
#[derive(Resource, Clone, Debug, Default)]
pub struct Progress {
    /// Rows done so far.
    pub rows_done: Arc<AtomicU64>,
    /// Set by another thread to abandon the render: tiles not yet started are skipped and the
    /// render system keeps no frame (the next run renders again).
    pub cancel: Arc<AtomicBool>,
}

impl Progress {
    /// Whether the render was asked to stop.
    pub fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
}

/// Whether the beauty pass traces its centre samples tile by tile as packets (see
/// [`set_packet_tiles`]).
static PACKET_TILES: AtomicBool = AtomicBool::new(true);

/// Turns the packet tracing of the beauty pass's centre samples on (the default) or off, for
/// comparisons: the image is the same bit for bit either way, only the time differs.
pub fn set_packet_tiles(on: bool) {
    PACKET_TILES.store(on, Ordering::Relaxed);
}

/// Whether the beauty pass traces tiles as packets.
pub(crate) fn packet_tiles() -> bool {
    PACKET_TILES.load(Ordering::Relaxed)
}

/// Rows of one parallel work item (a band): 135 bands for 1080p keep two threads balanced.
const BAND_ROWS: usize = 8;
/// Width of the tiles a band is traced in (8x8 pixels).
const TILE_WIDTH: usize = 8;

/// Runs `per_pixel(i, j, stats)` for every pixel of a `width × height` image (column `i`, row `j`), in parallel, and
/// returns the results row-major from the top.
///
/// Bands of rows are independent work items and every pixel is computed from its own ray
/// only, so the result is the same bit for bit whatever the number of threads.
/// `progress.rows_done` is incremented by each band's rows when it is done, for progress
/// display; once `progress.cancel` is set, the tiles not yet started are left at
/// `T::default()` (the result is then to be thrown away).
pub fn run_pass<T, F>(
    width: u32,
    height: u32,
    options: &RenderOptions,
    progress: Option<&Progress>,
    per_pixel: F,
) -> (Vec<T>, RenderStats)
where
    T: Send + Default,
    F: Fn(u32, u32, &mut RenderStats) -> T + Sync,
{
    run_over(
        width,
        height as usize,
        |r| r as u32,
        options,
        progress,
        per_pixel,
    )
}

/// [`run_pass`] over the listed rows only, in the list's order: the results are those rows'
/// pixels one row after another (`width · rows.len()` values), each the same bit for bit as
/// [`run_pass`] computes it for the whole image.
pub fn run_pass_rows<T, F>(
    width: u32,
    rows: &[u32],
    options: &RenderOptions,
    progress: Option<&Progress>,
    per_pixel: F,
) -> (Vec<T>, RenderStats)
where
    T: Send + Default,
    F: Fn(u32, u32, &mut RenderStats) -> T + Sync,
{
    run_over(width, rows.len(), |r| rows[r], options, progress, per_pixel)
}

/// A tile of a band: columns `x0..x1` of the image rows `rows[..n_rows]`, which the tile
/// closure of [`run_pass_tiles`] fills row by row (`(x1 - x0) · n_rows` values).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tile {
    /// First column.
    pub x0: u32,
    /// One past the last column.
    pub x1: u32,
    /// The image rows of the tile, top first.
    pub rows: [u32; BAND_ROWS],
    /// How many of `rows` the tile has.
    pub n_rows: usize,
}

/// Most pixels of a [`Tile`].
pub(crate) const TILE_PIXELS: usize = BAND_ROWS * TILE_WIDTH;

/// The parallel loop: `count` rows of `width` pixels, the `r`-th being image row `row_of(r)`.
fn run_over<T, F, R>(
    width: u32,
    count: usize,
    row_of: R,
    options: &RenderOptions,
    progress: Option<&Progress>,
    per_pixel: F,
) -> (Vec<T>, RenderStats)
where
    T: Send + Default,
    F: Fn(u32, u32, &mut RenderStats) -> T + Sync,
    R: Fn(usize) -> u32 + Sync,
{
    let w = width as usize;
    run_bands(w, count, options, progress, |r0, band, stats| {
        let rows = band.len() / w;
        for_tiles(w, progress, |x0, _| {
            for r in 0..rows {
                let j = row_of(r0 + r);
                let row = &mut band[r * w..(r + 1) * w];
                for (i, px) in row.iter_mut().enumerate().skip(x0).take(TILE_WIDTH) {
                    *px = per_pixel(i as u32, j, stats);
                }
            }
        })
    })
}

/// [`run_pass`] with a closure per tile of up to 8x8 pixels instead of per pixel: the tiles
/// are those [`run_pass`] visits, in the same order, and `per_tile(tile, stats, values)`
/// writes the tile's values row by row into `values`.
pub(crate) fn run_pass_tiles<T, F>(
    width: u32,
    rows: &[u32],
    options: &RenderOptions,
    progress: Option<&Progress>,
    per_tile: F,
) -> (Vec<T>, RenderStats)
where
    T: Send + Default,
    F: Fn(&Tile, &mut RenderStats, &mut [T]) + Sync,
{
    let w = width as usize;
    run_bands(w, rows.len(), options, progress, |r0, band, stats| {
        let n_rows = band.len() / w;
        let mut tile = Tile {
            x0: 0,
            x1: 0,
            rows: [0; BAND_ROWS],
            n_rows,
        };
        for (r, j) in tile.rows.iter_mut().enumerate().take(n_rows) {
            *j = rows[r0 + r];
        }
        let mut values: Vec<T> = std::iter::repeat_with(T::default)
            .take(TILE_PIXELS)
            .collect();
        for_tiles(w, progress, |x0, x1| {
            (tile.x0, tile.x1) = (x0 as u32, x1 as u32);
            let tw = x1 - x0;
            per_tile(&tile, stats, &mut values[..tw * n_rows]);
            for r in 0..n_rows {
                let row = &mut band[r * w + x0..r * w + x1];
                for (px, v) in row.iter_mut().zip(&mut values[r * tw..(r + 1) * tw]) {
                    *px = std::mem::take(v);
                }
            }
        })
    })
}

/// Calls `tile(x0, x1)` for the columns `x0..x1` of each tile across a band `w` pixels wide,
/// left to right: neighbouring rays in both directions run one after another, so the BVH nodes
/// and triangles they visit stay in cache. Stops before a tile once `progress` is cancelled:
/// checked per tile, not only per band, since at many rays per pixel a band of 8 rows takes
/// seconds, and Ctrl-C in Python or a newer scene in `serve` should not wait.
#[inline(always)]
fn for_tiles(w: usize, progress: Option<&Progress>, mut tile: impl FnMut(usize, usize)) {
    for x0 in (0..w).step_by(TILE_WIDTH) {
        if progress.is_some_and(Progress::cancelled) {
            return;
        }
        tile(x0, (x0 + TILE_WIDTH).min(w));
    }
}

/// The bands of the parallel loop: `count` rows of `w` pixels in bands of [`BAND_ROWS`], each
/// filled by `band_fn(first row, band, stats)`.
fn run_bands<T, B>(
    w: usize,
    count: usize,
    options: &RenderOptions,
    progress: Option<&Progress>,
    band_fn: B,
) -> (Vec<T>, RenderStats)
where
    T: Send + Default,
    B: Fn(usize, &mut [T], &mut RenderStats) + Sync,
{
    let h = count;
    let pass = || {
        // Written in place: the image is the only pixel buffer (no per-row vectors to join).
        let mut pixels: Vec<T> = lumen_pages::vec_with_capacity(w * h);
        pixels.extend(std::iter::repeat_with(T::default).take(w * h));
        if w == 0 {
            return (pixels, RenderStats::default());
        }
        let stats = pixels
            .par_chunks_mut(w * BAND_ROWS)
            .enumerate()
            .map(|(band_index, band)| {
                let mut stats = RenderStats::default();
                if progress.is_some_and(Progress::cancelled) {
                    return stats;
                }
                band_fn(band_index * BAND_ROWS, band, &mut stats);
                if let Some(p) = progress {
                    p.rows_done
                        .fetch_add((band.len() / w) as u64, Ordering::Relaxed);
                }
                stats
            })
            .reduce(RenderStats::default, RenderStats::add);
        (pixels, stats)
    };
    in_pool(options, pass)
}

/// Runs `f` on a pool of `options.threads` threads (the global pool when that is `None`).
pub(crate) fn in_pool<R: Send>(options: &RenderOptions, f: impl FnOnce() -> R + Send) -> R {
    match options.threads {
        Some(n) => match rayon::ThreadPoolBuilder::new().num_threads(n).build() {
            Ok(pool) => pool.install(f),
            // A pool that cannot be made (no threads left) still renders, on the global pool.
            Err(_) => f(),
        },
        None => f(),
    }
}

/// When the beauty pass answers camera rays by screen binning instead of the tree (see
/// [`set_camera_binning`]): the image is the same bit for bit either way.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CameraBinning {
    /// Where it pays, by the rule of `kernel/trace.rs` (the default).
    Auto,
    /// Always (for tests and comparisons).
    Always,
    /// Never: every camera ray walks the tree.
    Never,
}

/// The binning mode, as `CameraBinning as u8`.
static CAMERA_BINNING: AtomicU8 = AtomicU8::new(CameraBinning::Auto as u8);

/// Sets when the beauty pass bins camera rays (process-wide; for tests and benchmarks).
pub fn set_camera_binning(mode: CameraBinning) {
    CAMERA_BINNING.store(mode as u8, Ordering::Relaxed);
}

/// The binning mode [`set_camera_binning`] set.
pub(crate) fn camera_binning() -> CameraBinning {
    match CAMERA_BINNING.load(Ordering::Relaxed) {
        x if x == CameraBinning::Always as u8 => CameraBinning::Always,
        x if x == CameraBinning::Never as u8 => CameraBinning::Never,
        _ => CameraBinning::Auto,
    }
}
