//! The beauty pass's centre samples of one tile, traced and shaded together: the tile's camera
//! rays first, then per light one shadow packet for the tile's hits and the light evaluated at
//! all of them at once (structure of arrays), then the shadow rays lane by lane.
//!
//! Each pixel gets the value `trace_observed` (in `trace.rs`) gives it, bit for bit: the lanes
//! evaluate the model's scalar formulas (`lumen_shading`'s `lanes`), and the shadow packets
//! give the single-ray answers.

use std::cell::Cell;

use super::geometry::{
    Hit, OccluderHint, Ray, ScreenBins, ShadowOrigins, ShadowPacket, ShadowTarget,
};
use super::shading::{face_forward, Light, LightLanes, Surfaces, TermSums, LANES};
use super::{to_f32, Real, Vec3};
use super::data::SceneView;
use crate::pass::{RenderStats, Tile, TILE_PIXELS};

const _: () = assert!(
    LANES == TILE_PIXELS,
    "a tile's pixels are the shading lanes"
);

/// What a thread keeps from tile to tile, so that no tile allocates or zeroes its arrays anew.
#[derive(Default)]
struct TileState {
    /// One shadow packet per light.
    packets: Vec<ShadowPacket>,
    /// The last blocker of each light (see [`OccluderHint`]).
    hints: Vec<OccluderHint>,
    /// The tile's shading points.
    surfaces: Surfaces,
    /// One light at every point.
    light: LightLanes,
}

thread_local! {
    /// Each thread's [`TileState`].
    static STATE: Cell<Option<Box<TileState>>> = const { Cell::new(None) };
}

/// Where the shadow rays towards `light` go.
fn shadow_target(light: &Light) -> ShadowTarget {
    match light {
        Light::Directional(l) => ShadowTarget::Direction(-l.direction),
        Light::Point(l) => ShadowTarget::Point(l.position),
        Light::Spot(l) => ShadowTarget::Point(l.position),
    }
}

/// The centre samples of one tile into `out` (row by row), counting its rays in `stats`.
pub(super) fn centre_tile(
    view: &SceneView<'_>,
    bins: Option<&ScreenBins>,
    tile: &Tile,
    stats: &mut RenderStats,
    out: &mut [glam::Vec3],
) {
    let geometry = &view.geometry.geometry;
    let tw = (tile.x1 - tile.x0) as usize;
    let n = tw * tile.n_rows;
    let mut rays = [Ray {
        origin: Vec3::ZERO,
        dir: Vec3::ZERO,
    }; TILE_PIXELS];
    let mut hits = [None; TILE_PIXELS];
    let mut origins = ShadowOrigins::default();
    for (k, (ray, hit)) in rays[..n].iter_mut().zip(&mut hits[..n]).enumerate() {
        let (i, j) = (tile.x0 + (k % tw) as u32, tile.rows[k / tw]);
        (*ray, *hit) = view.camera_hit(bins, i as Real + 0.5, j as Real + 0.5);
        if let Some(h) = hit {
            origins.add(h);
        }
    }
    stats.primary_rays += n as u64;
    let mut state = STATE.take().unwrap_or_default();
    let st = &mut *state;
    st.packets.clear();
    st.packets.extend(
        view.lights
            .iter()
            .map(|l| geometry.shadow_packet(&origins, shadow_target(l))),
    );
    st.hints.resize(view.lights.len(), OccluderHint::default());
    let mut objects = [0u32; TILE_PIXELS];
    for k in 0..LANES {
        // Lanes past the tile's pixels hold no hit.
        match hits[k] {
            Some(h) => {
                let object = view.geometry.object_of(h.prim);
                let m = &view.materials[object as usize];
                let v = rays[k].dir;
                st.surfaces.set(k, h.point, face_forward(h.normal, v), v, m);
                objects[k] = object;
            }
            None => st.surfaces.clear(k),
        }
    }
    let mut sums = TermSums::default();
    for (index, light) in view.lights.iter().enumerate() {
        light.lanes(&st.surfaces, &mut st.light);
        let reaches = shadow_lanes(view, &hits[..n], st, index, stats);
        sums.add(&st.light, &reaches);
    }
    for (k, (px, hit)) in out[..n].iter_mut().zip(&hits[..n]).enumerate() {
        *px = match hit {
            Some(_) => {
                let m = &view.materials[objects[k] as usize];
                to_f32(sums.terms(k, m, view.camera.ambient).total())
            }
            None => to_f32(view.camera.background),
        };
    }
    STATE.set(Some(state));
}

/// The lanes light `index` reaches: those it adds to whose shadow ray (traced with the light's
/// packet) is not blocked.
#[inline(always)]
fn shadow_lanes(
    view: &SceneView<'_>,
    hits: &[Option<Hit>],
    st: &mut TileState,
    index: usize,
    stats: &mut RenderStats,
) -> [bool; LANES] {
    let geometry = &view.geometry.geometry;
    let (l, packet, hint) = (&st.light, &st.packets[index], &mut st.hints[index]);
    let mut reaches = [false; LANES];
    for (k, hit) in hits.iter().enumerate() {
        let Some(hit) = hit else { continue };
        if !l.sampled[k] {
            continue;
        }
        // A light that adds nothing here needs no shadow ray.
        if !l.contributes(k) {
            stats.shadow_rays_skipped += 1;
            continue;
        }
        stats.shadow_rays += 1;
        let dir = -l.ld.get(k);
        reaches[k] = !geometry.occluded_in(packet, hit, dir, l.distance[k], hint);
    }
    reaches
}
