//! The f64 reference caster: a small ray caster written from the contract's formulas in f64,
//! independently of the renderer, over the numbers read from the same scene file (spheres,
//! planes and triangles; meshes are not modelled). Its answers carry whether the ray passes
//! within a hair of a discontinuity (a silhouette, a shadow edge, a cone boundary), where
//! either answer is right.

use glam::DVec3;
use lumen_scene::format;

#[derive(Clone, Copy, Debug)]
struct Mat {
    emission: DVec3,
    ambient: DVec3,
    diffuse: DVec3,
    specular: DVec3,
    k_spec: f64,
    k_trans: f64,
}

/// A primitive the reference can intersect.
#[derive(Clone, Copy, Debug)]
pub enum Shape {
    /// Centre and radius.
    Sphere(DVec3, f64),
    /// A point and the unit normal.
    Plane(DVec3, DVec3),
    /// The three vertices.
    Triangle(DVec3, DVec3, DVec3),
    /// A mesh: not modelled by the reference (cases with meshes check hits directly).
    Other,
}

#[derive(Clone, Copy, Debug)]
enum Lamp {
    Directional {
        ld: DVec3,
        color: DVec3,
    },
    Point {
        position: DVec3,
        color: DVec3,
        att: DVec3,
    },
    Spot {
        position: DVec3,
        lo: DVec3,
        color: DVec3,
        att: DVec3,
        cos_cutoff: f64,
        exponent: f64,
    },
}

/// What the reference finds along one ray.
#[derive(Clone, Copy, Debug)]
pub struct RefPixel {
    /// The object hit (its index in the scene file), if any.
    pub object: Option<usize>,
    /// The pixel's value: the five terms summed over the lights.
    pub value: DVec3,
    /// False when the ray is within a hair of a discontinuity of the image.
    pub clear: bool,
}

/// A scene for the f64 reference, read from the same RON text the renderer reads.
pub struct Reference {
    objects: Vec<(Shape, Mat)>,
    lamps: Vec<Lamp>,
    ambient: DVec3,
    background: DVec3,
    /// Length scale of the scene (eye to look_at), for "near zero" distances.
    scale: f64,
}

fn d3(t: (f64, f64, f64)) -> DVec3 {
    DVec3::new(t.0, t.1, t.2)
}

/// `max(0, x)^e` as the contract defines it (0 for x ≤ 0, including e = 0).
fn pow_pos(x: f64, e: f64) -> f64 {
    if x <= 0.0 {
        0.0
    } else {
        x.powf(e)
    }
}

/// Relative "hair" used for silhouettes and boundaries.
const HAIR: f64 = 1e-5;

impl Reference {
    /// The reference of a scene file's RON text.
    pub fn from_text(text: &str) -> Reference {
        let scene = format::from_str(text).expect("valid RON");
        let material = |name: &str| {
            let m = &scene
                .materials
                .0
                .iter()
                .find(|(n, _)| n == name)
                .expect("known material")
                .1;
            Mat {
                emission: d3(m.emission),
                ambient: d3(m.ambient),
                diffuse: d3(m.diffuse),
                specular: d3(m.specular),
                k_spec: m.k_spec,
                k_trans: m.k_trans,
            }
        };
        let objects = scene
            .objects
            .iter()
            .map(|o| match o {
                format::Object::Sphere {
                    center,
                    radius,
                    material: m,
                    ..
                } => (Shape::Sphere(d3(*center), *radius), material(m)),
                format::Object::Plane {
                    point,
                    normal,
                    material: m,
                    ..
                } => (
                    Shape::Plane(d3(*point), d3(*normal).normalize()),
                    material(m),
                ),
                format::Object::Triangle {
                    a,
                    b,
                    c,
                    material: m,
                    ..
                } => (Shape::Triangle(d3(*a), d3(*b), d3(*c)), material(m)),
                format::Object::Mesh { material: m, .. } => (Shape::Other, material(m)),
            })
            .collect();
        let lamps = scene
            .lights
            .iter()
            .map(|l| match l {
                format::Light::Directional {
                    direction, color, ..
                } => Lamp::Directional {
                    ld: d3(*direction).normalize(),
                    color: d3(*color),
                },
                format::Light::Point {
                    position,
                    color,
                    attenuation,
                    ..
                } => Lamp::Point {
                    position: d3(*position),
                    color: d3(*color),
                    att: d3(*attenuation),
                },
                format::Light::Spot {
                    position,
                    direction,
                    color,
                    attenuation,
                    cutoff,
                    drop_off,
                    ..
                } => Lamp::Spot {
                    position: d3(*position),
                    lo: d3(*direction).normalize(),
                    color: d3(*color),
                    att: d3(*attenuation),
                    cos_cutoff: cutoff.to_radians().cos(),
                    exponent: 128.0 * *drop_off,
                },
            })
            .collect();
        Reference {
            objects,
            lamps,
            ambient: d3(scene.ambient),
            background: d3(scene.background),
            scale: (d3(scene.camera.eye) - d3(scene.camera.look_at)).length(),
        }
    }

    /// `(t, clear)` of the first crossing of `shape` with `t > 0` (`None`: a miss).
    pub fn cross(&self, shape: &Shape, o: DVec3, d: DVec3) -> (Option<f64>, bool) {
        let tiny = 1e-6 * self.scale;
        match *shape {
            Shape::Sphere(c, r) => {
                let f = o - c;
                let b = f.dot(d);
                let l = f - b * d;
                let h2 = l.dot(l);
                let clear = (h2.sqrt() - r).abs() > HAIR * r;
                if h2 > r * r {
                    return (None, clear);
                }
                let sq = (r * r - h2).sqrt();
                let (t0, t1) = (-b - sq, -b + sq);
                let clear = clear && t0.abs() > tiny && t1.abs() > tiny;
                if t0 > 0.0 {
                    (Some(t0), clear)
                } else if t1 > 0.0 {
                    (Some(t1), clear)
                } else {
                    (None, clear)
                }
            }
            Shape::Plane(p, n) => {
                if (p - o).dot(n) == 0.0 {
                    // The origin lies on the plane: t = 0 is not a hit.
                    return (None, true);
                }
                let denom = d.dot(n);
                if denom.abs() < 1e-9 {
                    return (None, (o - p).dot(n).abs() > tiny);
                }
                let t = (p - o).dot(n) / denom;
                let clear = t.abs() > tiny && denom.abs() > 1e-6;
                ((t > 0.0).then_some(t), clear)
            }
            Shape::Triangle(a, b, c) => {
                let (e1, e2) = (b - a, c - a);
                let area = e1.cross(e2).length();
                if area <= 1e-12 * self.scale * self.scale {
                    // Degenerate: never hit (contract: no hit, no NaN).
                    return (None, true);
                }
                let pv = d.cross(e2);
                let det = e1.dot(pv);
                if det.abs() < 1e-9 * area {
                    return (None, false);
                }
                let s = o - a;
                let u = s.dot(pv) / det;
                let q = s.cross(e1);
                let v = d.dot(q) / det;
                let t = e2.dot(q) / det;
                let margin = u.min(v).min(1.0 - u - v);
                let clear = margin.abs() > HAIR && t.abs() > tiny && det.abs() > 1e-6 * area;
                ((margin >= 0.0 && t > 0.0).then_some(t), clear)
            }
            Shape::Other => (None, true),
        }
    }

    /// The nearest object crossed with `t > 0` and its `t`, and whether the answer is clear.
    fn nearest(&self, o: DVec3, d: DVec3) -> (Option<(usize, f64)>, bool) {
        let mut clear = true;
        let mut best: Option<(usize, f64)> = None;
        let mut ts = Vec::new();
        for (k, (shape, _)) in self.objects.iter().enumerate() {
            let (t, c) = self.cross(shape, o, d);
            clear &= c;
            if let Some(t) = t {
                ts.push(t);
                if best.is_none_or(|(_, bt)| t < bt) {
                    best = Some((k, t));
                }
            }
        }
        if let Some((_, bt)) = best {
            // Two surfaces at (almost) the same distance: either may win.
            let near = ts
                .iter()
                .filter(|t| (**t - bt).abs() <= 1e-7 * bt.max(self.scale));
            clear &= near.count() == 1;
        }
        (best, clear)
    }

    /// Whether anything but the hit object crosses the segment from `p` along `dir`.
    fn occluded(&self, me: usize, p: DVec3, dir: DVec3, dist: f64) -> (bool, bool) {
        let mut clear = true;
        let mut hit = false;
        for (k, (shape, _)) in self.objects.iter().enumerate() {
            if k == me {
                if let Shape::Sphere(c, r) = *shape {
                    // Leaving inwards, the far side is crossed at t = -2 (p - c)·dir.
                    let s = (p - c).dot(dir);
                    clear &= s.abs() > HAIR * r;
                    hit |= s < 0.0 && -2.0 * s < dist;
                }
                continue;
            }
            let (t, c) = self.cross(shape, p, dir);
            clear &= c;
            if let Some(t) = t {
                if dist.is_finite() {
                    clear &= (t - dist).abs() > 1e-6 * self.scale;
                }
                hit |= t < dist;
            }
        }
        (hit, clear)
    }

    /// What the ray from `o` along the unit direction `d` sees.
    pub fn shade(&self, o: DVec3, d: DVec3) -> RefPixel {
        let (found, mut clear) = self.nearest(o, d);
        let Some((k, t)) = found else {
            return RefPixel {
                object: None,
                value: self.background,
                clear,
            };
        };
        let (shape, m) = self.objects[k];
        let mut p = o + t * d;
        let mut n = match shape {
            Shape::Sphere(c, r) => (p - c) / r,
            Shape::Plane(q, n) => {
                p -= n * n.dot(p - q);
                n
            }
            Shape::Triangle(a, b, c) => (b - a).cross(c - a).normalize(),
            Shape::Other => unreachable!(),
        };
        if n.dot(d) > 0.0 {
            n = -n;
        }
        let mut sum_d = DVec3::ZERO;
        let mut sum_s = DVec3::ZERO;
        let mut sum_t = DVec3::ZERO;
        for lamp in &self.lamps {
            let (ld, dist, a, sp, color) = match *lamp {
                Lamp::Directional { ld, color } => (ld, f64::INFINITY, 1.0, 1.0, color),
                Lamp::Point {
                    position,
                    color,
                    att,
                } => {
                    let delta = p - position;
                    let dist = delta.length();
                    if dist == 0.0 {
                        continue;
                    }
                    let a = 1.0 / (att.x + att.y * dist + att.z * dist * dist);
                    (delta / dist, dist, a, 1.0, color)
                }
                Lamp::Spot {
                    position,
                    lo,
                    color,
                    att,
                    cos_cutoff,
                    exponent,
                } => {
                    let delta = p - position;
                    let dist = delta.length();
                    if dist == 0.0 {
                        continue;
                    }
                    let ld = delta / dist;
                    let a = 1.0 / (att.x + att.y * dist + att.z * dist * dist);
                    let c = ld.dot(lo);
                    clear &= (c - cos_cutoff).abs() > 1e-7;
                    let sp = if c < cos_cutoff {
                        0.0
                    } else {
                        pow_pos(c, exponent)
                    };
                    (ld, dist, a, sp, color)
                }
            };
            let mut cos = n.dot(-ld);
            if cos.abs() < 1e-12 {
                cos = 0.0;
            }
            let dr = ld + 2.0 * (-ld).dot(n) * n;
            let arriving = a * sp * color;
            let rd = arriving * m.diffuse * cos.max(0.0);
            let mut rs = DVec3::ZERO;
            if cos > 0.0 {
                let x = (-d).dot(dr);
                let e = 128.0 * m.k_spec;
                if e == 0.0 {
                    clear &= x.abs() > 1e-6 || m.specular == DVec3::ZERO;
                }
                rs = arriving * m.specular * pow_pos(x, e);
            }
            if cos.abs() < 1e-6 && m.specular != DVec3::ZERO && cos != 0.0 {
                clear = false; // the specular term jumps at n·-ld = 0
            }
            let rt = m.k_trans * arriving * m.diffuse * (-cos).max(0.0);
            if rd + rs + rt == DVec3::ZERO {
                continue;
            }
            let (blocked, c) = self.occluded(k, p, -ld, dist);
            clear &= c;
            if !blocked {
                sum_d += rd;
                sum_s += rs;
                sum_t += rt;
            }
        }
        RefPixel {
            object: Some(k),
            value: m.emission
                + self.ambient * m.ambient
                + (1.0 - m.k_trans) * sum_d
                + sum_s
                + sum_t,
            clear,
        }
    }
}
