//! The scene's geometry: builder, nearest-hit and occlusion queries.

use std::ops::Range;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use super::{narrow3, narrow_mat3, real3, Affine, Mat3, Real, Vec3};

use rayon::prelude::*;

use super::bvh::{Best, Bvh, BvhPrim, NO_NORMALS, NO_PRIM, NO_SLOT, SPHERE_SLOT};
use super::float::{next_float_down, next_float_up};
use super::shapes::{
    has_face_normal, plane_hit, plane_t, sphere_hit, sphere_t, triangle_hit, triangle_intersect,
    triangle_t, PreparedRay,
};
use super::walk::BoxRay;
use super::{Ellipsoid, Hit, Plane, Ray, Sphere, Triangle};
use crate::{PrimId, TriangleMesh};

#[path = "inputs.rs"]
mod inputs;
use inputs::{set_slots, sort_inputs, Sorted};

/// Meshes with at least this many vertices or faces are placed in parallel (below it, a
/// parallel pass costs more than it saves).
const PARALLEL_MESH: usize = 16 * 1024;

/// Appends `f` of every item to `out`, in order; in parallel from [`PARALLEL_MESH`] items.
fn extend_mapped<T: Sync, U: Send>(
    out: &mut Vec<U>,
    items: &[T],
    f: impl Fn(&T) -> U + Sync + Send,
) {
    lumen_pages::reserve(out, items.len());
    if items.len() >= PARALLEL_MESH {
        out.par_extend(items.par_iter().map(f));
    } else {
        out.extend(items.iter().map(f));
    }
}

/// What a builder was given, in PrimId order: 20 bytes (f32), everything but spheres and mesh
/// faces kept out of line, so that a million-face mesh costs 20 MB here, not 80.
#[derive(Clone, Copy, Debug)]
enum Input {
    Sphere(Sphere),
    /// Index in `GeometryBuilder::planes`.
    Plane(u32),
    /// Index in `GeometryBuilder::ellipsoids`.
    Ellipsoid(u32),
    /// Index in `GeometryBuilder::triangles`.
    Triangle(u32),
    /// A mesh face: indices into `GeometryBuilder::positions` (and `vertex_normals`).
    Face([u32; 3]),
    /// A mesh face that could not be read (index out of range): kept for its PrimId, never hit.
    Invalid,
}

/// Collects primitives, then builds a [`Geometry`]. PrimIds are handed out in insertion order.
#[derive(Clone, Debug, Default)]
pub struct GeometryBuilder {
    inputs: Vec<Input>,
    planes: Vec<Plane>,
    ellipsoids: Vec<Ellipsoid>,
    triangles: Vec<Triangle>,
    /// Every mesh's vertices, placed.
    positions: Vec<Vec3>,
    /// Vertex normals aligned with `positions` (zero for meshes without any), or empty while
    /// no mesh has normals.
    vertex_normals: Vec<Vec3>,
}

impl GeometryBuilder {
    /// An empty builder.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of primitives added so far.
    pub fn prim_count(&self) -> usize {
        self.inputs.len()
    }

    fn push(&mut self, input: Input) -> PrimId {
        let id = PrimId::try_from(self.inputs.len()).expect("more than u32::MAX primitives");
        assert!(id != NO_PRIM, "more than u32::MAX - 1 primitives");
        self.inputs.push(input);
        id
    }

    /// Adds a sphere (one with a non-finite centre or radius ≤ 0 is kept but never hit).
    pub fn sphere(&mut self, s: Sphere) -> PrimId {
        self.push(Input::Sphere(s))
    }

    /// Adds a sphere placed by a general affine map: an ellipsoid, bounded by the BVH like the
    /// other primitives; a singular map makes a primitive that is never hit.
    pub fn ellipsoid(&mut self, e: Ellipsoid) -> PrimId {
        self.ellipsoids.push(e);
        self.push(Input::Ellipsoid((self.ellipsoids.len() - 1) as u32))
    }

    /// Adds an infinite plane (its normal is normalised; a zero or non-finite one is never hit).
    pub fn plane(&mut self, p: Plane) -> PrimId {
        self.planes.push(p);
        self.push(Input::Plane((self.planes.len() - 1) as u32))
    }

    /// Adds a triangle (a degenerate one keeps its PrimId but is never hit).
    pub fn triangle(&mut self, t: Triangle) -> PrimId {
        self.triangles.push(t);
        self.push(Input::Triangle((self.triangles.len() - 1) as u32))
    }

    /// Adds every face of `mesh` placed by `transform` (points by the affine map, normals by its inverse transpose, renormalised); returns the PrimIds of the faces, consecutive.
    ///
    /// A transform that mirrors (negative determinant) also swaps the winding of each face so that
    /// face normals keep pointing the way the transformed normals do. Faces with out-of-range
    /// indices (see [`TriangleMesh::validate`]) keep their PrimId but are never hit; vertex normals
    /// are ignored if their count does not match the positions.
    pub fn mesh(&mut self, mesh: &TriangleMesh, transform: Affine) -> Range<PrimId> {
        let place = |&p: &glam::Vec3| transform.transform_point3(real3(p));
        let normal_matrix: Mat3 = transform.matrix3.inverse().transpose();
        let mirror = transform.matrix3.determinant() < 0.0;
        self.placed_mesh(mesh, place, normal_matrix, mirror)
    }

    /// [`mesh`](Self::mesh) with the map in f64: each vertex is placed in f64 and rounded to
    /// this precision once, so a mesh placed far from the origin (or made relative to a far
    /// camera) keeps the shape its f32 object coordinates give it.
    pub fn mesh_f64(&mut self, mesh: &TriangleMesh, transform: glam::DAffine3) -> Range<PrimId> {
        let place = |&p: &glam::Vec3| narrow3(transform.transform_point3(p.as_dvec3()));
        let normal_matrix = narrow_mat3(transform.matrix3.inverse().transpose());
        let mirror = transform.matrix3.determinant() < 0.0;
        self.placed_mesh(mesh, place, normal_matrix, mirror)
    }

    /// Adds the faces of `mesh` with vertices placed by `place`, normals turned by `normal_matrix`.
    fn placed_mesh(
        &mut self,
        mesh: &TriangleMesh,
        place: impl Fn(&glam::Vec3) -> Vec3 + Sync + Send,
        normal_matrix: Mat3,
        mirror: bool,
    ) -> Range<PrimId> {
        let start = PrimId::try_from(self.inputs.len()).expect("more than u32::MAX primitives");
        let base = self.positions.len();
        // Faces index the shared vertex table with u32s: a mesh that would overflow it (over
        // 4G vertices in all) keeps its PrimIds but is never hit.
        let fits = u32::try_from(base + mesh.positions.len()).is_ok();
        if fits {
            extend_mapped(&mut self.positions, &mesh.positions, place);
            let normals = mesh
                .normals
                .as_ref()
                .filter(|n| n.len() == mesh.positions.len());
            if let Some(normals) = normals {
                // Earlier meshes without normals get zeros, which shade as no normals.
                self.vertex_normals.resize(base, Vec3::ZERO);
                let turn = |&n: &glam::Vec3| (normal_matrix * real3(n)).normalize_or_zero();
                extend_mapped(&mut self.vertex_normals, normals, turn);
            } else if !self.vertex_normals.is_empty() {
                self.vertex_normals.resize(self.positions.len(), Vec3::ZERO);
            }
        }
        let count = mesh.positions.len();
        // The check `push` makes per primitive, once for the whole mesh: an `end` that fits
        // u32 keeps the last PrimId below NO_PRIM.
        let end = PrimId::try_from(self.inputs.len() + mesh.indices.len())
            .expect("more than u32::MAX - 1 primitives");
        let face = |idx: &[u32; 3]| {
            let [a, mut b, mut c] = *idx;
            if mirror {
                std::mem::swap(&mut b, &mut c);
            }
            if !fits || a.max(b).max(c) as usize >= count {
                return Input::Invalid;
            }
            let at = |k: u32| (base + k as usize) as u32;
            Input::Face([at(a), at(b), at(c)])
        };
        extend_mapped(&mut self.inputs, &mesh.indices, face);
        start..end
    }

    /// Builds the geometry: the BVH over its spheres, triangles and ellipsoids (binned SAH,
    /// see `binned/`), planes beside it.
    pub fn build(self) -> Geometry {
        let start = Instant::now();
        let GeometryBuilder {
            inputs,
            planes: input_planes,
            ellipsoids: input_ellipsoids,
            triangles,
            positions,
            vertex_normals,
        } = self;
        let face = |idx: [u32; 3]| idx.map(|k| positions[k as usize]);
        // The f64 degeneracy test is the costly part of sorting the inputs: run it in parallel.
        let keep: Vec<bool> = inputs
            .par_iter()
            .map(|input| match *input {
                Input::Sphere(s) => s.is_valid(),
                Input::Face(idx) => has_face_normal(&face(idx)),
                Input::Triangle(k) => has_face_normal(&triangles[k as usize].v),
                Input::Ellipsoid(k) => input_ellipsoids[k as usize].is_valid(),
                Input::Plane(_) | Input::Invalid => true,
            })
            .collect();
        let Sorted {
            mut prims,
            planes,
            ellipsoids,
            bounded,
            kinds,
        } = sort_inputs(&inputs, &keep, &input_planes, &input_ellipsoids);
        drop(keep);
        // One table of vertex normals: the meshes' (aligned with `positions`), then three per
        // stand-alone triangle that has them.
        let mut normal_pool = vertex_normals;
        let mesh_normals = !normal_pool.is_empty();
        let triangle_normals: Vec<[u32; 3]> = triangles
            .iter()
            .map(|t| match t.normals {
                Some(n) => {
                    let at = normal_pool.len() as u32;
                    normal_pool.extend(n);
                    [at, at + 1, at + 2]
                }
                None => NO_NORMALS,
            })
            .collect();
        let prim_at = |i: usize| {
            let id = bounded[i];
            match inputs[id as usize] {
                Input::Face(idx) => BvhPrim::Triangle {
                    v: face(idx),
                    id,
                    normals: if mesh_normals { idx } else { NO_NORMALS },
                },
                Input::Triangle(k) => BvhPrim::Triangle {
                    v: triangles[k as usize].v,
                    id,
                    normals: triangle_normals[k as usize],
                },
                Input::Sphere(s) => BvhPrim::Sphere {
                    center: s.center,
                    radius: s.radius,
                    id,
                },
                Input::Ellipsoid(k) => {
                    let (lo, hi) = input_ellipsoids[k as usize].padded_bounds();
                    BvhPrim::External { lo, hi, id }
                }
                // `bounded` holds the PrimIds of spheres, triangles and ellipsoids only.
                _ => unreachable!("planes are not bounded"),
            }
        };
        let bvh_start = Instant::now();
        let bvh = Bvh::build(bounded.len(), kinds, prim_at, normal_pool);
        let bvh_time = bvh_start.elapsed();
        // Freeing the inputs (unmapping their pages) beside the PrimId table's slots; the
        // slots on this thread, so that their scratch table comes from this thread's arena.
        let inputs = (inputs, bounded, positions, triangles, triangle_normals);
        rayon::join(
            || {
                if let Some(bvh) = &bvh {
                    set_slots(&mut prims, bvh);
                }
            },
            || drop(inputs),
        );
        Geometry {
            bvh,
            prims,
            planes,
            ellipsoids,
            build: NEXT_BUILD.fetch_add(1, Ordering::Relaxed),
            times: BuildTimes {
                bvh: bvh_time,
                total: start.elapsed(),
            },
        }
    }
}

/// A primitive as stored, by PrimId: 8 bytes, the data itself being in the BVH leaves or the
/// plane and ellipsoid tables.
#[derive(Clone, Copy, Debug)]
enum Prim {
    /// Centre and radius are in the BVH, at this leaf slot.
    Sphere { slot: u32 },
    /// Index in `Geometry::planes`.
    Plane(u32),
    /// Index in `Geometry::ellipsoids`.
    Ellipsoid(u32),
    /// Vertices and normals are in the BVH, at this leaf slot.
    Triangle { slot: u32 },
    /// Never hit.
    Degenerate,
}

/// What screen binning (`screen.rs`) needs to know of a primitive besides its leaf slot.
#[derive(Clone, Copy, Debug)]
pub(super) enum BoundedKind<'a> {
    /// A triangle: its vertices are in its leaf slot.
    Triangle,
    /// A sphere: centre and radius are in its leaf slot.
    Sphere,
    /// An ellipsoid (an external primitive of the BVH).
    Ellipsoid(&'a Ellipsoid),
    /// A plane or a degenerate primitive: not in the BVH.
    Unbounded,
}

/// What `make_hit` needs of the primitive hit.
enum Surface<'a> {
    Sphere(Vec3, Real),
    Plane(Plane),
    Ellipsoid(&'a Ellipsoid),
    /// Vertices, the barycentrics of the hit and the vertex normals.
    Triangle([Vec3; 3], [Real; 3], Option<[Vec3; 3]>),
}

/// The primitive that last blocked a shadow ray, for [`Geometry::occluded_hinted`] to test
/// first: a leaf slot of the BVH of the geometry build that found it (the default names none).
/// A hint from another build is ignored, because its slot could hold another kind of
/// primitive there.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OccluderHint {
    /// [`Geometry::build`] number of the geometry the slot belongs to.
    pub(crate) build: u64,
    /// The leaf slot (with `SPHERE_SLOT` for a sphere).
    pub(crate) slot: u32,
}

impl Default for OccluderHint {
    fn default() -> OccluderHint {
        OccluderHint {
            build: NO_BUILD,
            slot: NO_SLOT,
        }
    }
}

/// No geometry build has this number (builds count from 1).
const NO_BUILD: u64 = 0;

/// The number the next geometry build gets.
static NEXT_BUILD: AtomicU64 = AtomicU64::new(1);

/// Spheres, planes and triangles with a BVH over the bounded ones; immutable, `Send + Sync`.
#[derive(Clone)]
pub struct Geometry {
    prims: Vec<Prim>,
    /// Infinite planes cannot be bounded, so they are tested in a loop beside the BVH.
    pub(super) planes: Vec<(Plane, PrimId)>,
    /// Ellipsoids: the BVH bounds them as external primitives (by PrimId), their data is here.
    ellipsoids: Vec<(Ellipsoid, PrimId)>,
    pub(super) bvh: Option<Bvh>,
    /// This build's number (clones share it, and their contents): what hints are checked against.
    pub(super) build: u64,
    times: BuildTimes,
}

/// How long [`GeometryBuilder::build`] took, and its BVH part (for benchmarks).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BuildTimes {
    /// The BVH: the binned-SAH build of the 8-wide nodes, and the primitives written in leaf
    /// order.
    pub bvh: Duration,
    /// The whole build: also the degeneracy test of every input and the PrimId table.
    pub total: Duration,
}

impl std::fmt::Debug for Geometry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Geometry")
            .field("prims", &self.prims.len())
            .field("planes", &self.planes.len())
            .field("bvh_nodes", &self.bvh.as_ref().map_or(0, Bvh::node_count))
            .finish()
    }
}

/// pbrt-v4's OffsetRayOrigin: moves `p` along ±`n` (the side `dir` leaves to) just past its error
/// box, then one more ulp away, so a ray from there cannot re-hit the surface `p` came from.
#[inline]
fn offset_ray_origin(p: Vec3, error: Vec3, n: Vec3, dir: Vec3) -> Vec3 {
    let d = n.abs().dot(error);
    let mut offset = d * n;
    if dir.dot(n) < 0.0 {
        offset = -offset;
    }
    let mut po = p + offset;
    for i in 0..3 {
        if offset[i] > 0.0 {
            po[i] = next_float_up(po[i]);
        } else if offset[i] < 0.0 {
            po[i] = next_float_down(po[i]);
        }
    }
    po
}

/// A shadow ray ready to test: prepared ray, shortened t_max, primitive to ignore.
pub(super) struct ShadowRay {
    pub(super) r: PreparedRay,
    pub(super) t_max: Real,
    pub(super) skip: PrimId,
}

#[cfg(test)]
impl Geometry {
    /// For tests: the PrimId table as (kind: 0 sphere, 1 plane, 2 ellipsoid, 3 triangle,
    /// 4 degenerate; slot or index), each entry checked to name its own PrimId.
    #[allow(dead_code)] // used by the f32 tests only
    pub(crate) fn prim_table(&self) -> Vec<(u8, u32)> {
        let slot_id = |slot: u32| self.bvh.as_ref().map(|b| b.prim(slot).id);
        (self.prims.iter().enumerate())
            .map(|(id, prim)| {
                let (entry, named) = match *prim {
                    Prim::Sphere { slot } => ((0, slot), slot_id(slot)),
                    Prim::Plane(k) => ((1, k), Some(self.planes[k as usize].1)),
                    Prim::Ellipsoid(k) => ((2, k), Some(self.ellipsoids[k as usize].1)),
                    Prim::Triangle { slot } => ((3, slot), slot_id(slot)),
                    Prim::Degenerate => ((4, 0), Some(id as PrimId)),
                };
                assert_eq!(named, Some(id as PrimId), "entry {entry:?}");
                entry
            })
            .collect()
    }
}

impl Geometry {
    /// Heap bytes held by the primitive tables and the BVH (for memory reports).
    pub fn memory_bytes(&self) -> usize {
        self.prims.capacity() * std::mem::size_of::<Prim>()
            + self.planes.capacity() * std::mem::size_of::<(Plane, PrimId)>()
            + self.ellipsoids.capacity() * std::mem::size_of::<(Ellipsoid, PrimId)>()
            + self.bvh.as_ref().map_or(0, Bvh::memory_bytes)
    }

    /// How long this geometry's build took.
    pub fn build_times(&self) -> BuildTimes {
        self.times
    }

    /// Number of primitives, degenerate ones included (PrimIds are `0..prim_count()`).
    pub fn prim_count(&self) -> usize {
        self.prims.len()
    }

    /// Number of triangles, degenerate ones included (one pass over the primitives).
    pub fn triangle_count(&self) -> usize {
        let triangle = |p: &&Prim| matches!(p, Prim::Triangle { .. });
        self.prims.iter().filter(triangle).count()
    }

    /// Nearest hit with t > 0 (t in (0, inf)).
    ///
    /// Ties in t go to the lowest PrimId, so the result does not depend on traversal order.
    pub fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let r = PreparedRay::new(ray.origin, ray.dir)?;
        let best = self.nearest_best(&r);
        self.finish(&r, best)
    }

    /// The nearest primitive along `r`: the planes, then the tree.
    pub(super) fn nearest_best(&self, r: &PreparedRay) -> Best {
        let mut best = Best::NONE;
        for (p, id) in &self.planes {
            best.consider(plane_t(r, p.point, p.normal), *id, NO_SLOT);
        }
        if let Some(bvh) = &self.bvh {
            bvh.closest(r, &BoxRay::new(r), &mut best, |id| self.external_t(id, r));
        }
        best
    }

    /// Same as intersect, by testing every primitive (reference for tests).
    // Hidden from the docs: a test and benchmark reference (linear in the primitive count), not
    // part of the stable API; the workspace's tests and tools call it from outside the crate.
    #[doc(hidden)]
    pub fn intersect_brute_force(&self, ray: &Ray) -> Option<Hit> {
        let r = PreparedRay::new(ray.origin, ray.dir)?;
        let mut best = Best::NONE;
        for (id, prim) in self.prims.iter().enumerate() {
            let id = id as PrimId;
            match (prim, &self.bvh) {
                (Prim::Triangle { slot }, Some(bvh)) => {
                    best.consider_triangle(triangle_intersect(&r, &bvh.triangle(*slot)), id, *slot)
                }
                (Prim::Sphere { slot }, _) => {
                    best.consider(self.prim_t(prim, &r), id, *slot | SPHERE_SLOT)
                }
                _ => best.consider(self.prim_t(prim, &r), id, NO_SLOT),
            }
        }
        self.finish(&r, best)
    }

    /// For tests: the raw nearest hit (t, PrimId, leaf slot, barycentrics) of `ray` and the
    /// any-hit slot of its segment to `t_max`, each by the octant walk and by the generic walk,
    /// in the AVX2 build (when the CPU has it) and in the baseline one: four of each.
    #[cfg(test)]
    #[allow(dead_code)] // used by the f32 tests only
    pub(crate) fn walks(
        &self,
        ray: &Ray,
        t_max: Real,
    ) -> Option<[(super::packet::RawHit, u32); 4]> {
        let r = PreparedRay::new(ray.origin, ray.dir)?;
        let bvh = self.bvh.as_ref()?;
        let br = BoxRay::new(&r);
        let ext = |id| self.external_t(id, &r);
        let run = |narrow: bool, generic: bool| {
            lumen_wide::set_baseline(narrow);
            let mut best = Best::NONE;
            let slot = if generic {
                bvh.closest_generic(&r, &br, &mut best, ext);
                bvh.any_generic(&r, &br, t_max, NO_PRIM, ext)
            } else {
                bvh.closest(&r, &br, &mut best, ext);
                bvh.any(&r, &br, t_max, NO_PRIM, ext)
            };
            lumen_wide::set_baseline(false);
            ((best.t, best.id, best.slot, best.bary), slot)
        };
        Some([
            run(false, false),
            run(true, false),
            run(false, true),
            run(true, true),
        ])
    }

    /// For tests: the BVH's [`Bvh::census`].
    #[cfg(test)]
    #[allow(dead_code)] // used by the f32 tests only
    pub(crate) fn census(&self) -> Option<([usize; 5], usize, usize)> {
        self.bvh.as_ref().map(Bvh::census)
    }

    /// The kind of primitive `id` (see [`BoundedKind`]).
    pub(super) fn bounded_kind(&self, id: PrimId) -> BoundedKind<'_> {
        match self.prims.get(id as usize) {
            Some(Prim::Triangle { .. }) => BoundedKind::Triangle,
            Some(Prim::Sphere { .. }) => BoundedKind::Sphere,
            Some(Prim::Ellipsoid(i)) => BoundedKind::Ellipsoid(&self.ellipsoids[*i as usize].0),
            _ => BoundedKind::Unbounded,
        }
    }

    /// Distance to the BVH's external primitive `id` (an ellipsoid), +inf on a miss: the
    /// brute-force test by PrimId, so both paths agree bit for bit.
    #[inline]
    pub(super) fn external_t(&self, id: PrimId, r: &PreparedRay) -> Real {
        self.prims
            .get(id as usize)
            .map_or(Real::INFINITY, |prim| self.prim_t(prim, r))
    }

    /// Distance to a primitive by PrimId order (brute force), +inf on a miss.
    #[inline(always)]
    fn prim_t(&self, prim: &Prim, r: &PreparedRay) -> Real {
        match prim {
            Prim::Sphere { slot } => match &self.bvh {
                Some(bvh) => {
                    let (c, radius) = bvh.sphere(*slot);
                    sphere_t(r, c, radius)
                }
                None => Real::INFINITY,
            },
            Prim::Plane(i) => {
                let p = &self.planes[*i as usize].0;
                plane_t(r, p.point, p.normal)
            }
            Prim::Ellipsoid(i) => self.ellipsoids[*i as usize].0.t(r),
            Prim::Triangle { slot } => match &self.bvh {
                Some(bvh) => triangle_t(r, &bvh.prim(*slot).v),
                None => Real::INFINITY,
            },
            Prim::Degenerate => Real::INFINITY,
        }
    }

    /// The hit record of the winner, if any.
    #[inline]
    pub(super) fn finish(&self, r: &PreparedRay, best: Best) -> Option<Hit> {
        if best.id == NO_PRIM {
            return None;
        }
        // A BVH hit is completed from its leaf slot (just read, so in cache) rather than from
        // the PrimId-ordered table, whose entry is a cache miss for most mesh hits.
        let surface = match &self.bvh {
            Some(bvh) if best.slot != NO_SLOT => {
                let slot = best.slot & !SPHERE_SLOT;
                if best.slot & SPHERE_SLOT != 0 {
                    let (c, radius) = bvh.sphere(slot);
                    Surface::Sphere(c, radius)
                } else {
                    Surface::Triangle(bvh.triangle(slot), best.bary, bvh.normals(slot))
                }
            }
            _ => match &self.prims[best.id as usize] {
                Prim::Plane(i) => Surface::Plane(self.planes[*i as usize].0),
                Prim::Ellipsoid(i) => Surface::Ellipsoid(&self.ellipsoids[*i as usize].0),
                Prim::Sphere { .. } | Prim::Triangle { .. } | Prim::Degenerate => {
                    unreachable!(
                        "spheres and triangles have slots; degenerate primitives are never hit"
                    )
                }
            },
        };
        Some(self.make_hit(r, best.t, best.id, surface))
    }

    /// Is any primitive crossing the segment that leaves the surface at `from` in unit direction `dir`, up to distance `t_max` measured from `from.point` (Real::INFINITY for a directional light)? Never reports the surface `from` itself ("shadow acne") at any scale.
    ///
    /// How, without any fixed epsilon: the ray starts at `from.point` pushed along
    /// ±`from.geometric_normal` by the hit's own error bound (`from.error`, pbrt's
    /// OffsetRayOrigin) plus one ulp, and `t_max` is shortened by that shift so the segment's end is
    /// not overshot. The bound is relative to the coordinates, so this holds at any scale, and it is
    /// as small as the arithmetic allows, so small gaps and contact shadows survive. Moreover a plane
    /// or triangle cannot block a ray leaving its own surface, and a sphere cannot block one leaving
    /// it outwards (it is convex), so `from.prim` is skipped in those cases; a ray leaving a sphere
    /// inwards still hits its far side. If the segment ends on a surface (an area light), pass a
    /// `t_max` slightly short of it.
    pub fn occluded(&self, from: &Hit, dir: Vec3, t_max: Real) -> bool {
        self.occluded_hinted(from, dir, t_max, &mut OccluderHint::default())
    }

    /// [`Geometry::occluded`], trying the primitive named by `hint` before any traversal, and
    /// setting `hint` to the blocker found (to none when nothing blocks). The answer is the same whatever the hint holds (a
    /// stale one costs one primitive test, one from another build is ignored); what it saves is
    /// the search when neighbouring shadow rays towards one light are blocked by the same
    /// primitive, as they mostly are. Keep one hint per light.
    pub fn occluded_hinted(
        &self,
        from: &Hit,
        dir: Vec3,
        t_max: Real,
        hint: &mut OccluderHint,
    ) -> bool {
        let Some(s) = self.shadow_ray(from, dir, t_max, true) else {
            return false;
        };
        self.any_hit(&s, hint)
    }

    /// Same as occluded, by testing every primitive (reference for tests).
    // Hidden from the docs: a test and benchmark reference (linear in the primitive count), not
    // part of the stable API; the workspace's tests and tools call it from outside the crate.
    #[doc(hidden)]
    pub fn occluded_brute_force(&self, from: &Hit, dir: Vec3, t_max: Real) -> bool {
        let Some(s) = self.shadow_ray(from, dir, t_max, true) else {
            return false;
        };
        self.any_hit_brute_force(&s)
    }

    /// Whether a plane (other than the one the ray leaves) blocks `s`.
    pub(super) fn plane_blocks(&self, s: &ShadowRay) -> bool {
        (self.planes.iter())
            .any(|(p, id)| *id != s.skip && plane_t(&s.r, p.point, p.normal) < s.t_max)
    }

    pub(super) fn any_hit(&self, s: &ShadowRay, hint: &mut OccluderHint) -> bool {
        if self.plane_blocks(s) {
            return true;
        }
        let Some(bvh) = &self.bvh else {
            return false;
        };
        let external = |id| self.external_t(id, &s.r);
        if hint.build == self.build && bvh.slot_blocks(hint.slot, &s.r, s.t_max, s.skip, external) {
            return true;
        }
        let slot = bvh.any(&s.r, &BoxRay::new(&s.r), s.t_max, s.skip, external);
        // Nothing blocked: forget the hint, which the next rays towards this light would
        // otherwise each test in vain while they run through lit surface.
        *hint = if slot == NO_SLOT {
            OccluderHint::default()
        } else {
            OccluderHint {
                build: self.build,
                slot,
            }
        };
        slot != NO_SLOT
    }

    fn any_hit_brute_force(&self, s: &ShadowRay) -> bool {
        self.prims
            .iter()
            .enumerate()
            .any(|(id, prim)| id as PrimId != s.skip && self.prim_t(prim, &s.r) < s.t_max)
    }

    /// Occlusion query without skipping `from.prim`: checks that the offset alone avoids acne.
    #[cfg(test)]
    #[allow(dead_code)] // used by the f32 tests only
    pub(crate) fn occluded_without_self_skip(&self, from: &Hit, dir: Vec3, t_max: Real) -> bool {
        self.shadow_ray(from, dir, t_max, false)
            .is_some_and(|s| self.any_hit(&s, &mut OccluderHint::default()))
    }

    #[inline(always)]
    pub(super) fn shadow_ray(
        &self,
        from: &Hit,
        dir: Vec3,
        t_max: Real,
        skip_self: bool,
    ) -> Option<ShadowRay> {
        if !(t_max > 0.0) {
            return None;
        }
        let origin = offset_ray_origin(from.point, from.error, from.geometric_normal, dir);
        let t_max = t_max - (origin - from.point).length();
        if !(t_max > 0.0) {
            return None;
        }
        let r = PreparedRay::new(origin, dir)?;
        let skip = match self.prims.get(from.prim as usize) {
            _ if !skip_self => NO_PRIM,
            Some(Prim::Plane(_) | Prim::Triangle { .. }) => from.prim,
            Some(Prim::Sphere { slot })
                if self
                    .leaf_sphere_centre(*slot)
                    .is_some_and(|c| (from.point - c).dot(dir) >= 0.0) =>
            {
                from.prim
            }
            // Convex too: a ray leaving outwards cannot meet it again.
            Some(Prim::Ellipsoid(_)) if from.geometric_normal.dot(dir) >= 0.0 => from.prim,
            _ => NO_PRIM,
        };
        Some(ShadowRay { r, t_max, skip })
    }

    /// The centre of the sphere in leaf slot `slot`.
    fn leaf_sphere_centre(&self, slot: u32) -> Option<Vec3> {
        self.bvh.as_ref().map(|bvh| bvh.sphere(slot).0)
    }

    #[inline]
    fn make_hit(&self, r: &PreparedRay, t: Real, id: PrimId, surface: Surface<'_>) -> Hit {
        let (point, normal, geometric_normal, error) = match surface {
            Surface::Sphere(center, radius) => {
                let (point, n, error) = sphere_hit(r, t, center, radius);
                (point, n, n, error)
            }
            Surface::Plane(p) => {
                let (point, error) = plane_hit(r, t, p.point, p.normal);
                (point, p.normal, p.normal, error)
            }
            Surface::Ellipsoid(e) => {
                let (point, n, error) = e.hit(r, t);
                (point, n, n, error)
            }
            Surface::Triangle(v, bary, normals) => triangle_hit(bary, &v, normals.as_ref()),
        };
        Hit {
            t,
            prim: id,
            point,
            normal,
            geometric_normal,
            error,
        }
    }
}
