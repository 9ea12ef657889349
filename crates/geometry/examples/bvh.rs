//! BVH build time and traversal speed on a generated mesh.
//!
//! `cargo run -p lumen-geometry --release --example bvh -- [N] [soup|terrain]`
//!
//! N triangles (default 100 000) of either a random triangle soup in a unit cube (default;
//! triangle size scaled so the soup has a similar depth complexity at every N, a hard case of
//! overlapping boxes) or a height-field terrain (a typical tessellated surface). Prints build time,
//! then closest-hit and occlusion
//! rays per second for 1M random rays, on one thread and on all of them.

use std::time::Instant;

use glam::{Affine3A, Vec3};
use lumen_geometry::{Geometry, GeometryBuilder, Ray, TriangleMesh};

use lumen_testkit_base::SplitMix as Rng;

fn soup(n: usize, rng: &mut Rng) -> TriangleMesh {
    // Side ~ 2 / cbrt(n): about as many triangles cross a ray at every n.
    let size = 2.0 / (n as f32).cbrt();
    let mut positions = Vec::with_capacity(3 * n);
    for _ in 0..n {
        let c = rng.vec3_in(Vec3::ZERO, Vec3::ONE);
        for _ in 0..3 {
            positions.push(c + (rng.vec3_in(Vec3::ZERO, Vec3::ONE) - 0.5) * size);
        }
    }
    let indices = (0..n as u32)
        .map(|i| [3 * i, 3 * i + 1, 3 * i + 2])
        .collect();
    TriangleMesh {
        positions,
        normals: None,
        indices,
    }
}

/// A wavy height field over the unit square with about `n` triangles.
fn terrain(n: usize, rng: &mut Rng) -> TriangleMesh {
    let k = ((n as f64 / 2.0).sqrt().ceil() as u32).max(1);
    let mut positions = Vec::with_capacity(((k + 1) * (k + 1)) as usize);
    for j in 0..=k {
        for i in 0..=k {
            let (x, z) = (i as f32 / k as f32, j as f32 / k as f32);
            let y = 0.1 * (10.0 * x).sin() * (13.0 * z).cos() + 0.002 * rng.next_f32();
            positions.push(Vec3::new(x, y, z));
        }
    }
    let mut indices = Vec::with_capacity((2 * k * k) as usize);
    for j in 0..k {
        for i in 0..k {
            let a = j * (k + 1) + i;
            let (b, c, d) = (a + 1, a + k + 2, a + k + 1);
            indices.extend([[a, c, b], [a, d, c]]);
        }
    }
    TriangleMesh {
        positions,
        normals: None,
        indices,
    }
}

fn rays(count: usize, rng: &mut Rng, downwards: bool) -> Vec<Ray> {
    (0..count)
        .map(|_| {
            if downwards {
                // From above the terrain, looking down at random angles.
                let o = rng.vec3_in(Vec3::ZERO, Vec3::ONE) * Vec3::new(1.0, 0.2, 1.0)
                    + Vec3::new(0.0, 0.3, 0.0);
                let mut d = rng.unit_vec3();
                d.y = -d.y.abs();
                Ray::new(o, d)
            } else {
                Ray::new(rng.vec3_in(Vec3::ZERO, Vec3::ONE), rng.unit_vec3())
            }
        })
        .collect()
}

/// Runs `f` over `rays` on `threads` threads; returns (rays per second, result count).
fn bench(threads: usize, rays: &[Ray], f: impl Fn(&Ray) -> bool + Sync) -> (f64, usize) {
    let start = Instant::now();
    let chunk = rays.len().div_ceil(threads);
    let count: usize = std::thread::scope(|s| {
        let handles: Vec<_> = rays
            .chunks(chunk)
            .map(|c| {
                let f = &f;
                s.spawn(move || c.iter().filter(|r| f(r)).count())
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).sum()
    });
    (rays.len() as f64 / start.elapsed().as_secs_f64(), count)
}

fn run(mesh: &TriangleMesh, rays: &[Ray]) {
    let mut builder = GeometryBuilder::new();
    builder.mesh(mesh, Affine3A::IDENTITY);
    let start = Instant::now();
    let geometry: Geometry = builder.build();
    let build = start.elapsed();
    println!(
        "build {:.0} ms ({:.2} M tris/s)",
        build.as_secs_f64() * 1e3,
        mesh.triangle_count() as f64 / build.as_secs_f64() / 1e6
    );
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    // Shadow rays from each hit towards a fixed direction, to a finite distance.
    let hits: Vec<_> = rays.iter().filter_map(|r| geometry.intersect(r)).collect();
    let light = Vec3::new(0.3, 0.9, 0.2).normalize();
    for t in [1, threads] {
        let (closest, hit_count) = bench(t, rays, |r| geometry.intersect(r).is_some());
        let (any, occluded) = {
            let start = Instant::now();
            let chunk = hits.len().div_ceil(t).max(1);
            let count: usize = std::thread::scope(|s| {
                let handles: Vec<_> = hits
                    .chunks(chunk)
                    .map(|c| {
                        let g = &geometry;
                        s.spawn(move || c.iter().filter(|h| g.occluded(h, light, 0.5)).count())
                    })
                    .collect();
                handles.into_iter().map(|h| h.join().unwrap()).sum()
            });
            (hits.len() as f64 / start.elapsed().as_secs_f64(), count)
        };
        println!(
            "  {t} thread(s): closest hit {:.2} M rays/s ({:.0}% hit), occlusion {:.2} M rays/s ({:.0}% occluded)",
            closest / 1e6,
            100.0 * hit_count as f64 / rays.len() as f64,
            any / 1e6,
            100.0 * occluded as f64 / hits.len().max(1) as f64,
        );
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args
        .next()
        .map(|s| s.replace('_', "").parse().expect("N must be a number"))
        .unwrap_or(100_000);
    let kind = args.next().unwrap_or_else(|| "soup".into());
    let mut rng = Rng(0x1234_5678_9abc_def1);
    let (mesh, rays) = match kind.as_str() {
        "soup" => (soup(n, &mut rng), rays(1_000_000, &mut rng, false)),
        "terrain" => (terrain(n, &mut rng), rays(1_000_000, &mut rng, true)),
        other => panic!("unknown mesh {other}: soup or terrain"),
    };
    println!(
        "{} triangles ({kind}), {} random rays",
        mesh.triangle_count(),
        rays.len()
    );
    run(&mesh, &rays);
}
