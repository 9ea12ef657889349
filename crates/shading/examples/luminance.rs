//! The luminance at one point, with no ECS, no geometry and no scene file:
//! `cargo run -p lumen-shading --example luminance`.
//!
//! A shiny red point on a floor (normal +y) seen from above at 45°, lit by a sun and a
//! lamp; prints each of the five terms and the total, per light as well.

use glam::Vec3;
use lumen_shading::{
    face_forward, shade, Attenuation, DirectionalLight, Light, Material, PointLight,
};

fn main() {
    let material = Material {
        emission: Vec3::ZERO,
        ambient: Vec3::new(0.2, 0.0, 0.0),
        diffuse: Vec3::new(0.8, 0.1, 0.1),
        specular: Vec3::ONE,
        k_spec: 0.25,
        k_trans: 0.0,
    };
    let ambient = Vec3::splat(0.1);
    let lights = [
        Light::Directional(DirectionalLight {
            direction: Vec3::new(-1.0, -1.0, 0.0).normalize(),
            color: Vec3::ONE,
        }),
        Light::Point(PointLight {
            position: Vec3::new(1.0, 2.0, 0.0),
            color: Vec3::splat(0.5),
            attenuation: Attenuation::new(1.0, 0.0, 0.1),
        }),
    ];
    let p = Vec3::ZERO;
    let v = Vec3::new(1.0, -1.0, 0.0).normalize(); // the viewing ray, towards p
    let n = face_forward(Vec3::Y, v);
    // The caller decides occlusion; here nothing is in the way of either light.
    let per_light: Vec<_> = lights
        .iter()
        .filter_map(|light| {
            let sample = light.sample(p)?;
            Some(light.terms(&material, n, v, &sample))
        })
        .collect();
    for (i, terms) in per_light.iter().enumerate() {
        println!("light {i}: {terms:?}");
    }
    let terms = shade(&material, ambient, per_light);
    println!("terms: {terms:?}");
    println!("luminance: {}", terms.total());
}
