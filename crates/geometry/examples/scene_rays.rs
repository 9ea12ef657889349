//! Trace-only rates on the peers' displaced-sphere scene (the same rays Embree is timed on).
//!
//! `cargo run -p lumen-geometry --release --example scene_rays -- BLOB.obj GROUND.obj [repeats]`
//!
//! Primary rays: one per pixel centre at 1920x1080 from the scene's camera. Shadow rays: one per
//! hit per light (directional, point, spot), no culling, as `bench_embree.py` casts them. Prints
//! build time and median Mrays/s on one thread and on all of them.

use std::time::Instant;

use glam::{Affine3A, Vec3};
use lumen_geometry::{GeometryBuilder, Hit, PinholeCamera, TriangleMesh};
use rayon::prelude::*;

/// Reads `v`, `vn` and triangular `f a//a b//b c//c` lines (what gen_mesh.py writes).
fn read_obj(path: &str) -> TriangleMesh {
    let text = std::fs::read_to_string(path).expect("read OBJ");
    let mut m = TriangleMesh::default();
    let mut normals = Vec::new();
    for line in text.lines() {
        let mut it = line.split_ascii_whitespace();
        let num = |s: Option<&str>| s.expect("field").parse::<f32>().expect("number");
        match it.next() {
            Some("v") => {
                m.positions
                    .push(Vec3::new(num(it.next()), num(it.next()), num(it.next())))
            }
            Some("vn") => normals.push(Vec3::new(num(it.next()), num(it.next()), num(it.next()))),
            Some("f") => {
                let mut idx = [0u32; 3];
                for k in &mut idx {
                    let s = it.next().expect("index");
                    *k = s.split('/').next().unwrap().parse::<u32>().expect("index") - 1;
                }
                m.indices.push(idx);
            }
            _ => {}
        }
    }
    if normals.len() == m.positions.len() {
        m.normals = Some(normals);
    }
    m
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let repeats: usize = args.get(3).map_or(5, |s| s.parse().unwrap());
    let blob = read_obj(&args[1]);
    let ground = read_obj(&args[2]);
    let mut builds = Vec::new();
    let mut bvh_builds = Vec::new();
    let mut geometry = None;
    for _ in 0..3 {
        let mut b = GeometryBuilder::new();
        b.mesh(&ground, Affine3A::IDENTITY);
        b.mesh(&blob, Affine3A::IDENTITY);
        let start = Instant::now();
        let g = b.build();
        builds.push(start.elapsed().as_secs_f64());
        bvh_builds.push(g.build_times().bvh.as_secs_f64());
        geometry = Some(g);
    }
    let g = geometry.unwrap();
    println!(
        "geometry: {:.1} bytes/triangle",
        g.memory_bytes() as f64 / g.prim_count() as f64
    );
    println!(
        "{} prims, build median {:.3} s of {builds:.3?} (the BVH part: median {:.3} s of {bvh_builds:.3?})",
        g.prim_count(),
        median(builds.clone()),
        median(bvh_builds.clone())
    );
    if repeats == 0 {
        // Where the build time goes: obvhs' PLOC alone on the same boxes.
        let boxes: Vec<obvhs::aabb::Aabb> = blob
            .indices
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|k| blob.positions[k as usize]);
                obvhs::aabb::Aabb::new(a.min(b).min(c).into(), a.max(b).max(c).into())
            })
            .collect();
        for _ in 0..3 {
            let start = Instant::now();
            let params = obvhs::BvhBuildParams {
                max_prims_per_leaf: 4,
                collapse_traversal_cost: 3.0,
                ..obvhs::BvhBuildParams::fastest_build()
            };
            let b = obvhs::bvh2::builder::build_bvh2(&boxes, params, &mut Default::default());
            println!(
                "obvhs build_bvh2 alone: {:.3} s ({} nodes)",
                start.elapsed().as_secs_f64(),
                b.nodes.len()
            );
        }
        return;
    }
    let cam = PinholeCamera::new(
        Vec3::new(0.0, 1.8, 4.6),
        Vec3::new(0.0, 0.95, 0.0),
        Vec3::Y,
        40.0,
        1920,
        1080,
    )
    .unwrap();
    let rays: Vec<_> = (0..1080)
        .flat_map(|j| (0..1920).map(move |i| (i, j)))
        .map(|(i, j)| cam.pixel_ray(i, j))
        .collect();
    let hits: Vec<Hit> = rays.par_iter().filter_map(|r| g.intersect(r)).collect();
    // (direction towards the light, distance) per hit and light, as bench_embree.py does.
    let dir_light = -Vec3::new(-0.4, -1.0, -0.3).normalize();
    let points = [Vec3::new(2.5, 3.0, 2.0), Vec3::new(-3.0, 4.0, 1.5)];
    let shadows: Vec<(usize, Vec3, f32)> = hits
        .iter()
        .enumerate()
        .flat_map(|(k, h)| {
            let mut v = vec![(k, dir_light, f32::INFINITY)];
            for p in points {
                let d = p - h.point;
                v.push((k, d.normalize(), d.length()));
            }
            v
        })
        .collect();
    let c0 = cpu_ns();
    let w0 = Instant::now();
    for r in &rays {
        g.intersect(r);
    }
    let (c1, w1) = (cpu_ns(), w0.elapsed().as_secs_f64());
    let w2 = Instant::now();
    for (k, d, t) in &shadows {
        g.occluded(&hits[*k], *d, *t);
    }
    let (c2, w3) = (cpu_ns(), w2.elapsed().as_secs_f64());
    println!("this thread: primary {:.2} Mrays/s of CPU time ({:.2} wall), shadow {:.2} Mrays/s of CPU time ({:.2} wall)",
        rays.len() as f64 / ((c1 - c0) as f64 * 1e-9) / 1e6, rays.len() as f64 / w1 / 1e6,
        shadows.len() as f64 / ((c2 - c1) as f64 * 1e-9) / 1e6, shadows.len() as f64 / w3 / 1e6);
    println!(
        "{} primary rays, {} hits, {} shadow rays",
        rays.len(),
        hits.len(),
        shadows.len()
    );
    let threads = rayon::current_num_threads();
    for t in [1, threads] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .unwrap();
        let (mut p, mut s) = (Vec::new(), Vec::new());
        let mut occluded = 0;
        for _ in 0..repeats {
            pool.install(|| {
                let start = Instant::now();
                let n = rays
                    .par_chunks(1920)
                    .map(|c| c.iter().filter(|r| g.intersect(r).is_some()).count())
                    .sum::<usize>();
                p.push(rays.len() as f64 / start.elapsed().as_secs_f64() / 1e6);
                assert_eq!(n, hits.len());
                let start = Instant::now();
                occluded = shadows
                    .par_chunks(4096)
                    .map(|c| {
                        c.iter()
                            .filter(|(k, d, t)| g.occluded(&hits[*k], *d, *t))
                            .count()
                    })
                    .sum::<usize>();
                s.push(shadows.len() as f64 / start.elapsed().as_secs_f64() / 1e6);
            });
        }
        println!(
            "{t} thread(s): primary {:.2} Mrays/s, shadow {:.2} Mrays/s ({occluded} occluded); runs {p:.2?} / {s:.2?}",
            median(p.clone()),
            median(s.clone())
        );
    }
}

/// CPU time of the calling thread in ns (/proc/thread-self/schedstat: time on a CPU).
fn cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .unwrap()
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap()
}
