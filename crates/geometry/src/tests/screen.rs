//! Screen binning must answer every camera ray with the tree's hit, bit for bit (the same
//! primitive, distance, barycentrics and hit record), and build the same bins for any number
//! of threads.

use glam::{Affine3A, DAffine3, DVec3};

use super::{icosphere, Rng};

/// The f32 affine map as the f32 builder takes it.
fn same(a: Affine3A) -> Affine3A {
    a
}

/// The sample positions inside a pixel of every sampling mode: the centre, and the cell
/// centres of the `a × b` grids that `--spp` 2, 3, 4, 6, 9 and 16 (and adaptive refinement,
/// which uses the same grids) make, plus the pixel's corner.
fn pixel_offsets() -> Vec<(f32, f32)> {
    let mut out = vec![(0.5, 0.5), (0.0, 0.0)];
    for (a, b) in [(1u32, 2u32), (1, 3), (2, 2), (2, 3), (3, 3), (4, 4)] {
        for r in 0..a {
            for c in 0..b {
                out.push(((c as f32 + 0.5) / b as f32, (r as f32 + 0.5) / a as f32));
            }
        }
    }
    out
}

macro_rules! suite {
    ($name:ident, $p:ident, $affine:path) => {
        mod $name {
            use super::*;
            use crate::$p::{
                Ellipsoid, Geometry, GeometryBuilder, PinholeCamera, Plane, Real, ScreenBins,
                Sphere, Triangle, Vec3,
            };

            fn real3(p: DVec3) -> Vec3 {
                Vec3::new(p.x as Real, p.y as Real, p.z as Real)
            }

            /// Meshes with shared edges (one closed, for eyes inside it), a ground quad far wider
            /// than any image, a grid of small quads, random triangles from tiny to large (the
            /// large ones crossing the eye plane of most cameras), spheres, ellipsoids and a
            /// plane, all around `at`.
            fn scene(rng: &mut Rng, at: DVec3) -> Geometry {
                let mut b = GeometryBuilder::new();
                b.mesh_f64(&icosphere(3), DAffine3::from_translation(at));
                let small = DAffine3::from_scale_rotation_translation(
                    DVec3::splat(0.3),
                    glam::DQuat::IDENTITY,
                    at + DVec3::new(2.0, 0.2, -0.5),
                );
                b.mesh_f64(&icosphere(1), small);
                let g = |x: f64, z: f64| real3(at + DVec3::new(x, -1.5, z));
                b.triangle(Triangle::new(g(-1e3, -1e3), g(1e3, -1e3), g(1e3, 1e3)));
                b.triangle(Triangle::new(g(-1e3, -1e3), g(1e3, 1e3), g(-1e3, 1e3)));
                // A grid of quads split along their diagonals, in the plane z = -3.
                for i in 0..12 {
                    for j in 0..12 {
                        let p = |di: i32, dj: i32| {
                            let (x, y) = (i + di - 6, j + dj - 6);
                            real3(at + DVec3::new(x as f64 * 0.25, y as f64 * 0.25, -3.0))
                        };
                        b.triangle(Triangle::new(p(0, 0), p(1, 0), p(1, 1)));
                        b.triangle(Triangle::new(p(0, 0), p(1, 1), p(0, 1)));
                    }
                }
                let at32 = at.as_vec3();
                let near = |rng: &mut Rng, r: f32| {
                    let c = rng.vec_in_box(glam::Vec3::splat(-r), glam::Vec3::splat(r));
                    real3(at + c.as_dvec3())
                };
                for k in 0..340 {
                    let c = near(rng, 4.0);
                    let size = if k < 300 {
                        10f32.powf(rng.range(-2.5, 0.7))
                    } else {
                        rng.range(5.0, 30.0)
                    };
                    let mut corner = || c + real3((rng.unit() * size).as_dvec3());
                    b.triangle(Triangle::new(corner(), corner(), corner()));
                }
                for _ in 0..60 {
                    let c = near(rng, 4.0);
                    b.sphere(Sphere::new(c, 10f32.powf(rng.range(-2.0, -0.3)) as Real));
                }
                for _ in 0..10 {
                    let c = rng.vec_in_box(glam::Vec3::splat(-4.0), glam::Vec3::splat(4.0));
                    let turn = glam::Quat::from_axis_angle(rng.unit(), rng.range(0.0, 3.0));
                    let scale = glam::Vec3::new(rng.range(0.05, 0.6), 0.3, rng.range(0.1, 0.5));
                    let m = Affine3A::from_scale_rotation_translation(scale, turn, c + at32);
                    b.ellipsoid(Ellipsoid::new(Sphere::new(Vec3::ZERO, 1.0), $affine(m)));
                }
                b.plane(Plane::new(
                    real3(at + DVec3::new(0.0, -3.0, 0.0)),
                    Vec3::new(0.05, 1.0, 0.02),
                ));
                b.build()
            }

            /// A random camera of kind `k % 4`: eye inside the closed mesh, anywhere around the
            /// scene, grazing the ground, or just outside the closed mesh.
            fn camera(rng: &mut Rng, at: DVec3, k: u32) -> PinholeCamera {
                let eye = match k % 4 {
                    0 => rng.unit() * rng.range(0.0, 0.6),
                    1 => rng.vec_in_box(glam::Vec3::splat(-6.0), glam::Vec3::splat(6.0)),
                    2 => glam::Vec3::new(
                        rng.range(-3.0, 3.0),
                        -1.5 + 10f32.powf(rng.range(-3.0, -1.0)),
                        rng.range(2.0, 6.0),
                    ),
                    _ => rng.unit() * rng.range(1.0001, 1.02),
                };
                let look = match k % 4 {
                    2 => eye + glam::Vec3::new(rng.range(-1.0, 1.0), rng.range(-0.02, 0.01), -1.0),
                    _ => eye + rng.unit(),
                };
                let fov = [0.5, 10.0, 40.0, 75.0, 120.0, 170.0][rng.int(0, 5) as usize];
                let (w, h) = if k == 5 {
                    (160, 90)
                } else {
                    (rng.int(1, 40) as u32, rng.int(1, 28) as u32)
                };
                let up = if k % 3 == 0 {
                    rng.unit()
                } else {
                    glam::Vec3::Y
                };
                let eye = real3(at + eye.as_dvec3());
                let look = real3(at + look.as_dvec3());
                PinholeCamera::new(eye, look, real3(up.as_dvec3()), fov as Real, w, h)
                    .or_else(|_| PinholeCamera::new(eye, look, Vec3::Z, fov as Real, w, h))
                    .expect("a camera")
            }

            /// Compares bins and tree at every sample position of every pixel; returns (rays,
            /// hits).
            fn compare(g: &Geometry, cam: &PinholeCamera) -> (usize, usize) {
                let rows: Vec<u32> = (0..cam.height()).collect();
                let bins = ScreenBins::build(g, cam, &rows);
                let (mut rays, mut hits) = (0, 0);
                for j in 0..cam.height() {
                    for i in 0..cam.width() {
                        for &(dx, dy) in &pixel_offsets() {
                            let (x, y) = (i as Real + dx as Real, j as Real + dy as Real);
                            let Some([binned, tree]) = bins.winners(g, x, y) else {
                                panic!("bins do not cover ({x}, {y})");
                            };
                            // Barycentrics are a triangle winner's only (a sphere or plane
                            // leaves what an earlier candidate left there).
                            let bits = |(t, id, slot, bary): (Real, u32, u32, [Real; 3])| {
                                let triangle = slot & (1 << 31) == 0 && slot != u32::MAX;
                                let bary = if triangle { bary } else { [0.0; 3] };
                                (t.to_bits(), id, slot, bary.map(Real::to_bits))
                            };
                            assert_eq!(bits(binned), bits(tree), "{cam:?} at ({x}, {y})");
                            let (ray, hit) = bins.cast(g, x, y);
                            assert_eq!(ray, cam.ray_at(x, y));
                            let want = g.intersect(&ray);
                            assert_eq!(format!("{hit:?}"), format!("{want:?}"));
                            rays += 1;
                            hits += hit.is_some() as usize;
                        }
                    }
                }
                (rays, hits)
            }

            fn random_cameras(at: DVec3, seed: u64) {
                let mut rng = Rng::new(seed);
                let g = scene(&mut rng, at);
                let (mut rays, mut hits) = (0, 0);
                for k in 0..16 {
                    let cam = camera(&mut rng, at, k);
                    let (r, h) = compare(&g, &cam);
                    rays += r;
                    hits += h;
                }
                // Most rays hit something (the ground, the meshes, the plane).
                assert!(hits > rays / 2, "{hits} of {rays}");
            }

            #[test]
            fn binned_camera_rays_hit_what_the_tree_hits() {
                random_cameras(DVec3::ZERO, 1);
            }

            #[test]
            fn binned_camera_rays_hit_what_the_tree_hits_far_from_the_origin() {
                random_cameras(DVec3::new(1e6, -1e6, 5e5), 2);
            }

            #[test]
            fn rows_not_built_for_take_the_tree() {
                let mut rng = Rng::new(3);
                let g = scene(&mut rng, DVec3::ZERO);
                let eye = Vec3::new(0.0, 0.5, 5.0);
                let cam = PinholeCamera::new(eye, Vec3::ZERO, Vec3::Y, 50.0, 40, 30).unwrap();
                let bins = ScreenBins::build(&g, &cam, &[3, 29]);
                // Tile rows 0 and 3 were built; a ray in row 12 (tile row 1) takes the tree.
                assert!(bins.winners(&g, 7.5, 3.5).is_some());
                assert!(bins.winners(&g, 7.5, 29.5).is_some());
                assert!(bins.winners(&g, 7.5, 12.5).is_none());
                let (ray, hit) = bins.cast(&g, 7.5, 12.5);
                assert_eq!(format!("{hit:?}"), format!("{:?}", g.intersect(&ray)));
                // Another geometry: the tree, always.
                let other = scene(&mut rng, DVec3::ZERO);
                assert!(bins.winners(&other, 7.5, 3.5).is_none());
            }

            #[test]
            fn bins_are_the_same_for_any_thread_count() {
                let mut b = GeometryBuilder::new();
                // 81,920 triangles: several build chunks.
                b.mesh_f64(&icosphere(6), DAffine3::IDENTITY);
                for k in 0..200 {
                    let c = Vec3::new((k % 20) as Real * 0.3 - 3.0, -1.0, (k / 20) as Real * -0.3);
                    b.sphere(Sphere::new(c, if k % 50 == 0 { 0.5 } else { 0.1 }));
                }
                b.triangle(Triangle::new(
                    Vec3::new(-1e3, -1.5, -1e3),
                    Vec3::new(1e3, -1.5, -1e3),
                    Vec3::new(0.0, -1.5, 1e3),
                ));
                let g = b.build();
                let eye = Vec3::new(0.3, 0.4, 3.0);
                let cam = PinholeCamera::new(eye, Vec3::ZERO, Vec3::Y, 60.0, 333, 197).unwrap();
                let rows: Vec<u32> = (0..cam.height()).collect();
                let in_pool = |n: usize| {
                    let pool = rayon::ThreadPoolBuilder::new()
                        .num_threads(n)
                        .build()
                        .unwrap();
                    pool.install(|| ScreenBins::build(&g, &cam, &rows))
                };
                let one = in_pool(1);
                let counts = one.counts();
                assert!(
                    counts.fine > 81_920 / 2 && counts.coarse > 0 && counts.everywhere > 0,
                    "{counts:?}"
                );
                for n in [2, 7] {
                    assert!(in_pool(n) == one, "{n} threads");
                }
            }
        }
    };
}

suite!(single, single, same);
suite!(double, double, crate::double::affine);
