//! No ray slips between triangles sharing an edge or a vertex.

use std::collections::HashMap;

use glam::{Affine3A, Vec3};

use super::{edges, icosphere, place, Rng};
use crate::{Geometry, GeometryBuilder, Ray, TriangleMesh};

/// A closed cube [-1,1]³ with an n×n grid of triangle pairs per face, each vertex pushed radially by
/// a dyadic factor in [1 - 4/64, 1 + 4/64]: non-convex and non-planar, yet every coordinate is a
/// short dyadic number, so edge midpoints and the test rays below are exact in f32.
fn jittered_cube(n: i32, rng: &mut Rng) -> TriangleMesh {
    let mut ids: HashMap<[i32; 3], u32> = HashMap::new();
    let mut positions = Vec::new();
    let mut vertex = |g: [i32; 3], positions: &mut Vec<Vec3>, rng: &mut Rng| -> u32 {
        *ids.entry(g).or_insert_with(|| {
            let p = Vec3::new(g[0] as f32, g[1] as f32, g[2] as f32) * (2.0 / n as f32) - 1.0;
            let k = rng.int(-4, 4) as f32;
            positions.push(p * (1.0 + k / 64.0));
            positions.len() as u32 - 1
        })
    };
    let mut indices = Vec::new();
    for axis in 0..3 {
        let (b, c) = ((axis + 1) % 3, (axis + 2) % 3);
        for side in [0, n] {
            for u in 0..n {
                for v in 0..n {
                    let mut corner = |du: i32, dv: i32| {
                        let mut g = [0; 3];
                        g[axis] = side;
                        g[b] = u + du;
                        g[c] = v + dv;
                        vertex(g, &mut positions, rng)
                    };
                    let q = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)];
                    if (u + v) % 2 == 0 {
                        indices.extend([[q[0], q[1], q[2]], [q[0], q[2], q[3]]]);
                    } else {
                        indices.extend([[q[0], q[1], q[3]], [q[1], q[2], q[3]]]);
                    }
                }
            }
        }
    }
    TriangleMesh {
        positions,
        normals: None,
        indices,
    }
}

fn build(mesh: &TriangleMesh, xf: Affine3A) -> Geometry {
    let mut b = GeometryBuilder::new();
    b.mesh(mesh, xf);
    b.build()
}

#[test]
fn jittered_cube_is_closed() {
    let m = jittered_cube(4, &mut Rng::new(1));
    m.validate().unwrap();
    let e = edges(&m);
    assert_eq!(e.len() * 2, m.indices.len() * 3, "every edge has two faces");
    assert_eq!(
        m.positions.len() as i64 - e.len() as i64 + m.indices.len() as i64,
        2
    );
}

#[test]
fn rays_through_shared_edges_and_vertices_from_outside_never_miss() {
    let mut rng = Rng::new(2024);
    let mesh = jittered_cube(4, &mut rng);
    let g = build(&mesh, Affine3A::IDENTITY);
    let mut targets: Vec<Vec3> = edges(&mesh)
        .iter()
        .map(|&(a, b)| (mesh.positions[a as usize] + mesh.positions[b as usize]) * 0.5)
        .collect();
    targets.extend(&mesh.positions);
    let (mut misses, mut rays) = (0, 0);
    for &m in &targets {
        for _ in 0..32 {
            // Towards a point X near the centre (inside the mesh's kernel), so the ray enters the
            // solid exactly at M; it starts 8·|X - M| before M, well outside. All exact dyadics.
            let x = Vec3::new(
                rng.int(-2, 2) as f32,
                rng.int(-2, 2) as f32,
                rng.int(-2, 2) as f32,
            ) / 8.0;
            let d = x - m;
            let o = m - 8.0 * d;
            assert_eq!(o + 8.0 * d, m, "exact set-up");
            // Not unit length on purpose: keeps the ray exactly through M (at t = 8).
            let ray = Ray { origin: o, dir: d };
            for hit in [g.intersect(&ray), g.intersect_brute_force(&ray)] {
                rays += 1;
                match hit {
                    Some(h) if h.t <= 8.0 * (1.0 + 1e-5) => {}
                    _ => misses += 1,
                }
            }
        }
    }
    assert_eq!(misses, 0, "{misses} of {rays} rays slipped through");
    assert!(rays > 20_000);
}

#[test]
fn rays_from_inside_a_closed_mesh_always_hit() {
    let mesh = icosphere(3);
    let mut rng = Rng::new(77);
    let mut targets: Vec<Vec3> = edges(&mesh)
        .iter()
        .map(|&(a, b)| (mesh.positions[a as usize] + mesh.positions[b as usize]) * 0.5)
        .collect();
    targets.extend(&mesh.positions);
    for (scale, offset) in [
        (1.0, Vec3::ZERO),
        (1e-3, Vec3::new(0.5, -2.0, 3.0)),
        (1e3, Vec3::new(1e4, 2e4, -3e4)),
    ] {
        let xf = place(scale, offset);
        let g = build(&mesh, xf);
        let (mut misses, mut rays) = (0, 0);
        for &m in &targets {
            let target = xf.transform_point3(m);
            // From the centre and from random interior points, aimed at the edge or vertex.
            for k in 0..4 {
                let o = if k == 0 {
                    offset
                } else {
                    xf.transform_point3(rng.unit() * rng.range(0.0, 0.6))
                };
                let ray = Ray::new(o, target - o);
                for hit in [g.intersect(&ray), g.intersect_brute_force(&ray)] {
                    rays += 1;
                    if hit.is_none() {
                        misses += 1;
                    }
                }
            }
            // From outside, aimed just inside the edge or vertex.
            let o = xf.transform_point3(m * 3.0 + rng.unit() * 0.5);
            let ray = Ray::new(o, xf.transform_point3(m * (1.0 - 1e-4)) - o);
            for hit in [g.intersect(&ray), g.intersect_brute_force(&ray)] {
                rays += 1;
                if hit.is_none() {
                    misses += 1;
                }
            }
        }
        assert_eq!(
            misses, 0,
            "scale {scale}: {misses} of {rays} rays slipped through"
        );
    }
}
