//! Camera rays answered by screen binning.
//!
//! Every camera ray starts at the eye, so the primitives a pixel's rays may meet can be found
//! by projecting each primitive once per frame onto the image, instead of walking the tree
//! from its root for every ray. [`ScreenBins::build`] writes each primitive's conservative
//! footprint into the 8x8-pixel tiles it overlaps (a larger one into 64x64 tiles, one wider
//! still into a short list every ray tests); [`ScreenBins::cast`] runs the tree's own
//! per-primitive tests over a ray's candidates nearest first and keeps the tree's winner
//! (`Best`: nearest, then lowest PrimId), completed by `Geometry::finish`: the same hit, bit for
//! bit, as [`Geometry::intersect`] gives.
//!
//! The footprints are computed in f64 on the screen plane (the plane at distance 1 along the
//! view direction, in the camera's own `u`, `v`, `-w` coordinates, so a ray's direction is the
//! point `(a, b)` it passes through). Each is widened so that no sample position can be
//! missed: by the rounding of the ray's direction (`DIR_ULPS`), and by the distance at which
//! a primitive test may still report a hit, a few ulps of the distance from the eye
//! (`PAD_ULPS`). A triangle is clipped to the view pyramid (widened by the same margins), so
//! triangles crossing the eye plane keep the footprint of their visible part; spheres and
//! ellipsoids are projected by the corners of their padded boxes.

use glam::{DMat3, DVec3};
use rayon::prelude::*;

use super::bvh::{Best, Bvh, NO_SLOT, SPHERE_SLOT};
use super::geometry::BoundedKind;
use super::shapes::{plane_t, sphere_t, triangle_intersect, PreparedRay};
use super::{wide3, Geometry, Hit, PinholeCamera, Ray, Real, Vec3};
use crate::PrimId;

/// Side of a fine tile in pixels.
const TILE: u32 = 8;
/// Fine tile rows per band; a coarse tile is this many fine tiles on a side.
const BAND_TILES: u32 = 8;
/// Side of a coarse tile in pixels.
const COARSE: u32 = TILE * BAND_TILES;
/// Most fine tiles a footprint may cover and still be listed in fine tiles.
const FINE_MAX: u32 = 16;
/// Most coarse tiles a footprint may cover and still be listed in coarse tiles; wider ones go
/// to the list every ray tests.
const COARSE_MAX: u32 = 16;
/// Leaf slots per parallel work item of the build (a fixed size, so the work and its order
/// do not depend on the thread count).
const CHUNK: usize = 1 << 14;
/// Steps per pixel of a fine entry's rectangle (`TILE · SUB` must fit a `u8`).
const SUB: f64 = 16.0;
const _: () = assert!(TILE * SUB as u32 <= 255);

/// f32's machine epsilon: every margin is in f32 ulps, which also covers the f64 path.
const EPS: f64 = f32::EPSILON as f64;
/// Distance, in `EPS` times the distance from the eye, within which a primitive test may
/// report a hit of a ray that misses the exact primitive: the watertight test's shear of the
/// vertices (a few roundings of coordinates as large as that distance), the sphere test's
/// closest approach. Generous: a larger margin costs a slightly larger footprint.
const PAD_ULPS: f64 = 64.0;
/// The rounding of a camera ray's direction, in `EPS · (1 + |a| + |b|)²` on the screen plane
/// (`ray_at`: a handful of roundings, see `Projector::new`).
const DIR_ULPS: f64 = 32.0;
/// Relative slack of a lower bound of a ray's distance from its depth (the reported `t`
/// carries a few ulps, the camera frame is orthonormal to a few ulps).
const NEAR_SLACK: f64 = 1e-5;

/// A candidate's handle: the leaf slot of a triangle, of a sphere with `SPHERE_SLOT`, or the
/// PrimId of an external primitive with `EXTERNAL`.
const EXTERNAL: u32 = 1 << 30;

/// A candidate of a fine tile: 12 bytes.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Fine {
    handle: u32,
    /// A lower bound of the distance at which a camera ray of the tile can hit it.
    near: f32,
    /// Its footprint within the tile, in `1 / SUB` pixels from the tile's corner, rounded
    /// outwards: x0, y0, x1, y1.
    rect: [u8; 4],
}

/// A candidate of a coarse tile or of the list every ray tests: its footprint in pixels,
/// rounded outwards (x0, y0, x1, y1).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Wide {
    handle: u32,
    near: f32,
    rect: [f32; 4],
}

/// The lists of one band of `BAND_TILES` fine tile rows: its fine tiles row by row, and the
/// coarse tiles of the same rows.
#[derive(Clone, Debug, Default, PartialEq)]
struct Band {
    /// `fine[fine_start[k]..fine_start[k + 1]]` is fine tile `k` of the band (row-major).
    fine_start: Vec<u32>,
    fine: Vec<Fine>,
    coarse_start: Vec<u32>,
    coarse: Vec<Wide>,
}

/// A frame's screen bins: for every tile of the image, the primitives a camera ray through it
/// may hit, nearest first. Built for one geometry and one camera; see the module docs.
#[derive(Clone, Debug, PartialEq)]
pub struct ScreenBins {
    camera: PinholeCamera,
    /// The geometry build the bins were made from (`Geometry::build`).
    build: u64,
    tiles_x: u32,
    /// Whether each row of fine tiles was filled (holds a row the bins were built for).
    wanted: Vec<bool>,
    bands: Vec<Band>,
    /// Candidates of every ray (footprints wider than `COARSE_MAX` coarse tiles).
    everywhere: Vec<Wide>,
}

/// Where a primitive's footprint goes.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Foot {
    /// No camera ray can hit it.
    Culled,
    /// Camera rays through this pixel rectangle (x0, y0, x1, y1) may hit it.
    Rect([f32; 4], f32),
    /// Any camera ray may hit it (it crosses the eye plane near the eye).
    Everywhere(f32),
}

/// A primitive's footprint, as the build carries it from the projection to the tiles.
#[derive(Clone, Copy, Debug)]
struct Placed {
    handle: u32,
    near: f32,
    rect: [f32; 4],
}

/// How many of each kind of list entry the bins hold (for benchmarks and notes).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BinCounts {
    /// Entries of the fine (8x8) tiles.
    pub fine: usize,
    /// Entries of the coarse (64x64) tiles.
    pub coarse: usize,
    /// Primitives every ray tests (the planes not included).
    pub everywhere: usize,
}

/// The camera as the footprints see it, in f64.
struct Projector {
    eye: DVec3,
    /// World offsets from the eye to camera coordinates `(X, Y, Λ)`: the point
    /// `eye + X u + Y v - Λ w`; a ray through `(a, b)` on the screen plane meets it when
    /// `(a, b) = (X / Λ, Y / Λ)`.
    to_camera: DMat3,
    /// Bound of `|Δ(X, Y, Λ)|∞` per unit of world distance (`to_camera`'s ∞-norm).
    kappa: f64,
    /// The image's half width and half height on the screen plane.
    half: (f64, f64),
    /// The direction rounding margin on the screen plane.
    dir: f64,
    size: (f64, f64),
}

/// The tiles a footprint is listed in.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Level {
    /// Fine tiles `x0..=x1` of rows `y0..=y1`.
    Fine([u32; 4]),
    /// Coarse tiles `x0..=x1` of rows (bands) `y0..=y1`.
    Coarse([u32; 4]),
    /// The list every ray tests.
    Everywhere,
}

/// The inclusive range of tiles of side `side` (of `count`) that pixels `lo..=hi` touch.
fn tile_range(lo: f32, hi: f32, side: u32, count: u32) -> (u32, u32) {
    let at = |x: f32| ((x / side as f32) as u32).min(count.saturating_sub(1));
    (at(lo), at(hi))
}

impl Level {
    /// Where a footprint of pixel rectangle `rect` goes, in an image of `tiles` fine tiles.
    fn of(rect: [f32; 4], (tiles_x, tiles_y): (u32, u32)) -> Level {
        let (x0, x1) = tile_range(rect[0], rect[2], TILE, tiles_x);
        let (y0, y1) = tile_range(rect[1], rect[3], TILE, tiles_y);
        if (x1 - x0 + 1) * (y1 - y0 + 1) <= FINE_MAX {
            return Level::Fine([x0, y0, x1, y1]);
        }
        let coarse = (tiles_x.div_ceil(BAND_TILES), tiles_y.div_ceil(BAND_TILES));
        let (x0, x1) = tile_range(rect[0], rect[2], COARSE, coarse.0);
        let (y0, y1) = tile_range(rect[1], rect[3], COARSE, coarse.1);
        if (x1 - x0 + 1) * (y1 - y0 + 1) <= COARSE_MAX {
            Level::Coarse([x0, y0, x1, y1])
        } else {
            Level::Everywhere
        }
    }

    /// The bands (coarse rows) the footprint's tiles lie in.
    fn bands(self) -> std::ops::Range<u32> {
        match self {
            Level::Fine(r) => r[1] / BAND_TILES..r[3] / BAND_TILES + 1,
            Level::Coarse(r) => r[1]..r[3] + 1,
            Level::Everywhere => 0..0,
        }
    }
}

impl Projector {
    fn new(camera: &PinholeCamera) -> Projector {
        let (u, v, w) = camera.basis();
        let (h, aspect) = camera.half_extents();
        let basis = DMat3::from_cols(wide3(u), wide3(v), -wide3(w));
        let to_camera = basis.inverse();
        let rows = to_camera.transpose();
        let kappa = [rows.x_axis, rows.y_axis, rows.z_axis]
            .iter()
            .map(|r| r.abs().element_sum())
            .fold(0.0, f64::max);
        let half = (f64::from(h) * f64::from(aspect), f64::from(h));
        // `ray_at` rounds `sx · h · aspect` and `sy · h` (a few ulps of `h · aspect`), the sum
        // `-w + a u + b v` (a few ulps of `1 + |a| + |b|` per component) and the normalisation;
        // on the screen plane that moves the point by a few ulps of `(1 + |a| + |b|)²`.
        let spread = 1.0 + half.0 + half.1;
        let dir = DIR_ULPS * EPS * kappa.max(1.0) * spread * spread;
        Projector {
            eye: wide3(camera.eye()),
            to_camera,
            kappa,
            half,
            dir,
            size: (f64::from(camera.width()), f64::from(camera.height())),
        }
    }

    /// Camera coordinates `(X, Y, Λ)` of a world point.
    fn camera(&self, p: DVec3) -> DVec3 {
        self.to_camera * (p - self.eye)
    }

    /// The pixel rectangle of the screen-plane rectangle `[a0, a1] × [b0, b1]` widened by
    /// `(ma, mb)`, within the image; `Culled` when it misses the image.
    fn rect(
        &self,
        (a0, a1): (f64, f64),
        (b0, b1): (f64, f64),
        (ma, mb): (f64, f64),
        near: f32,
    ) -> Foot {
        let (ha, hb) = self.half;
        let (a0, a1) = ((a0 - ma).max(-ha), (a1 + ma).min(ha));
        let (b0, b1) = ((b0 - mb).max(-hb), (b1 + mb).min(hb));
        if !(a0 <= a1 && b0 <= b1) {
            return Foot::Culled;
        }
        let (w, h) = self.size;
        // The inverse of `ray_at`'s map, with slack for its own rounding.
        let slack = 1e-6 + 1e-12 * w.max(h);
        let x0 = ((a0 / ha + 1.0) * 0.5 * w - slack).max(0.0);
        let x1 = ((a1 / ha + 1.0) * 0.5 * w + slack).min(w);
        let y0 = ((1.0 - b1 / hb) * 0.5 * h - slack).max(0.0);
        let y1 = ((1.0 - b0 / hb) * 0.5 * h + slack).min(h);
        Foot::Rect([down(x0), down(y0), up(x1), up(y1)], near)
    }

    /// The footprint of a triangle: the visible part of it (clipped to the view pyramid
    /// widened by the margins), projected, widened.
    fn triangle(&self, v: &[Vec3; 3]) -> Foot {
        let p = v.map(wide3);
        let reach = p
            .iter()
            .map(|&p| (p - self.eye).length())
            .fold(0.0, f64::max);
        // The largest move of (X, Y, Λ) that a test's tolerance allows.
        let kp = self.kappa * PAD_ULPS * EPS * reach;
        let (ha, hb) = self.half;
        let (a1, b1) = (ha + self.dir, hb + self.dir);
        // Points within `kp` of the pyramid |X| <= Λ a1, |Y| <= Λ b1 satisfy these.
        let (ca, cb) = (kp * (1.0 + a1), kp * (1.0 + b1));
        let planes = [
            DVec3::new(-1.0, 0.0, a1),
            DVec3::new(1.0, 0.0, a1),
            DVec3::new(0.0, -1.0, b1),
            DVec3::new(0.0, 1.0, b1),
        ];
        let offsets = [ca, ca, cb, cb];
        let mut poly = Polygon::new(p.map(|p| self.camera(p)));
        for (n, c) in planes.iter().zip(offsets) {
            poly.clip(|q| n.dot(q) + c);
            if poly.len == 0 {
                return Foot::Culled;
            }
        }
        let pts = &poly.pts[..poly.len];
        let lmin = pts.iter().map(|q| q.z).fold(f64::INFINITY, f64::min);
        let near = lower_bound(lmin - kp);
        if !(lmin > 2.0 * kp && lmin > 0.0) {
            return Foot::Everywhere(near);
        }
        let (mut a, mut b) = (
            (f64::INFINITY, f64::NEG_INFINITY),
            (f64::INFINITY, f64::NEG_INFINITY),
        );
        for q in pts {
            let (x, y) = (q.x / q.z, q.y / q.z);
            a = (a.0.min(x), a.1.max(x));
            b = (b.0.min(y), b.1.max(y));
        }
        // A point within kp of one of these moves on the screen plane by at most this
        // (|a| <= a1 + ca / Λ inside the widened pyramid).
        let ma = kp * (1.0 + a1 + ca / lmin) / (lmin - kp) + self.dir;
        let mb = kp * (1.0 + b1 + cb / lmin) / (lmin - kp) + self.dir;
        self.rect(a, b, (ma, mb), near)
    }

    /// The footprint of a box (a sphere's or an ellipsoid's), padded by the test tolerance.
    fn bounds(&self, lo: DVec3, hi: DVec3) -> Foot {
        let reach = (lo - self.eye).abs().max((hi - self.eye).abs()).length();
        let pad = DVec3::splat(PAD_ULPS * EPS * reach);
        let (lo, hi) = (lo - pad, hi + pad);
        let mut lmin = f64::INFINITY;
        let (mut a, mut b) = (
            (f64::INFINITY, f64::NEG_INFINITY),
            (f64::INFINITY, f64::NEG_INFINITY),
        );
        for k in 0..8 {
            let corner = DVec3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            );
            let q = self.camera(corner);
            lmin = lmin.min(q.z);
            let (x, y) = (q.x / q.z, q.y / q.z);
            a = (a.0.min(x), a.1.max(x));
            b = (b.0.min(y), b.1.max(y));
        }
        let near = lower_bound(lmin);
        if !(lmin > 0.0) {
            // The box reaches the eye plane: its projection is unbounded, unless it lies
            // wholly behind (a forward ray's points all have Λ > 0).
            return if self.behind(lo, hi) {
                Foot::Culled
            } else {
                Foot::Everywhere(near)
            };
        }
        self.rect(a, b, (self.dir, self.dir), near)
    }

    /// Whether the box lies wholly behind the eye plane (no camera ray goes there).
    fn behind(&self, lo: DVec3, hi: DVec3) -> bool {
        (0..8).all(|k| {
            let corner = DVec3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            );
            self.camera(corner).z < 0.0
        })
    }
}

/// A convex polygon of at most 7 vertices (a triangle clipped by four planes).
struct Polygon {
    pts: [DVec3; 8],
    len: usize,
}

impl Polygon {
    fn new(tri: [DVec3; 3]) -> Polygon {
        let mut pts = [DVec3::ZERO; 8];
        pts[..3].copy_from_slice(&tri);
        Polygon { pts, len: 3 }
    }

    /// Keeps the part where `f >= 0` (f affine), Sutherland–Hodgman.
    fn clip(&mut self, f: impl Fn(DVec3) -> f64) {
        let mut out = [DVec3::ZERO; 8];
        let mut n = 0;
        for i in 0..self.len {
            let (p, q) = (self.pts[i], self.pts[(i + 1) % self.len]);
            let (fp, fq) = (f(p), f(q));
            if fp >= 0.0 {
                out[n] = p;
                n += 1;
            }
            if (fp >= 0.0) != (fq >= 0.0) && n < 8 {
                out[n] = p + (q - p) * (fp / (fp - fq));
                n += 1;
            }
        }
        self.pts = out;
        self.len = n.min(7);
    }
}

/// `x` rounded down to f32.
fn down(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) > x {
        crate::single::float::next_float_down(f)
    } else {
        f
    }
}

/// `x` rounded up to f32.
fn up(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) < x {
        crate::single::float::next_float_up(f)
    } else {
        f
    }
}

/// A lower bound of the distance along a camera ray of points at depth `depth` or more
/// (never negative).
fn lower_bound(depth: f64) -> f32 {
    down((depth * (1.0 - NEAR_SLACK)).max(0.0))
}

/// What one chunk of leaf slots contributes: its footprints per band, and its primitives of
/// the list every ray tests, both in slot order.
struct Chunk {
    bands: Vec<Vec<Placed>>,
    everywhere: Vec<Wide>,
}

/// The sort key of a list entry: nearest first, then by handle (unique in a list), so that
/// a list's order is a function of its contents.
fn key(near: f32, handle: u32) -> u64 {
    (u64::from(near.to_bits()) << 32) | u64::from(handle)
}

impl ScreenBins {
    /// The bins of `geometry` seen by `camera`, for the camera rays of image rows `rows`
    /// (only tiles holding one of them are filled; rays elsewhere take the tree).
    ///
    /// Deterministic: leaf slots are projected in chunks of a fixed size, each band of tiles
    /// is filled by one task reading the chunks in order (count, prefix sum, scatter), and
    /// each list is sorted by a key unique within it, so the bins are the same for any
    /// number of threads.
    pub fn build(geometry: &Geometry, camera: &PinholeCamera, rows: &[u32]) -> ScreenBins {
        let (width, height) = (camera.width(), camera.height());
        let tiles = (width.div_ceil(TILE), height.div_ceil(TILE));
        let n_bands = tiles.1.div_ceil(BAND_TILES) as usize;
        let mut wanted = vec![false; tiles.1 as usize];
        for &j in rows.iter().filter(|&&j| j < height) {
            wanted[(j / TILE) as usize] = true;
        }
        let mut bins = ScreenBins {
            camera: *camera,
            build: geometry.build,
            tiles_x: tiles.0,
            wanted,
            bands: vec![Band::default(); n_bands],
            everywhere: Vec::new(),
        };
        let Some(bvh) = &geometry.bvh else {
            return bins;
        };
        // Handles carry two flag bits; a geometry too large for them keeps the tree.
        if bvh.prim_count().max(geometry.prim_count()) >= EXTERNAL as usize {
            bins.wanted.iter_mut().for_each(|w| *w = false);
            return bins;
        }
        let projector = Projector::new(camera);
        let n = bvh.prim_count();
        let chunks: Vec<Chunk> = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                let slots = c * CHUNK..((c + 1) * CHUNK).min(n);
                project_chunk(geometry, bvh, &projector, slots, tiles, &bins.wanted)
            })
            .collect();
        bins.bands = (0..n_bands)
            .into_par_iter()
            .map(|b| fill_band(&chunks, b, tiles, &bins.wanted))
            .collect();
        let mut everywhere: Vec<Wide> = chunks
            .iter()
            .flat_map(|c| c.everywhere.iter().copied())
            .collect();
        everywhere.sort_unstable_by_key(|e| key(e.near, e.handle));
        bins.everywhere = everywhere;
        bins
    }

    /// The camera the bins were built for.
    pub fn camera(&self) -> &PinholeCamera {
        &self.camera
    }

    /// How many entries the lists hold.
    pub fn counts(&self) -> BinCounts {
        BinCounts {
            fine: self.bands.iter().map(|b| b.fine.len()).sum(),
            coarse: self.bands.iter().map(|b| b.coarse.len()).sum(),
            everywhere: self.everywhere.len(),
        }
    }

    /// Heap bytes held by the lists.
    pub fn memory_bytes(&self) -> usize {
        let band = |b: &Band| {
            (b.fine_start.capacity() + b.coarse_start.capacity()) * 4
                + b.fine.capacity() * std::mem::size_of::<Fine>()
                + b.coarse.capacity() * std::mem::size_of::<Wide>()
        };
        self.bands.iter().map(band).sum::<usize>()
            + self.everywhere.capacity() * std::mem::size_of::<Wide>()
            + self.wanted.capacity()
    }

    /// The camera ray through image position `(x, y)` (as [`PinholeCamera::ray_at`] makes it)
    /// and its nearest hit: the hit [`Geometry::intersect`] gives, bit for bit, found among
    /// the candidates of the ray's tile. `geometry` must be the one the bins were built from
    /// (any other, or a position outside the image or the rows built for, takes the tree).
    pub fn cast(&self, geometry: &Geometry, x: Real, y: Real) -> (Ray, Option<Hit>) {
        let ray = self.camera.ray_at(x, y);
        let hit = self.nearest(geometry, &ray, x, y);
        (ray, hit)
    }

    #[inline]
    fn nearest(&self, geometry: &Geometry, ray: &Ray, x: Real, y: Real) -> Option<Hit> {
        if !self.covers(geometry, x, y) {
            return geometry.intersect(ray);
        }
        let r = PreparedRay::new(ray.origin, ray.dir)?;
        let best = self.nearest_best(geometry, &r, x, y);
        geometry.finish(&r, best)
    }

    /// Whether the bins answer the camera ray through `(x, y)` of `geometry`: the geometry is
    /// the one they were built from and the position lies in a tile they filled.
    #[inline]
    fn covers(&self, geometry: &Geometry, x: Real, y: Real) -> bool {
        let (w, h) = (self.camera.width() as Real, self.camera.height() as Real);
        let inside = x >= 0.0 && x < w && y >= 0.0 && y < h;
        let ty = y as u32 / TILE;
        inside
            && self.build == geometry.build
            && self.wanted.get(ty as usize).copied().unwrap_or(false)
    }

    /// The nearest of the planes and of the candidates of the tile of `(x, y)` (which
    /// [`Self::covers`]) along the camera ray `r` through it.
    #[inline]
    fn nearest_best(&self, geometry: &Geometry, r: &PreparedRay, x: Real, y: Real) -> Best {
        let mut best = Best::NONE;
        for (p, id) in &geometry.planes {
            best.consider(plane_t(r, p.point, p.normal), *id, NO_SLOT);
        }
        let Some(bvh) = &geometry.bvh else {
            return best;
        };
        let (tx, ty) = (x as u32 / TILE, y as u32 / TILE);
        let band = &self.bands[(ty / BAND_TILES) as usize];
        let k = ((ty % BAND_TILES) * self.tiles_x + tx) as usize;
        let fine = &band.fine[band.fine_start[k] as usize..band.fine_start[k + 1] as usize];
        let sub = SUB as Real;
        let fx = (x - (tx * TILE) as Real) * sub;
        let fy = (y - (ty * TILE) as Real) * sub;
        for e in fine {
            if e.near as Real > best.t {
                break;
            }
            let [x0, y0, x1, y1] = e.rect.map(|v| v as Real);
            if fx >= x0 && fx <= x1 && fy >= y0 && fy <= y1 {
                consider(geometry, bvh, e.handle, r, &mut best);
            }
        }
        let c = (tx / BAND_TILES) as usize;
        let coarse = &band.coarse[band.coarse_start[c] as usize..band.coarse_start[c + 1] as usize];
        scan_wide(geometry, bvh, coarse, (x, y), r, &mut best);
        scan_wide(geometry, bvh, &self.everywhere, (x, y), r, &mut best);
        best
    }

    /// For tests: the winner among the bins' candidates and the tree's winner for the camera
    /// ray through `(x, y)`, each as (t, PrimId, slot, barycentrics); `None` when the bins do
    /// not cover the position or the ray cannot hit anything.
    #[cfg(test)]
    #[allow(clippy::type_complexity)]
    pub(crate) fn winners(
        &self,
        geometry: &Geometry,
        x: Real,
        y: Real,
    ) -> Option<[(Real, PrimId, u32, [Real; 3]); 2]> {
        if !self.covers(geometry, x, y) {
            return None;
        }
        let ray = self.camera.ray_at(x, y);
        let r = PreparedRay::new(ray.origin, ray.dir)?;
        let record = |b: Best| (b.t, b.id, b.slot, b.bary);
        Some([
            record(self.nearest_best(geometry, &r, x, y)),
            record(geometry.nearest_best(&r)),
        ])
    }
}

/// Tests the entries of a coarse list (or the list every ray tests) whose rectangle holds
/// `(x, y)`, nearest first, until the next one starts beyond the best hit.
#[inline(always)]
fn scan_wide(
    geometry: &Geometry,
    bvh: &Bvh,
    list: &[Wide],
    (x, y): (Real, Real),
    r: &PreparedRay,
    best: &mut Best,
) {
    for e in list {
        if e.near as Real > best.t {
            break;
        }
        let [x0, y0, x1, y1] = e.rect.map(|v| v as Real);
        if x >= x0 && x <= x1 && y >= y0 && y <= y1 {
            consider(geometry, bvh, e.handle, r, best);
        }
    }
}

/// The tree's own test of one candidate (`Bvh::closest`'s leaf test): the same function on
/// the same data, with the same PrimId and slot, so the winner and its record are the tree's.
#[inline(always)]
fn consider(geometry: &Geometry, bvh: &Bvh, handle: u32, r: &PreparedRay, best: &mut Best) {
    if handle & EXTERNAL != 0 {
        let id: PrimId = handle & !EXTERNAL;
        best.consider(geometry.external_t(id, r), id, NO_SLOT);
    } else if handle & SPHERE_SLOT != 0 {
        let p = bvh.prim(handle & !SPHERE_SLOT);
        best.consider(sphere_t(r, p.v[0], p.v[1].x), p.id, handle);
    } else {
        let p = bvh.prim(handle);
        best.consider_triangle(triangle_intersect(r, &p.v), p.id, handle);
    }
}

/// The footprints of leaf slots `slots`, by band.
fn project_chunk(
    geometry: &Geometry,
    bvh: &Bvh,
    projector: &Projector,
    slots: std::ops::Range<usize>,
    tiles: (u32, u32),
    wanted: &[bool],
) -> Chunk {
    let n_bands = tiles.1.div_ceil(BAND_TILES) as usize;
    let mut chunk = Chunk {
        bands: vec![Vec::new(); n_bands],
        everywhere: Vec::new(),
    };
    let band_wanted = |b: u32| {
        let rows = (b * BAND_TILES) as usize..((b + 1) * BAND_TILES) as usize;
        wanted[rows.start..rows.end.min(wanted.len())]
            .iter()
            .any(|&w| w)
    };
    for slot in slots {
        let p = bvh.prim(slot as u32);
        let (handle, foot) = match geometry.bounded_kind(p.id) {
            BoundedKind::Triangle => (slot as u32, projector.triangle(&p.v)),
            BoundedKind::Sphere => {
                let (c, r) = (wide3(p.v[0]), f64::from(p.v[1].x));
                (slot as u32 | SPHERE_SLOT, projector.bounds(c - r, c + r))
            }
            BoundedKind::Ellipsoid(e) => {
                let (lo, hi) = e.padded_bounds();
                (p.id | EXTERNAL, projector.bounds(wide3(lo), wide3(hi)))
            }
            BoundedKind::Unbounded => continue,
        };
        let (rect, near) = match foot {
            Foot::Culled => continue,
            Foot::Rect(rect, near) => (rect, near),
            Foot::Everywhere(near) => {
                let (w, h) = projector.size;
                ([0.0, 0.0, w as f32, h as f32], near)
            }
        };
        let level = match foot {
            Foot::Everywhere(_) => Level::Everywhere,
            _ => Level::of(rect, tiles),
        };
        if level == Level::Everywhere {
            chunk.everywhere.push(Wide { handle, near, rect });
            continue;
        }
        for b in level.bands().filter(|&b| band_wanted(b)) {
            chunk.bands[b as usize].push(Placed { handle, near, rect });
        }
    }
    chunk
}

/// A visitor of the (tile, entry) pairs of a band: `(tile index, fine?, entry, [tx, ty])`.
type Visit<'a> = dyn FnMut(usize, bool, &Placed, [u32; 2]) + 'a;

/// The lists of band `b`: its footprints from every chunk, in order, counted per tile, the
/// counts summed into starts, scattered, and each list sorted.
fn fill_band(chunks: &[Chunk], b: usize, tiles: (u32, u32), wanted: &[bool]) -> Band {
    let (tiles_x, tiles_y) = tiles;
    let r0 = b as u32 * BAND_TILES;
    let r1 = (r0 + BAND_TILES).min(tiles_y);
    let n_fine = ((r1 - r0) * tiles_x) as usize;
    let n_coarse = tiles_x.div_ceil(BAND_TILES) as usize;
    let placed = || chunks.iter().flat_map(|c| c.bands[b].iter());
    // Every (tile, entry) pair of the band, as `visit(tile index, fine?, entry)`.
    let each = |visit: &mut Visit<'_>| {
        for p in placed() {
            match Level::of(p.rect, tiles) {
                Level::Fine([x0, y0, x1, y1]) => {
                    for ty in y0.max(r0)..=y1.min(r1 - 1) {
                        if !wanted[ty as usize] {
                            continue;
                        }
                        for tx in x0..=x1 {
                            visit(((ty - r0) * tiles_x + tx) as usize, true, p, [tx, ty]);
                        }
                    }
                }
                Level::Coarse([x0, _, x1, _]) => {
                    for cx in x0..=x1 {
                        visit(cx as usize, false, p, [cx, 0]);
                    }
                }
                Level::Everywhere => {}
            }
        }
    };
    let mut fine_start = vec![0u32; n_fine + 1];
    let mut coarse_start = vec![0u32; n_coarse + 1];
    each(&mut |k, fine, _, _| {
        let starts = if fine {
            &mut fine_start
        } else {
            &mut coarse_start
        };
        starts[k + 1] += 1;
    });
    for starts in [&mut fine_start, &mut coarse_start] {
        for k in 1..starts.len() {
            starts[k] += starts[k - 1];
        }
    }
    let empty_fine = Fine {
        handle: 0,
        near: 0.0,
        rect: [0; 4],
    };
    let empty_wide = Wide {
        handle: 0,
        near: 0.0,
        rect: [0.0; 4],
    };
    let mut fine = vec![empty_fine; fine_start[n_fine] as usize];
    let mut coarse = vec![empty_wide; coarse_start[n_coarse] as usize];
    let mut next_fine = fine_start.clone();
    let mut next_coarse = coarse_start.clone();
    each(&mut |k, is_fine, p, [tx, ty]| {
        if is_fine {
            fine[next_fine[k] as usize] = Fine {
                handle: p.handle,
                near: p.near,
                rect: tile_rect(p.rect, tx, ty),
            };
            next_fine[k] += 1;
        } else {
            coarse[next_coarse[k] as usize] = Wide {
                handle: p.handle,
                near: p.near,
                rect: p.rect,
            };
            next_coarse[k] += 1;
        }
    });
    for k in 0..n_fine {
        let list = &mut fine[fine_start[k] as usize..fine_start[k + 1] as usize];
        list.sort_unstable_by_key(|e| key(e.near, e.handle));
    }
    for k in 0..n_coarse {
        let list = &mut coarse[coarse_start[k] as usize..coarse_start[k + 1] as usize];
        list.sort_unstable_by_key(|e| key(e.near, e.handle));
    }
    Band {
        fine_start,
        fine,
        coarse_start,
        coarse,
    }
}

/// A footprint's part in fine tile `(tx, ty)`, in `1 / SUB` pixels from its corner, rounded
/// outwards.
fn tile_rect(rect: [f32; 4], tx: u32, ty: u32) -> [u8; 4] {
    let (x0, y0) = (f64::from(tx * TILE), f64::from(ty * TILE));
    let side = f64::from(TILE);
    let lo = |v: f32, o: f64| ((f64::from(v) - o).clamp(0.0, side) * SUB).floor() as u8;
    let hi = |v: f32, o: f64| ((f64::from(v) - o).clamp(0.0, side) * SUB).ceil() as u8;
    [
        lo(rect[0], x0),
        lo(rect[1], y0),
        hi(rect[2], x0),
        hi(rect[3], y0),
    ]
}
