//! Deterministic generators of lumen scenes for benchmarks, examples and tests.
//!
//! Every generator is a pure function of its parameters and a seed: the same call gives the
//! same [`Scene`], and so the same RON bytes through [`to_ron`], on every machine (the random
//! numbers come from a splitmix64 sequence and only f32 arithmetic that rounds the same
//! everywhere). The `gen-scene` binary writes them to files; `gen-mesh` writes displaced
//! sphere meshes as OBJ.
//!
//! ```
//! use lumen_tools::{sphere_field, to_ron, SphereField};
//!
//! let field = SphereField { count: 50, seed: 7, ..SphereField::default() };
//! let a = to_ron(&sphere_field(&field));
//! assert_eq!(a, to_ron(&sphere_field(&field)));
//! assert!(a.contains("Sphere("));
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod blob;
pub mod far;

use lumen_scene::format::{Camera, Light, Material, Scene};

/// The random generator of every generator here (splitmix64), shared with the tests.
pub use lumen_testkit_base::SplitMix;

/// Parameters of [`sphere_field`].
#[derive(Clone, Debug, PartialEq)]
pub struct SphereField {
    /// Number of spheres.
    pub count: usize,
    /// Seed of the random placement and colours.
    pub seed: u64,
    /// Spheres lie on a floor within `[-extent, extent]` in x and z.
    pub extent: f32,
    /// Smallest radius.
    pub min_radius: f32,
    /// Largest radius.
    pub max_radius: f32,
    /// Number of distinct random materials.
    pub materials: usize,
    /// Image size.
    pub width: u32,
    /// Image size.
    pub height: u32,
}

impl Default for SphereField {
    fn default() -> Self {
        SphereField {
            count: 100,
            seed: 1,
            extent: 10.0,
            min_radius: 0.2,
            max_radius: 0.6,
            materials: 8,
            width: 640,
            height: 360,
        }
    }
}

fn triple(rng: &mut SplitMix, lo: f32, hi: f32) -> (f32, f32, f32) {
    (rng.range(lo, hi), rng.range(lo, hi), rng.range(lo, hi))
}

fn material_name(i: usize) -> String {
    format!("m{i}")
}

/// Random spheres resting on a floor plane, with random materials, a sun and a camera
/// that sees the whole field. Spheres may touch but do not overlap (placement gives up on a
/// sphere after 64 tries, so `count` is a maximum when the floor is crowded).
pub fn sphere_field(p: &SphereField) -> Scene {
    let mut rng = SplitMix(p.seed);
    let materials = p.materials.max(1);
    let mut builder = Scene::builder()
        .camera(Camera::new(
            [0.0, dec(p.extent * 0.9), dec(p.extent * 1.8)],
            [0.0, 0.0, 0.0],
            40.0,
            p.width,
            p.height,
        ))
        .ambient([0.1, 0.1, 0.1])
        .material(
            "floor",
            Material::new()
                .ambient([0.8, 0.8, 0.8])
                .diffuse([0.6, 0.6, 0.6]),
        );
    for i in 0..materials {
        let colour = triple(&mut rng, 0.1, 1.0);
        let shiny = rng.next_f32() < 0.5;
        let colour = (dec(colour.0), dec(colour.1), dec(colour.2));
        let mut m = Material::new().ambient(colour).diffuse(colour);
        if shiny {
            m = m.specular([0.8, 0.8, 0.8]).k_spec(dec(rng.range(0.1, 0.5)));
        }
        builder = builder.material(material_name(i), m);
    }
    builder = builder
        .directional([-1.0, -2.0, -1.5], [0.9, 0.9, 0.9])
        .named("sun")
        .plane([0.0, 0.0, 0.0], [0.0, 1.0, 0.0], "floor")
        .named("floor");
    let mut placed: Vec<(f32, f32, f32)> = Vec::with_capacity(p.count);
    for _ in 0..p.count {
        for _try in 0..64 {
            let r = rng.range(p.min_radius, p.max_radius);
            let x = rng.range(-p.extent, p.extent);
            let z = rng.range(-p.extent, p.extent);
            let free = placed.iter().all(|&(px, pz, pr)| {
                let (dx, dz) = (px - x, pz - z);
                dx * dx + dz * dz >= (pr + r) * (pr + r)
            });
            if free {
                placed.push((x, z, r));
                let m = (rng.next_u64() % materials as u64) as usize;
                builder = builder.sphere([dec(x), dec(r), dec(z)], dec(r), &material_name(m));
                break;
            }
        }
    }
    builder.build()
}

/// Parameters of [`light_grid`].
#[derive(Clone, Debug, PartialEq)]
pub struct LightGrid {
    /// Lights along x.
    pub nx: usize,
    /// Lights along z.
    pub nz: usize,
    /// Seed of the random colour jitter of the lights.
    pub seed: u64,
    /// Spacing between neighbouring lights.
    pub spacing: f32,
    /// Height of the grid above the floor.
    pub height: f32,
    /// Image size.
    pub width: u32,
    /// Image size.
    pub image_height: u32,
}

impl Default for LightGrid {
    fn default() -> Self {
        LightGrid {
            nx: 4,
            nz: 4,
            seed: 1,
            spacing: 2.0,
            height: 3.0,
            width: 640,
            image_height: 360,
        }
    }
}

/// An `nx × nz` grid of point lights over a floor with a row of spheres, the total light
/// about 1.5 (each light's colour is `1.5 / (nx·nz)` jittered by up to ±20% per channel)
/// with quadratic attenuation.
pub fn light_grid(p: &LightGrid) -> Scene {
    let mut rng = SplitMix(p.seed);
    let n = (p.nx * p.nz).max(1) as f32;
    let half_x = (p.nx.max(1) - 1) as f32 * p.spacing / 2.0;
    let half_z = (p.nz.max(1) - 1) as f32 * p.spacing / 2.0;
    let reach = half_x.max(half_z).max(2.0);
    let mut builder = Scene::builder()
        .camera(Camera::new(
            [0.0, dec(reach * 1.5), dec(reach * 2.5)],
            [0.0, 0.0, 0.0],
            45.0,
            p.width,
            p.image_height,
        ))
        .ambient([0.05, 0.05, 0.05])
        .material(
            "floor",
            Material::new()
                .ambient([1.0, 1.0, 1.0])
                .diffuse([0.8, 0.8, 0.8]),
        )
        .material(
            "ball",
            Material::new()
                .ambient([0.5, 0.5, 0.5])
                .diffuse([0.7, 0.7, 0.7])
                .specular([1.0, 1.0, 1.0])
                .k_spec(0.3),
        )
        .plane([0.0, 0.0, 0.0], [0.0, 1.0, 0.0], "floor")
        .named("floor");
    for i in 0..p.nx {
        for k in 0..p.nz {
            let x = i as f32 * p.spacing - half_x;
            let z = k as f32 * p.spacing - half_z;
            let jitter = triple(&mut rng, 0.8, 1.2);
            let base = 1.5 / n;
            builder = builder
                .light(Light::Point {
                    name: None,
                    position: (dec(x), dec(p.height), dec(z)),
                    color: (
                        dec(base * jitter.0),
                        dec(base * jitter.1),
                        dec(base * jitter.2),
                    ),
                    attenuation: (1.0, 0.0, 0.05),
                })
                .named(format!("light_{i}_{k}"));
        }
    }
    for i in 0..5 {
        let x = (i as f32 - 2.0) * reach * 0.4;
        builder = builder.sphere([dec(x), 0.5, 0.0], 0.5, "ball");
    }
    builder.build()
}

/// The f32 a generator computed, as the decimal it is written as (its shortest round-trip
/// text), which is what a scene file means by it: the written files stay as they were.
fn dec(x: f32) -> f64 {
    x.to_string().parse().unwrap_or(f64::from(x))
}

/// The scene as RON text, as `lumen` reads it.
pub fn to_ron(scene: &Scene) -> String {
    // The format types always serialize (finite or not, numbers are written).
    lumen_scene::format::to_string(scene).unwrap_or_default()
}
