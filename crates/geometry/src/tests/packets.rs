//! Packet traversal must give exactly the single-ray answers: the same nearest hits (t,
//! PrimId, leaf slot and barycentrics, bit for bit) and the same occlusion, for coherent and
//! incoherent packets, grazing and in-face rays, and far from the origin.

use glam::{Affine3A, Vec3};

use super::bvh_vs_brute::{box_mesh, random_scene, rays};
use super::{place, Rng};
use crate::{
    Ellipsoid, Geometry, GeometryBuilder, Hit, OccluderHint, Plane, Ray, ShadowOrigins,
    ShadowTarget, Sphere, LANES,
};

/// Every field of a hit, as bits (so -0.0 and 0.0 differ).
fn bits(h: &Option<Hit>) -> Option<Vec<u32>> {
    h.map(|h| {
        let v = [h.point, h.normal, h.geometric_normal, h.error];
        let mut b = vec![h.t.to_bits(), h.prim];
        b.extend(v.iter().flat_map(|v| v.to_array().map(f32::to_bits)));
        b
    })
}

/// Packets of camera-like rays: one origin, directions in a small cone about `aim`, which is
/// often a box corner or edge point, so that lanes graze edges and split between primitives.
fn coherent(rng: &mut Rng, origin: Vec3, aim: Vec3, spread: f32) -> Vec<Ray> {
    let d = (aim - origin).normalize_or_zero();
    (0..LANES)
        .map(|_| Ray::new(origin, d + rng.unit() * spread * rng.f32()))
        .collect()
}

/// Checks one packet's nearest hits lane by lane; returns how many lanes hit.
fn check_nearest(g: &Geometry, packet: &[Ray], what: &str) -> usize {
    for (l, [p, s]) in g.raw_nearest(packet).into_iter().enumerate() {
        // Barycentrics belong to triangle hits only (other winners leave them unread).
        let triangle = p.2 != u32::MAX && p.2 & (1 << 31) == 0;
        let same = p.0.to_bits() == s.0.to_bits()
            && p.1 == s.1
            && p.2 == s.2
            && (!triangle || p.3.map(f32::to_bits) == s.3.map(f32::to_bits));
        assert!(
            same,
            "{what}: lane {l} {:?}\n packet {p:?}\n single {s:?}",
            packet[l]
        );
    }
    let mut hits = vec![None; packet.len()];
    g.intersect_packet(packet, &mut hits);
    let mut n = 0;
    for (ray, hit) in packet.iter().zip(&hits) {
        assert_eq!(bits(hit), bits(&g.intersect(ray)), "{what}: {ray:?}");
        n += hit.is_some() as usize;
    }
    n
}

/// Checks the shadow packet of `hits` towards `target` lane by lane against the single-ray
/// and brute-force answers, with lanes whose rays leave the packet's volume mixed in; returns
/// (lanes answered from the packet, lanes occluded).
fn check_shadows(
    g: &Geometry,
    rng: &mut Rng,
    hits: &[Hit],
    target: ShadowTarget,
) -> (usize, usize) {
    let mut origins = ShadowOrigins::default();
    for h in hits {
        origins.add(h);
    }
    let packet = g.shadow_packet(&origins, target);
    let mut hint = OccluderHint::default();
    let (mut answered, mut occluded) = (0, 0);
    for h in hits {
        let (dir, t_max) = match target {
            // As the renderer does: `ld` from the light to the point, the ray along -ld.
            ShadowTarget::Point(light) => {
                let delta = h.point - light;
                let d = delta.length();
                if !(d > 0.0 && d.is_finite()) {
                    continue;
                }
                (-(delta / d), d)
            }
            ShadowTarget::Direction(d) => (d, f32::INFINITY),
        };
        answered += packet.answers(g, h, dir, t_max) as usize;
        let want = g.occluded(h, dir, t_max);
        assert_eq!(want, g.occluded_brute_force(h, dir, t_max));
        assert_eq!(
            g.occluded_in(&packet, h, dir, t_max, &mut hint),
            want,
            "{target:?} from {h:?}"
        );
        occluded += want as usize;
        // A ray the packet was not made for: another direction and length.
        let (dir, t_max) = (rng.unit(), rng.range(0.0, 30.0));
        packet.answers(g, h, dir, t_max);
        let other = g.occluded_in(&packet, h, dir, t_max, &mut hint);
        assert_eq!(other, g.occluded(h, dir, t_max), "stray lane from {h:?}");
    }
    (answered, occluded)
}

#[test]
fn packets_match_single_rays_at_all_scales_and_offsets() {
    let configs = [
        (1.0, Vec3::ZERO),
        (1e-3, Vec3::new(-3.0, 2.0, 1.0)),
        (1e4, Vec3::ZERO),
        (1.0, Vec3::new(1e5, 0.0, 0.0)),
        (1.0, Vec3::new(-1e6, 1e6, 3e5)),
        (1.0, Vec3::new(1e7, -1e7, 1e7)),
    ];
    for (ci, (scale, offset)) in configs.into_iter().enumerate() {
        let mut rng = Rng::new(77 + ci as u64);
        let xf: Affine3A = place(scale, offset);
        let (dense, boxes, _) = random_scene(&mut rng, xf, scale);
        let sparse = sparse_scene(&mut rng, &boxes, xf, scale);
        for (g, name) in [(&dense, "dense"), (&sparse, "sparse")] {
            let what = format!("{name} scene, scale {scale} offset {offset}");
            // Incoherent packets: eight consecutive rays of one kind (random, axis-aligned with ±0
            // components, in a box face's plane, aimed at corners and edges).
            let world = |r: Ray| Ray {
                origin: xf.transform_point3(r.origin),
                dir: r.dir,
            };
            let all: Vec<Ray> = rays(&mut rng, &boxes).into_iter().map(world).collect();
            let mut lanes_hit = 0;
            for packet in all.chunks(LANES) {
                lanes_hit += check_nearest(g, packet, &what);
            }
            // Coherent packets from one eye, aimed at box corners and edges, in narrow and wide
            // cones; their hits make the shadow packets, towards point lights (some on box
            // corners) and along directions (some axis-aligned).
            let (mut used, mut shadowed, mut lit, mut tiles) = (0, 0, 0, 0);
            for k in 0..300 {
                let (lo, hi) = boxes[rng.int(0, boxes.len() as i32 - 1) as usize];
                let corner = Vec3::select(
                    glam::BVec3::new(rng.f32() < 0.5, rng.f32() < 0.5, rng.f32() < 0.5),
                    lo,
                    hi,
                );
                let eye = rng.vec_in_box(Vec3::splat(-12.0), Vec3::splat(12.0));
                let spread = [1e-4, 1e-2, 0.1, 1.0][k % 4];
                let mut tile = Vec::new();
                for _ in 0..4 {
                    let packet: Vec<Ray> = coherent(&mut rng, eye, corner, spread)
                        .into_iter()
                        .map(world)
                        .collect();
                    lanes_hit += check_nearest(g, &packet, &what);
                    tile.extend(packet.iter().filter_map(|r| g.intersect(r)));
                }
                if tile.is_empty() {
                    continue;
                }
                tiles += 1;
                let target = match k % 3 {
                    0 => ShadowTarget::Point(
                        xf.transform_point3(rng.vec_in_box(Vec3::splat(-12.0), Vec3::splat(12.0))),
                    ),
                    1 => ShadowTarget::Point(xf.transform_point3(corner)),
                    _ if k % 2 == 0 => ShadowTarget::Direction(rng.unit()),
                    _ => ShadowTarget::Direction([Vec3::X, -Vec3::Y, Vec3::Z][k % 3]),
                };
                let (u, occluded) = check_shadows(g, &mut rng, &tile, target);
                used += u;
                shadowed += occluded;
                lit += tile.len() - occluded;
            }
            assert!(
                lanes_hit > 3000 && tiles > 200 && shadowed > 500 && lit > 500,
                "{what}: {lanes_hit} {tiles} {shadowed} {lit}"
            );
            // The sparse scene's packets must answer lanes, where the margin (relative to the magnitude) is small against the scene.
            if name == "sparse" && offset.abs().max_element() < 1e4 {
                assert!(used > 1000, "{what}: {used} lanes answered by packets");
            }
        }
    }
}

/// A few boxes (those of the random scene, so that its rays aim at them), spheres and
/// ellipsoids and a plane: few enough leaves for most shadow packets to be used.
fn sparse_scene(rng: &mut Rng, boxes: &[(Vec3, Vec3)], xf: Affine3A, scale: f32) -> Geometry {
    let mut b = GeometryBuilder::new();
    for &(lo, hi) in boxes.iter().take(6) {
        b.mesh(&box_mesh(lo, hi), xf);
    }
    for _ in 0..5 {
        let c = rng.vec_in_box(Vec3::splat(-10.0), Vec3::splat(10.0));
        b.sphere(Sphere::new(
            xf.transform_point3(c),
            rng.range(0.3, 2.0) * scale,
        ));
    }
    for _ in 0..3 {
        let c = rng.vec_in_box(Vec3::splat(-10.0), Vec3::splat(10.0));
        let m = glam::Mat3::from_diagonal(Vec3::new(2.0, 0.3, 1.0));
        let to_world = xf * Affine3A::from_mat3_translation(m, c);
        b.ellipsoid(Ellipsoid::new(Sphere::new(Vec3::ZERO, 1.0), to_world));
    }
    b.plane(Plane::new(
        xf.transform_point3(Vec3::new(0.0, -12.0, 0.0)),
        Vec3::Y,
    ));
    b.build()
}

/// lumen-bench's `lights_64` in small: a floor, a row of spheres, tiles of floor and sphere
/// hits, point lights above. Every lane must be answered from its packet (none falls back to
/// the single-ray path), with the single-ray answer.
#[test]
fn shadow_packets_answer_every_lane_of_a_lit_floor() {
    let mut b = GeometryBuilder::new();
    b.plane(Plane::new(Vec3::ZERO, Vec3::Y));
    for i in 0..5 {
        b.sphere(Sphere::new(
            Vec3::new((i as f32 - 2.0) * 2.8, 0.5, 0.0),
            0.5,
        ));
    }
    let g = b.build();
    let mut rng = Rng::new(5);
    let eye = Vec3::new(0.0, 10.5, 17.5);
    let (mut answered, mut total, mut shadowed) = (0, 0, 0);
    for k in 0..400 {
        let aim = if k % 2 == 0 {
            rng.vec_in_box(Vec3::new(-8.0, 0.0, -8.0), Vec3::new(8.0, 0.0, 8.0))
        } else {
            Vec3::new(rng.int(-2, 2) as f32 * 2.8, 0.5, 0.0) + rng.unit() * 0.6
        };
        let rays = coherent(&mut rng, eye, aim, 0.003);
        let hits: Vec<Hit> = rays.iter().filter_map(|r| g.intersect(r)).collect();
        let light = rng.vec_in_box(Vec3::new(-7.0, 3.0, -7.0), Vec3::new(7.0, 3.0, 7.0));
        let mut origins = ShadowOrigins::default();
        for h in &hits {
            origins.add(h);
        }
        let p = g.shadow_packet(&origins, ShadowTarget::Point(light));
        let mut hint = OccluderHint::default();
        for h in &hits {
            let delta = h.point - light;
            let d = delta.length();
            let dir = -(delta / d);
            total += 1;
            answered += p.answers(&g, h, dir, d) as usize;
            let want = g.occluded(h, dir, d);
            assert_eq!(g.occluded_in(&p, h, dir, d, &mut hint), want);
            shadowed += want as usize;
        }
    }
    assert!(
        answered == total && shadowed > 100,
        "{answered} of {total}, {shadowed}"
    );
}
