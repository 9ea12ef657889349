//! The acceleration structure over bounded primitives: an obvhs compressed wide BVH (CWBVH8) with
//! our own conservative node test.
//!
//! obvhs builds the tree; traversal goes through its `traverse!` macro (the engine of
//! `CwBvh::ray_traverse` / `ray_traverse_miss`) but with a node test of ours, because obvhs' own
//! test (a) culls every box closer than a fixed `t = 1e-4`, which breaks small scenes and contact
//! shadows, (b) turns a zero direction component into `±1/f32::EPSILON` (and takes -0.0 for a
//! positive direction), which culls rays lying in a box face, and (c) has no rounding slack, so a ray grazing a box edge can miss a triangle whose
//! edge it crosses. Ours is conservative: boxes are padded by a few ulps of the scene's magnitude
//! at build time (covering obvhs' quantisation rounding), slab distances use `(plane - o) · (1/d)`
//! with pbrt's `1 + 2γ3` slack on the far distance, and zero direction components use an exact
//! containment test instead of infinities.

use std::time::Duration;

use glam::{uvec2, BVec4A, UVec2, Vec3, Vec4};
use obvhs::{
    aabb::Aabb,
    cwbvh::{
        builder::build_cwbvh,
        node::{extract_byte64, CwBvhNode},
        CwBvh,
    },
    faststack::FastStack,
    BvhBuildParams,
};

use crate::shapes::{sphere_t, triangle_t, PreparedRay};
use crate::PrimId;

/// Box padding, in units of f32::EPSILON × the scene's largest coordinate magnitude (per axis).
/// obvhs' quantisation and our reconstruction of child boxes each round by at most ~2 ulps of the
/// scene magnitude; 16 leaves ample margin while staying at the f32 resolution of the scene.
const PAD_ULPS: f32 = 16.0;

/// Traversal stack capacity; a CWBVH8 of millions of primitives is ~10 levels deep. Checked at build.
const STACK_SIZE: usize = 64;

/// A primitive the BVH holds, copied in BVH leaf order so a leaf slot indexes it directly.
#[derive(Clone, Copy, Debug)]
pub(crate) enum BvhPrim {
    /// A non-degenerate triangle; `normals` as in the geometry's own table (so a hit can be
    /// completed from this copy, already in cache, without touching the PrimId-ordered table).
    Triangle {
        v: [Vec3; 3],
        id: PrimId,
        normals: u32,
    },
    /// A valid sphere.
    Sphere {
        center: Vec3,
        radius: f32,
        id: PrimId,
    },
}

impl BvhPrim {
    #[inline(always)]
    pub(crate) fn id(&self) -> PrimId {
        match *self {
            BvhPrim::Triangle { id, .. } | BvhPrim::Sphere { id, .. } => id,
        }
    }

    /// Distance along `r`, +inf on a miss: the very same tests as the brute-force path.
    #[inline(always)]
    pub(crate) fn t(&self, r: &PreparedRay) -> f32 {
        match self {
            BvhPrim::Triangle { v, .. } => triangle_t(r, v),
            BvhPrim::Sphere { center, radius, .. } => sphere_t(r, *center, *radius),
        }
    }

    fn bounds(&self) -> (Vec3, Vec3) {
        match *self {
            BvhPrim::Triangle { v, .. } => (v[0].min(v[1]).min(v[2]), v[0].max(v[1]).max(v[2])),
            BvhPrim::Sphere { center, radius, .. } => {
                (center - Vec3::splat(radius), center + Vec3::splat(radius))
            }
        }
    }
}

/// The BVH and its primitives in leaf order.
#[derive(Clone, Debug)]
pub(crate) struct Bvh {
    cw: CwBvh,
    prims: Vec<BvhPrim>,
}

/// Per-ray data of the node test.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BoxRay {
    o: Vec4x3,
    inv: Vec3,
    /// Axes whose direction component is zero (or so small its inverse overflows).
    zero: [bool; 3],
}

/// The origin splatted per axis, ready for 4-wide tests.
#[derive(Clone, Copy, Debug)]
struct Vec4x3 {
    x: Vec4,
    y: Vec4,
    z: Vec4,
}

impl BoxRay {
    pub(crate) fn new(r: &PreparedRay) -> BoxRay {
        let inv = r.d.recip();
        let zero = [!inv.x.is_finite(), !inv.y.is_finite(), !inv.z.is_finite()];
        // The inverse of a zero axis is never used, but keep it finite anyway.
        let inv = Vec3::select(inv.is_finite_mask(), inv, Vec3::ZERO);
        BoxRay {
            o: Vec4x3 {
                x: Vec4::splat(r.o.x),
                y: Vec4::splat(r.o.y),
                z: Vec4::splat(r.o.z),
            },
            inv,
            zero,
        }
    }
}

/// Fixed-capacity traversal stack with checked indexing (obvhs' `StackStack` silently overwrites
/// its top entry when full, which would drop subtrees).
struct Stack {
    data: [UVec2; STACK_SIZE],
    len: usize,
}

impl FastStack<UVec2> for Stack {
    #[inline(always)]
    fn push(&mut self, v: UVec2) {
        self.data[self.len] = v;
        self.len += 1;
    }
    #[inline(always)]
    fn pop_fast(&mut self) -> UVec2 {
        self.len -= 1;
        self.data[self.len]
    }
    #[inline(always)]
    fn pop(&mut self) -> Option<UVec2> {
        if self.len == 0 {
            None
        } else {
            Some(self.pop_fast())
        }
    }
    #[inline(always)]
    fn len(&self) -> usize {
        self.len
    }
    #[inline(always)]
    fn is_empty(&self) -> bool {
        self.len == 0
    }
    #[inline(always)]
    fn clear(&mut self) {
        self.len = 0;
    }
}

/// Traversal state with the fields obvhs' `traverse!` macro expects.
struct State {
    stack: Stack,
    current_group: UVec2,
    primitive_group: UVec2,
    oct_inv4: u32,
    primitive_id: u32,
    hitmask: u32,
}

impl State {
    #[inline(always)]
    fn new(bvh: &CwBvh, dir: Vec3) -> State {
        State {
            stack: Stack {
                data: [UVec2::ZERO; STACK_SIZE],
                len: 0,
            },
            current_group: if bvh.nodes.is_empty() {
                UVec2::ZERO
            } else {
                uvec2(0, 0x8000_0000)
            },
            primitive_group: UVec2::ZERO,
            // Same octant code as obvhs (it orders children front to back).
            oct_inv4: (if dir.x < 0.0 { 0 } else { 0x0404_0404 })
                | (if dir.y < 0.0 { 0 } else { 0x0202_0202 })
                | (if dir.z < 0.0 { 0 } else { 0x0101_0101 }),
            primitive_id: 0,
            hitmask: 0,
        }
    }
}

#[inline(always)]
fn q4(q: &[u8; 8], half: usize) -> Vec4 {
    let i = half * 4;
    Vec4::new(
        q[i] as f32,
        q[i + 1] as f32,
        q[i + 2] as f32,
        q[i + 3] as f32,
    )
}

/// Conservative ray/child-boxes test of one node: the hit mask obvhs' traversal expects.
#[inline(always)]
fn intersect_node(node: &CwBvhNode, r: &BoxRay, t_max: f32, oct_inv4: u32) -> u32 {
    // pbrt's 1 + 2γ3 (γ3 ≈ 1.5 ε): covers the rounding of (plane - o) * inv on both distances.
    const FAR_SLACK: f32 = 1.0 + 4.0 * f32::EPSILON;
    let e = node.compute_extent();
    let p = node.p;
    let (child_bits8, bit_index8) = node.get_child_and_index_bits(oct_inv4);
    let far_cap = Vec4::splat(t_max * FAR_SLACK);
    let axes = [
        (
            &node.child_min_x,
            &node.child_max_x,
            e.x,
            p.x,
            r.o.x,
            r.inv.x,
            r.zero[0],
        ),
        (
            &node.child_min_y,
            &node.child_max_y,
            e.y,
            p.y,
            r.o.y,
            r.inv.y,
            r.zero[1],
        ),
        (
            &node.child_min_z,
            &node.child_max_z,
            e.z,
            p.z,
            r.o.z,
            r.inv.z,
            r.zero[2],
        ),
    ];
    let mut hit_mask = 0u32;
    for half in 0..2 {
        let mut t_near = Vec4::ZERO;
        let mut t_far = far_cap;
        let mut inside = BVec4A::splat(true);
        for &(q_lo, q_hi, e, p, o, inv, zero) in &axes {
            // q * e is exact (e is a power of two); + p rounds by half an ulp, covered by the padding.
            let lo = q4(q_lo, half) * e + p;
            let hi = q4(q_hi, half) * e + p;
            if zero {
                // The ray never moves along this axis: the slab is all or nothing.
                inside &= lo.cmple(o) & hi.cmpge(o);
            } else {
                let t0 = (lo - o) * inv;
                let t1 = (hi - o) * inv;
                t_near = t_near.max(t0.min(t1));
                t_far = t_far.min(t0.max(t1) * FAR_SLACK);
            }
        }
        let mask = (t_near.cmple(t_far) & inside).bitmask();
        for j in 0..4 {
            if mask & (1 << j) != 0 {
                let child = half * 4 + j;
                hit_mask |= extract_byte64(child_bits8, child) << extract_byte64(bit_index8, child);
            }
        }
    }
    hit_mask
}

fn max_depth(cw: &CwBvh, node: usize, depth: usize) -> usize {
    let n = &cw.nodes[node];
    let mut deepest = depth;
    let mut k = 0;
    for slot in 0..8 {
        if n.imask & (1 << slot) != 0 {
            deepest = deepest.max(max_depth(cw, n.child_base_idx as usize + k, depth + 1));
            k += 1;
        }
    }
    deepest
}

impl Bvh {
    /// Builds over `prims`; None when there is nothing to bound.
    pub(crate) fn build(prims: Vec<BvhPrim>, params: BvhBuildParams) -> Option<Bvh> {
        if prims.is_empty() {
            return None;
        }
        let bounds: Vec<(Vec3, Vec3)> = prims.iter().map(BvhPrim::bounds).collect();
        let magnitude = bounds
            .iter()
            .fold(Vec3::ZERO, |m, (lo, hi)| m.max(lo.abs()).max(hi.abs()));
        // Relative to the scene, so no absolute epsilon; see PAD_ULPS.
        let pad = magnitude * (PAD_ULPS * f32::EPSILON);
        let boxes: Vec<Aabb> = bounds
            .iter()
            .map(|(lo, hi)| Aabb::new((*lo - pad).into(), (*hi + pad).into()))
            .collect();
        let cw = build_cwbvh(&boxes, params, &mut Duration::default());
        let prims = cw
            .primitive_indices
            .iter()
            .map(|&i| prims[i as usize])
            .collect();
        let depth = if cw.nodes.is_empty() {
            0
        } else {
            max_depth(&cw, 0, 1)
        };
        assert!(
            depth < STACK_SIZE,
            "BVH depth {depth} exceeds the traversal stack ({STACK_SIZE})"
        );
        Some(Bvh { cw, prims })
    }

    /// The primitive in leaf slot `slot`.
    pub(crate) fn prim(&self, slot: u32) -> &BvhPrim {
        &self.prims[slot as usize]
    }

    /// Lowers `(best_t, best_id)` to the nearest hit (ties: lowest PrimId, as brute force),
    /// setting `best_slot` to its leaf slot when it comes from here.
    #[inline]
    pub(crate) fn closest(
        &self,
        r: &PreparedRay,
        br: &BoxRay,
        best_t: &mut f32,
        best_id: &mut PrimId,
        best_slot: &mut u32,
    ) {
        let mut state = State::new(&self.cw, r.d);
        let mut node: &CwBvhNode;
        obvhs::traverse!(
            self.cw,
            node,
            state,
            intersect_node(node, br, *best_t, state.oct_inv4),
            {
                let prim = &self.prims[state.primitive_id as usize];
                let t = prim.t(r);
                if t <= *best_t && t < f32::INFINITY {
                    let id = prim.id();
                    if t < *best_t || id < *best_id {
                        *best_t = t;
                        *best_id = id;
                        *best_slot = state.primitive_id;
                    }
                }
            }
        );
    }

    /// Whether any primitive other than `skip` is hit with t < t_max; stops at the first one.
    #[inline]
    pub(crate) fn any(&self, r: &PreparedRay, br: &BoxRay, t_max: f32, skip: PrimId) -> bool {
        let mut state = State::new(&self.cw, r.d);
        let mut node: &CwBvhNode;
        let mut hit = false;
        'search: {
            obvhs::traverse!(
                self.cw,
                node,
                state,
                intersect_node(node, br, t_max, state.oct_inv4),
                {
                    let prim = &self.prims[state.primitive_id as usize];
                    if prim.id() != skip && prim.t(r) < t_max {
                        hit = true;
                        break 'search;
                    }
                }
            );
        }
        hit
    }

    /// Number of BVH nodes (for diagnostics).
    pub(crate) fn node_count(&self) -> usize {
        self.cw.nodes.len()
    }
}
