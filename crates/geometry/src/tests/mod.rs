//! Crate tests: expected values are worked out by hand or by an independent f64 computation.

mod bvh_vs_brute;
mod camera;
mod lanes;
mod normals;
mod packets;
mod prim_table;
mod screen;
mod shadows;
mod shapes;
mod watertight;

use glam::{Affine3A, Vec3};

use crate::TriangleMesh;

/// xorshift64* — a tiny deterministic PRNG, so tests need no dependency.
pub(crate) struct Rng(u64);

impl Rng {
    pub(crate) fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in [0, 1).
    pub(crate) fn f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }

    /// Uniform in [lo, hi).
    pub(crate) fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.f32()
    }

    /// Uniform integer in [lo, hi].
    pub(crate) fn int(&mut self, lo: i32, hi: i32) -> i32 {
        lo + (self.next_u64() % (hi - lo + 1) as u64) as i32
    }

    pub(crate) fn vec_in_box(&mut self, lo: Vec3, hi: Vec3) -> Vec3 {
        Vec3::new(
            self.range(lo.x, hi.x),
            self.range(lo.y, hi.y),
            self.range(lo.z, hi.z),
        )
    }

    /// Uniform on the unit sphere.
    pub(crate) fn unit(&mut self) -> Vec3 {
        loop {
            let v = self.vec_in_box(Vec3::splat(-1.0), Vec3::splat(1.0));
            let l2 = v.length_squared();
            if l2 > 1e-4 && l2 <= 1.0 {
                return v / l2.sqrt();
            }
        }
    }
}

/// An icosphere of radius 1 at the origin, `subdivisions` times refined (closed, shared vertices).
pub(crate) fn icosphere(subdivisions: u32) -> TriangleMesh {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut positions: Vec<Vec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| Vec3::new(x, y, z).normalize())
    .collect();
    let mut indices: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions {
        let mut mid = std::collections::HashMap::new();
        let mut next = Vec::with_capacity(indices.len() * 4);
        let mut midpoint = |a: u32, b: u32, positions: &mut Vec<Vec3>| -> u32 {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                positions.push(((positions[a as usize] + positions[b as usize]) * 0.5).normalize());
                positions.len() as u32 - 1
            })
        };
        for [a, b, c] in indices {
            let ab = midpoint(a, b, &mut positions);
            let bc = midpoint(b, c, &mut positions);
            let ca = midpoint(c, a, &mut positions);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        indices = next;
    }
    TriangleMesh {
        positions,
        normals: None,
        indices,
    }
}

/// Every undirected edge of a mesh once.
pub(crate) fn edges(mesh: &TriangleMesh) -> Vec<(u32, u32)> {
    let mut e: Vec<(u32, u32)> = mesh
        .indices
        .iter()
        .flat_map(|&[a, b, c]| [(a, b), (b, c), (c, a)])
        .map(|(a, b)| (a.min(b), a.max(b)))
        .collect();
    e.sort_unstable();
    e.dedup();
    e
}

/// `p ↦ scale·p + offset`.
pub(crate) fn place(scale: f32, offset: Vec3) -> Affine3A {
    Affine3A::from_scale_rotation_translation(Vec3::splat(scale), glam::Quat::IDENTITY, offset)
}

#[test]
fn geometry_is_send_and_sync() {
    fn check<T: Send + Sync>() {}
    check::<crate::Geometry>();
    check::<crate::PinholeCamera>();
}

#[test]
fn icosphere_is_closed() {
    let m = icosphere(2);
    m.validate().unwrap();
    // Euler: V - E + F = 2, and every edge has two faces.
    let e = edges(&m);
    assert_eq!(
        m.positions.len() as i64 - e.len() as i64 + m.indices.len() as i64,
        2
    );
    assert_eq!(e.len() * 2, m.indices.len() * 3);
}

#[test]
fn memory_bytes_counts_every_table() {
    use crate::{Ellipsoid, GeometryBuilder, Plane, Sphere};
    let base = GeometryBuilder::new().build().memory_bytes();
    // Each kind alone: its own table plus one 8-byte PrimId entry per primitive, at least.
    let per_ellipsoid = std::mem::size_of::<(Ellipsoid, u32)>() + 8;
    let mut b = GeometryBuilder::new();
    for k in 0..100 {
        let s = Sphere::new(Vec3::new(3.0 * k as f32, 0.0, 0.0), 1.0);
        b.ellipsoid(Ellipsoid::new(
            s,
            Affine3A::from_scale(Vec3::new(1.0, 2.0, 3.0)),
        ));
    }
    assert!(b.build().memory_bytes() - base >= 100 * per_ellipsoid);
    let mut b = GeometryBuilder::new();
    for k in 0..100 {
        b.plane(Plane::new(Vec3::new(0.0, k as f32, 0.0), Vec3::Y));
    }
    let per_plane = std::mem::size_of::<(Plane, u32)>() + 8;
    assert!(b.build().memory_bytes() - base >= 100 * per_plane);
}

#[test]
fn build_times_are_parts_of_the_build() {
    use crate::GeometryBuilder;
    let mut b = GeometryBuilder::new();
    b.mesh(&icosphere(3), Affine3A::IDENTITY);
    let g = b.build();
    let t = g.build_times();
    // Measured inside the build: the BVH is a part of the whole, and it did take some time.
    assert!(
        t.bvh > std::time::Duration::ZERO && t.bvh <= t.total,
        "{t:?}"
    );
    // A clone is the same geometry, built once.
    assert_eq!(g.clone().build_times(), t);
}
