//! The PrimId table the build sorts in parallel is the same for every thread count, and each
//! entry names its own primitive.

use glam::{Affine3A, Vec3};

use super::Rng;
use crate::{Ellipsoid, GeometryBuilder, Plane, Sphere, Triangle, TriangleMesh};

/// A builder of every kind of input, valid and not, over several chunks of the sort: spheres
/// (some of radius 0), planes (some of zero normal), ellipsoids (some singular), stand-alone
/// triangles (some degenerate) and a mesh whose faces are partly degenerate or out of range.
fn mixed_builder(seed: u64, n: usize) -> GeometryBuilder {
    let mut rng = Rng::new(seed);
    let mut b = GeometryBuilder::new();
    let point = |rng: &mut Rng| rng.vec_in_box(Vec3::splat(-10.0), Vec3::splat(10.0));
    let positions: Vec<Vec3> = (0..n / 2).map(|_| point(&mut rng)).collect();
    let indices: Vec<[u32; 3]> = (0..n / 2)
        .map(|i| match i % 11 {
            // Degenerate (a repeated corner) and out of range.
            0 => [i as u32, i as u32, (i + 1) as u32],
            1 => [0, 1, u32::MAX],
            _ => [0, 1, 2].map(|_| rng.int(0, (n / 2 - 1) as i32) as u32),
        })
        .collect();
    for i in 0..n / 2 {
        let c = point(&mut rng);
        match i % 5 {
            0 => {
                let radius = if i % 3 == 0 { 0.0 } else { 0.5 };
                b.sphere(Sphere { center: c, radius });
            }
            1 => {
                let normal = if i % 2 == 0 { Vec3::ZERO } else { Vec3::Y };
                b.plane(Plane { point: c, normal });
            }
            2 => {
                let scale = if i % 4 == 0 {
                    Vec3::new(1.0, 0.0, 1.0)
                } else {
                    Vec3::ONE
                };
                let map = Affine3A::from_scale_rotation_translation(scale, Default::default(), c);
                b.ellipsoid(Ellipsoid::new(
                    Sphere {
                        center: Vec3::ZERO,
                        radius: 0.3,
                    },
                    map,
                ));
            }
            _ => {
                let d = if i % 2 == 0 { Vec3::ZERO } else { Vec3::Z };
                b.triangle(Triangle::new(c, c + Vec3::X, c + Vec3::X * 2.0 + d));
            }
        }
        if i == n / 4 {
            let mesh = TriangleMesh {
                positions: positions.clone(),
                normals: None,
                indices: indices.clone(),
            };
            b.mesh(&mesh, Affine3A::IDENTITY);
        }
    }
    b
}

#[test]
fn the_prim_table_does_not_depend_on_the_thread_count() {
    // 100k inputs: several chunks of the sort, and enough for the parallel build's tasks.
    let builder = mixed_builder(5, 100_000);
    let tables: Vec<_> = [1, 2, 7]
        .map(|threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| builder.clone().build().prim_table())
        })
        .into();
    let kinds = |k: u8| tables[0].iter().filter(|e| e.0 == k).count();
    // Every kind is there, degenerate inputs included.
    assert!(
        (0..5).all(|k| kinds(k) > 1000),
        "{:?}",
        (0..5).map(kinds).collect::<Vec<_>>()
    );
    assert_eq!(tables[0], tables[1]);
    assert_eq!(tables[0], tables[2]);
}
