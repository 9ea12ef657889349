//! Packets of coherent rays: a tile's shadow rays towards one light, and bundles of up to
//! [`LANES`] rays traced together for the nearest hit.
//!
//! Both give exactly the single-ray answers. The single-ray traversal is conservative (every
//! primitive whose test reports a hit is reached) and its answer does not depend on the order
//! it tests primitives in (nearest t, ties to the lowest PrimId; any blocker at all), so a
//! packet may test any superset of the primitives a lane's own traversal reaches, with the
//! same primitive tests on the same prepared ray, and gets the same bits.
//!
//! Shadow packets: the shadow rays of a tile towards one point light start in a small box and
//! end at the light; towards a directional light they are parallel. The volume they sweep is
//! bounded by a box lerped from the origins' box to the end's box (or moved along the one
//! direction), and one conservative interval test per node, for the whole packet, finds the few
//! leaves that volume may touch (boxes widened by a margin of `2^10 ε` of the scene's magnitude,
//! far beyond the rounding of the primitive tests). Each lane then tests only those leaves, after
//! checking that its own ray lies in the volume (any other ray takes the single-ray path).
//! Packets that would touch more than a few leaves are not kept: their lanes use the
//! single-ray path with its occluder hint.

use std::cell::Cell;

use super::bvh::{Best, Bvh, Node8, FAR_SLACK, INNER, NO_SLOT, WIDTH};
use super::geometry::{Geometry, ShadowRay};
use super::shapes::{plane_t, PreparedRay};
use super::walk::{BoxRay, ChildTest};
use super::{Hit, OccluderHint, Ray, Real, Vec3};
use crate::PrimId;

/// Most rays [`Geometry::intersect_packet`] traces together.
pub const LANES: usize = 8;

/// Most leaves a shadow packet hands its lanes; a packet whose volume touches more is not used.
const MAX_LEAVES: usize = 8;

/// Most nodes a shadow packet's search opens before it gives up.
const MAX_NODES: usize = 8;

/// Margin of the packet's node test, in units of `Real::EPSILON` × the magnitude of the scene
/// and the packet: covers the rounding of each lane's ray against the swept volume and of the
/// primitive tests (a few ulps) many times over.
const MARGIN_ULPS: Real = 1024.0;

/// The box holding the offset origins of a packet's shadow rays, gathered from the hits the
/// rays leave.
#[derive(Clone, Copy, Debug)]
pub struct ShadowOrigins {
    lo: Vec3,
    hi: Vec3,
    /// The largest offset along the normal (`|n| · error`) of the hits added.
    reach: Real,
    finite: bool,
}

impl Default for ShadowOrigins {
    fn default() -> ShadowOrigins {
        ShadowOrigins {
            lo: Vec3::splat(Real::INFINITY),
            hi: Vec3::splat(Real::NEG_INFINITY),
            reach: 0.0,
            finite: true,
        }
    }
}

impl ShadowOrigins {
    /// Adds the origin of the shadow rays that leave `hit`.
    #[inline]
    pub fn add(&mut self, hit: &Hit) {
        // `offset_ray_origin` moves the point by `|n| · error` along ±n, rounds, then one ulp.
        let w = hit.geometric_normal.abs().dot(hit.error);
        let slack = origin_slack(w, hit.point);
        self.finite &= hit.point.is_finite() && slack.is_finite();
        self.lo = self.lo.min(hit.point - Vec3::splat(slack));
        self.hi = self.hi.max(hit.point + Vec3::splat(slack));
        self.reach = self.reach.max(w);
    }
}

/// How far (per axis) `offset_ray_origin` can move `point` for an offset of `w = |n| · error`
/// along the unit normal: `w` itself, its rounding and the one ulp step.
#[inline(always)]
fn origin_slack(w: Real, point: Vec3) -> Real {
    w * (1.0 + 8.0 * Real::EPSILON)
        + point.abs().max_element() * (4.0 * Real::EPSILON)
        + 4.0 * Real::MIN_POSITIVE
}

/// Where the shadow rays of a packet go.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShadowTarget {
    /// They end at this point (a point or spot light).
    Point(Vec3),
    /// They all run along this unit direction, to infinity (a directional light).
    Direction(Vec3),
}

/// The shadow rays of a tile towards one target, with the few leaves they may meet; made by
/// [`Geometry::shadow_packet`], asked by [`Geometry::occluded_in`].
#[derive(Clone, Copy, Debug)]
pub struct ShadowPacket {
    /// The geometry build it was made for (0: none, every lane takes the single-ray path).
    build: u64,
    lo: Vec3,
    hi: Vec3,
    /// Where the segments end (a box around the light), unless `dir` is set.
    end_lo: Vec3,
    end_hi: Vec3,
    /// `end_lo..end_hi` shrunk by half its slack: where `point + t_max · dir` of a hit's own
    /// ray must end for [`ShadowPacket::admits_hit`].
    inner_lo: Vec3,
    inner_hi: Vec3,
    /// The largest offset along the normal of the hits gathered.
    reach: Real,
    /// The one direction of rays to infinity.
    dir: Option<Vec3>,
    /// Leaves (first primitive, meta) the volume may touch.
    count: usize,
    leaves: [(u32, u8); MAX_LEAVES],
}

impl Default for ShadowPacket {
    fn default() -> ShadowPacket {
        ShadowPacket {
            build: 0,
            lo: Vec3::ZERO,
            hi: Vec3::ZERO,
            end_lo: Vec3::ZERO,
            end_hi: Vec3::ZERO,
            inner_lo: Vec3::ZERO,
            inner_hi: Vec3::ZERO,
            reach: 0.0,
            dir: None,
            count: 0,
            leaves: [(0, 0); MAX_LEAVES],
        }
    }
}

impl ShadowPacket {
    /// Whether the lane's shadow ray lies in the packet's volume.
    #[inline]
    fn admits(&self, s: &ShadowRay) -> bool {
        let o = s.r.o;
        if !(o.cmpge(self.lo).all() && o.cmple(self.hi).all()) {
            return false;
        }
        match self.dir {
            Some(d) => s.r.d == d && s.t_max == Real::INFINITY,
            None => {
                let e = o + s.t_max * s.r.d;
                e.cmpge(self.end_lo).all() && e.cmple(self.end_hi).all()
            }
        }
    }

    /// Whether the shadow ray that [`Geometry::shadow_ray`] makes from `from` along `dir` to
    /// `t_max` lies in the packet's volume, judged without making it: its origin is within the
    /// slack [`ShadowOrigins::add`] gives `from.point`, so in the origins' box when that slack
    /// is; it ends within `2 · |n| · error` (the offset, twice) and a few ulps of
    /// `from.point + t_max · dir`, so in the end box when that point is in the box shrunk by
    /// half its slack.
    #[inline]
    fn admits_hit(&self, from: &Hit, dir: Vec3, t_max: Real) -> bool {
        let w = from.geometric_normal.abs().dot(from.error);
        let slack = Vec3::splat(origin_slack(w, from.point));
        let inside = (from.point - slack).cmpge(self.lo) & (from.point + slack).cmple(self.hi);
        if !(inside.all() && w <= self.reach) {
            return false;
        }
        match self.dir {
            Some(d) => dir == d && t_max == Real::INFINITY,
            None => {
                let e = from.point + t_max * dir;
                e.cmpge(self.inner_lo).all() && e.cmple(self.inner_hi).all()
            }
        }
    }

    /// Whether this packet names leaves of a geometry (so its lanes may use them).
    pub fn is_used(&self) -> bool {
        self.build != 0
    }

    /// Whether the shadow ray of `from` along `dir` to `t_max` is answered from the packet.
    ///
    /// Also checks that a ray [`ShadowPacket::admits_hit`] admits by its hit alone is in the
    /// volume.
    #[cfg(test)]
    #[allow(dead_code)] // used by the f32 tests only
    pub(crate) fn answers(&self, g: &Geometry, from: &Hit, dir: Vec3, t_max: Real) -> bool {
        let ray = g.shadow_ray(from, dir, t_max, true);
        let real = self.build == g.build && ray.as_ref().is_some_and(|s| self.admits(s));
        let by_hit = self.build == g.build && self.admits_hit(from, dir, t_max);
        assert!(
            !by_hit || real || ray.is_none(),
            "admitted by its hit, yet its ray leaves the volume: {from:?} {dir} {t_max}"
        );
        real
    }
}

/// The volume a packet's rays sweep: at parameter `s` in `[0, s_max]` each coordinate lies in
/// `[a + s·b, c + s·d]`.
struct Sweep {
    a: Vec3,
    b: Vec3,
    c: Vec3,
    d: Vec3,
    s_max: Real,
    margin: Real,
}

/// `x` moved up, or down, by a few ulps (covers one division's rounding; infinities stay).
#[inline(always)]
fn up(x: Real) -> Real {
    x * if x > 0.0 {
        1.0 + 4.0 * Real::EPSILON
    } else {
        1.0 - 4.0 * Real::EPSILON
    }
}

#[inline(always)]
fn down(x: Real) -> Real {
    x * if x > 0.0 {
        1.0 - 4.0 * Real::EPSILON
    } else {
        1.0 + 4.0 * Real::EPSILON
    }
}

impl Sweep {
    /// Whether the box `[lo, hi]`, widened by the margin, may meet the volume.
    #[inline]
    fn meets(&self, lo: Vec3, hi: Vec3) -> bool {
        let (mut s_lo, mut s_hi): (Real, Real) = (0.0, self.s_max);
        for k in 0..3 {
            let upper = hi[k] + self.margin;
            let lower = lo[k] - self.margin;
            // The low side a + s·b must stay at or below the box's top...
            let (a, b) = (self.a[k], self.b[k]);
            if b > 0.0 {
                s_hi = s_hi.min(up((upper - a) / b));
            } else if b < 0.0 {
                s_lo = s_lo.max(down((upper - a) / b));
            } else if !(a <= upper) {
                return false;
            }
            // ... and the high side c + s·d at or above its bottom.
            let (c, d) = (self.c[k], self.d[k]);
            if d > 0.0 {
                s_lo = s_lo.max(down((lower - c) / d));
            } else if d < 0.0 {
                s_hi = s_hi.min(up((lower - c) / d));
            } else if !(c >= lower) {
                return false;
            }
        }
        s_lo <= s_hi
    }

    /// Bit i set when child i of `n` may meet the volume.
    #[inline]
    fn node_mask(&self, n: &Node8) -> u32 {
        let mut mask = 0;
        for slot in 0..WIDTH {
            let lo = Vec3::new(n.min[0][slot], n.min[1][slot], n.min[2][slot]);
            let hi = Vec3::new(n.max[0][slot], n.max[1][slot], n.max[2][slot]);
            if self.meets(lo, hi) {
                mask |= 1 << slot;
            }
        }
        mask
    }
}

impl Bvh {
    /// The leaves the sweep may touch, or None when they are more than `MAX_LEAVES` or take
    /// more than `MAX_NODES` nodes to find.
    fn leaves_meeting(&self, sweep: &Sweep, out: &mut [(u32, u8); MAX_LEAVES]) -> Option<usize> {
        let mut pending = [0u32; MAX_NODES];
        let (mut len, mut opened, mut count) = (1, 0, 0);
        while len > 0 {
            len -= 1;
            let node = &self.nodes[pending[len] as usize];
            opened += 1;
            let mut mask = sweep.node_mask(node);
            while mask != 0 {
                let slot = (mask.trailing_zeros() & 7) as usize;
                mask &= mask - 1;
                if node.meta[slot] == INNER {
                    if opened + len >= MAX_NODES {
                        return None;
                    }
                    pending[len] = node.child[slot];
                    len += 1;
                } else {
                    if count == MAX_LEAVES {
                        return None;
                    }
                    out[count] = (node.child[slot], node.meta[slot]);
                    count += 1;
                }
            }
        }
        Some(count)
    }
}

thread_local! {
    /// Each thread's packet traversal stack (node, lanes, nearest entry), kept from packet to
    /// packet.
    static PACKET_STACK: Cell<Vec<(u32, u32, Real)>> = const { Cell::new(Vec::new()) };
}

impl Bvh {
    /// [`Bvh::closest`] for the lanes of `mask` together: one node fetch and one walk for all
    /// of them, each lane tested against a node's children with its own [`BoxRay`] (the same
    /// conservative test) and its own nearest distance; `external(lane, id)` tests an external
    /// primitive for a lane.
    pub(super) fn closest_packet(
        &self,
        r: &[PreparedRay; LANES],
        br: &[BoxRay; LANES],
        mask: u32,
        best: &mut [Best; LANES],
        external: impl Fn(usize, PrimId) -> Real,
    ) {
        PACKET_STACK.with(|cell| {
            let mut stack = cell.take();
            if stack.len() < self.stack_need {
                stack.resize(self.stack_need, (0, 0, 0.0));
            }
            self.closest_packet_in(r, br, mask, best, &external, &mut stack);
            cell.set(stack);
        });
    }

    fn closest_packet_in(
        &self,
        r: &[PreparedRay; LANES],
        br: &[BoxRay; LANES],
        mask: u32,
        best: &mut [Best; LANES],
        external: &impl Fn(usize, PrimId) -> Real,
        stack: &mut [(u32, u32, Real)],
    ) {
        // Whether any lane of `lanes` may still find something at distance `t` or beyond.
        let open = |lanes: u32, t: Real, best: &[Best; LANES]| {
            let mut m = lanes;
            while m != 0 {
                let l = m.trailing_zeros() as usize & (LANES - 1);
                m &= m - 1;
                if t <= best[l].t * FAR_SLACK {
                    return true;
                }
            }
            false
        };
        let (mut len, mut current, mut lanes) = (0, 0u32, mask);
        loop {
            let node = &self.nodes[current as usize];
            let mut child_lanes = [0u32; WIDTH];
            let mut near = [Real::INFINITY; WIDTH];
            let mut m = lanes;
            while m != 0 {
                let l = m.trailing_zeros() as usize & (LANES - 1);
                m &= m - 1;
                let (mut hit, t_near) = br[l].test(node, best[l].t);
                while hit != 0 {
                    let c = (hit.trailing_zeros() & 7) as usize;
                    hit &= hit - 1;
                    child_lanes[c] |= 1 << l;
                    near[c] = near[c].min(t_near[c]);
                }
            }
            let mut inner = [(0u32, 0u32, 0.0); WIDTH];
            let mut n_inner = 0;
            for c in 0..WIDTH {
                if child_lanes[c] == 0 {
                    continue;
                }
                let meta = node.meta[c];
                if meta == INNER {
                    inner[n_inner] = (node.child[c], child_lanes[c], near[c]);
                    n_inner += 1;
                    continue;
                }
                let mut m = child_lanes[c];
                while m != 0 {
                    let l = m.trailing_zeros() as usize & (LANES - 1);
                    m &= m - 1;
                    let ext = |id| external(l, id);
                    self.leaf_closest(node.child[c], meta, &r[l], &mut best[l], &ext);
                }
            }
            let mut kept = 0;
            for i in 0..n_inner {
                if open(inner[i].1, inner[i].2, best) {
                    inner[kept] = inner[i];
                    kept += 1;
                }
            }
            if kept > 0 {
                // Farthest first, so the nearest is visited next.
                let e = &mut inner[..kept];
                for i in 1..e.len() {
                    let mut j = i;
                    while j > 0 && e[j - 1].2 < e[j].2 {
                        e.swap(j - 1, j);
                        j -= 1;
                    }
                }
                for &e in &inner[..kept - 1] {
                    stack[len] = e;
                    len += 1;
                }
                (current, lanes, _) = inner[kept - 1];
                continue;
            }
            loop {
                if len == 0 {
                    return;
                }
                len -= 1;
                let (n, l, t) = stack[len];
                if open(l, t, best) {
                    (current, lanes) = (n, l);
                    break;
                }
            }
        }
    }
}

/// A nearest hit as the traversal leaves it: t, PrimId, leaf slot, barycentrics.
#[cfg(test)]
pub(super) type RawHit = (Real, PrimId, u32, [Real; 3]);

impl Geometry {
    /// [`Geometry::intersect`] of every ray, the same hits bit for bit, traced [`LANES`] at a
    /// time through the BVH together (coherent rays, such as a tile's camera rays, share their
    /// node fetches and walk). `hits` must be as long as `rays`.
    pub fn intersect_packet(&self, rays: &[Ray], hits: &mut [Option<Hit>]) {
        assert_eq!(rays.len(), hits.len(), "one hit per ray");
        for (rays, hits) in rays.chunks(LANES).zip(hits.chunks_mut(LANES)) {
            self.intersect_lanes(rays, hits);
        }
    }

    fn intersect_lanes(&self, rays: &[Ray], hits: &mut [Option<Hit>]) {
        let Some((r, mask, best)) = self.nearest_lanes(rays) else {
            return;
        };
        for (l, hit) in hits.iter_mut().enumerate() {
            *hit = if mask & (1 << l) != 0 {
                self.finish(&r[l], best[l])
            } else {
                None
            };
        }
    }

    /// The prepared rays, the mask of lanes that can hit, and each lane's nearest hit.
    #[inline]
    fn nearest_lanes(&self, rays: &[Ray]) -> Option<([PreparedRay; LANES], u32, [Best; LANES])> {
        // Lanes without a ray (or with one that cannot hit) hold a placeholder and no bit.
        let idle = PreparedRay::new(Vec3::ZERO, Vec3::X)?;
        let mut r = [idle; LANES];
        let mut mask = 0;
        let mut best = [Best::NONE; LANES];
        for (l, ray) in rays.iter().enumerate().take(LANES) {
            if let Some(p) = PreparedRay::new(ray.origin, ray.dir) {
                r[l] = p;
                mask |= 1 << l;
                for (p, id) in &self.planes {
                    best[l].consider(plane_t(&r[l], p.point, p.normal), *id, NO_SLOT);
                }
            }
        }
        if let Some(bvh) = &self.bvh {
            let br = r.map(|r| BoxRay::new(&r));
            bvh.closest_packet(&r, &br, mask, &mut best, |l, id| self.external_t(id, &r[l]));
        }
        Some((r, mask, best))
    }

    /// The raw nearest hits (t, PrimId, leaf slot, barycentrics) of up to [`LANES`] rays by the
    /// packet traversal, and of each ray alone by the single-ray traversal.
    #[cfg(test)]
    #[allow(dead_code)] // used by the f32 tests only
    pub(crate) fn raw_nearest(&self, rays: &[Ray]) -> Vec<[RawHit; 2]> {
        let raw = |b: &Best| (b.t, b.id, b.slot, b.bary);
        let packet = self.nearest_lanes(rays).map(|(_, _, best)| best);
        rays.iter()
            .enumerate()
            .map(|(l, ray)| {
                let single = PreparedRay::new(ray.origin, ray.dir)
                    .map_or(Best::NONE, |r| self.nearest_best(&r));
                [raw(&packet.map_or(Best::NONE, |p| p[l])), raw(&single)]
            })
            .collect()
    }

    /// The shadow packet of rays leaving the hits gathered in `origins` towards `target`: the
    /// leaves of the BVH their volume may touch, found once for all of them. A packet that
    /// would touch too many is made unused (its lanes then take the single-ray path).
    pub fn shadow_packet(&self, origins: &ShadowOrigins, target: ShadowTarget) -> ShadowPacket {
        let mut p = ShadowPacket::default();
        let Some(bvh) = &self.bvh else {
            // Planes only: the single-ray path is as short.
            return p;
        };
        if !origins.finite || !(origins.lo.cmple(origins.hi).all()) {
            return p;
        }
        let (lo, hi) = (origins.lo, origins.hi);
        let magnitude = lo.abs().max(hi.abs()).max_element().max(bvh.magnitude);
        let sweep = match target {
            ShadowTarget::Point(light) => {
                let mag = magnitude.max(light.abs().max_element());
                let e = Vec3::splat(4.0 * origins.reach + 64.0 * Real::EPSILON * mag);
                (p.end_lo, p.end_hi) = (light - e, light + e);
                let half = Vec3::splat(2.0 * origins.reach + 32.0 * Real::EPSILON * mag);
                (p.inner_lo, p.inner_hi) = (light - half, light + half);
                Sweep {
                    a: lo,
                    b: p.end_lo - lo,
                    c: hi,
                    d: p.end_hi - hi,
                    s_max: 1.0,
                    margin: MARGIN_ULPS * Real::EPSILON * mag,
                }
            }
            ShadowTarget::Direction(d) => {
                p.dir = Some(d);
                Sweep {
                    a: lo,
                    b: d,
                    c: hi,
                    d,
                    s_max: Real::INFINITY,
                    margin: MARGIN_ULPS * Real::EPSILON * magnitude,
                }
            }
        };
        if !(sweep.b.is_finite() && sweep.d.is_finite() && sweep.margin.is_finite()) {
            return ShadowPacket::default();
        }
        match bvh.leaves_meeting(&sweep, &mut p.leaves) {
            Some(count) => {
                (p.build, p.lo, p.hi, p.count) = (self.build, lo, hi, count);
                p.reach = origins.reach;
                p
            }
            None => ShadowPacket::default(),
        }
    }

    /// [`Geometry::occluded_hinted`], the same answer, for a lane of `packet`: a ray in the
    /// packet's volume tests the planes and the packet's leaves only; any other ray (or any
    /// ray of an unused packet, or of another geometry's) takes the single-ray path.
    #[inline]
    pub fn occluded_in(
        &self,
        packet: &ShadowPacket,
        from: &Hit,
        dir: Vec3,
        t_max: Real,
        hint: &mut OccluderHint,
    ) -> bool {
        if packet.build != self.build {
            return self.occluded_hinted(from, dir, t_max, hint);
        }
        // No primitive of the BVH meets the volume, and the only plane (if any) is the surface
        // the ray leaves, which it never tests: a ray in the volume meets nothing. This is the
        // usual case, answered without making the ray.
        let only_own_plane = match self.planes.as_slice() {
            [] => true,
            [(_, id)] => *id == from.prim,
            _ => false,
        };
        if packet.count == 0 && only_own_plane && packet.admits_hit(from, dir, t_max) {
            return false;
        }
        let Some(s) = self.shadow_ray(from, dir, t_max, true) else {
            return false;
        };
        if !packet.admits(&s) {
            return self.any_hit(&s, hint);
        }
        if self.plane_blocks(&s) {
            return true;
        }
        let Some(bvh) = &self.bvh else {
            return false;
        };
        let external = |id| self.external_t(id, &s.r);
        for &(first, meta) in &packet.leaves[..packet.count] {
            if bvh.leaf_any(first, meta, &s.r, s.t_max, s.skip, &external) != NO_SLOT {
                return true;
            }
        }
        false
    }
}
