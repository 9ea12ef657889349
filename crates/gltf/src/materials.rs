//! glTF materials as lumen materials: the contract's mapping (section 6) and the project's
//! specular mapping, with one report per material for what lies outside the model.

use lumen_scene::format::{Material, Triple};

use crate::extras;

/// lumen's specular colour and `k_spec` for a metallic-roughness material.
///
/// The specular colour is the material's reflectance at normal incidence, `F0`: for the
/// dielectric part `min(F0(ior) · specularColorFactor, 1) · specularFactor` with
/// `F0(ior) = ((ior − 1)/(ior + 1))²` (0.04 at the default IOR 1.5; `KHR_materials_ior`,
/// `KHR_materials_specular`), for the metallic part the base colour, mixed by `metallic`.
/// The exponent comes from the roughness: GGX with `α = roughness²` matches a Blinn-Phong
/// lobe of exponent `2/α² − 2` (Walter et al. 2007), and the model's mirror-direction
/// (Phong) lobe is about four times as wide in angle, so `128 · k_spec = (2/α² − 2) / 4`,
/// clamped to `1..=8192`: `k_spec` is never 0 (which would be a flat highlight over the whole
/// hemisphere), and a mirror-smooth surface gets a very sharp highlight (`k_spec = 64`).
pub fn specular_of(
    base: Triple,
    metallic: f64,
    roughness: f64,
    ior: f64,
    specular_factor: f64,
    specular_color: Triple,
) -> (Triple, f64) {
    let f0 = ((ior - 1.0) / (ior + 1.0)).powi(2);
    let channel = |b: f64, c: f64| {
        let dielectric = (f0 * c).min(1.0) * specular_factor;
        (1.0 - metallic) * dielectric + metallic * b
    };
    let colour = (
        channel(base.0, specular_color.0),
        channel(base.1, specular_color.1),
        channel(base.2, specular_color.2),
    );
    let alpha = roughness * roughness;
    let blinn = 2.0 / (alpha * alpha) - 2.0;
    let phong = if blinn.is_nan() { 1.0 } else { blinn / 4.0 };
    (colour, phong.clamp(1.0, 8192.0) / 128.0)
}

/// The roughness whose [`specular_of`] exponent is `k_spec` (the writer's inverse; exact
/// within the clamp, so `k_spec` below 1/128 is written as 1/128's roughness).
pub fn roughness_of(k_spec: f64) -> f64 {
    let phong = (128.0 * k_spec).clamp(1.0, 8192.0);
    (2.0 / (4.0 * phong + 2.0)).powf(0.25)
}

/// A glTF material (or the default one, `None`) as a lumen material, with the features it
/// uses that lumen cannot render, for one report.
pub(crate) fn convert(m: &gltf::Material, lumen_file: bool) -> (Material, Vec<String>) {
    let skipped = outside_model(m);
    if lumen_file {
        if let Some(exact) = extras::get::<Material>(m.extras(), "material") {
            return (exact, skipped);
        }
    }
    let pbr = m.pbr_metallic_roughness();
    let [r, g, b, _] = pbr.base_color_factor().map(f64::from);
    let base = (r, g, b);
    if m.unlit() {
        let material = Material {
            emission: base,
            ..Material::default()
        };
        return (material, skipped);
    }
    let metallic = pbr.metallic_factor() as f64;
    let scale = |t: Triple, s: f64| (t.0 * s, t.1 * s, t.2 * s);
    let diffuse = scale(base, 1.0 - metallic);
    let strength = m.emissive_strength().unwrap_or(1.0) as f64;
    let [er, eg, eb] = m.emissive_factor().map(f64::from);
    let (factor, colour) = match m.specular() {
        Some(s) => {
            let [sr, sg, sb] = s.specular_color_factor().map(f64::from);
            (s.specular_factor() as f64, (sr, sg, sb))
        }
        None => (1.0, (1.0, 1.0, 1.0)),
    };
    let ior = m.ior().unwrap_or(1.5) as f64;
    let roughness = pbr.roughness_factor() as f64;
    let (specular, k_spec) = specular_of(base, metallic, roughness, ior, factor, colour);
    let material = Material {
        emission: scale((er, eg, eb), strength),
        ambient: diffuse,
        diffuse,
        specular,
        k_spec,
        k_trans: m
            .transmission()
            .map_or(0.0, |t| t.transmission_factor() as f64),
    };
    (material, skipped)
}

/// The features of `m` outside lumen's model: textures, alpha modes, one-sidedness.
fn outside_model(m: &gltf::Material) -> Vec<String> {
    let pbr = m.pbr_metallic_roughness();
    let mut textures = Vec::new();
    let mut add = |present: bool, name: &str| {
        if present {
            textures.push(name.to_string())
        }
    };
    add(pbr.base_color_texture().is_some(), "baseColorTexture");
    add(
        pbr.metallic_roughness_texture().is_some(),
        "metallicRoughnessTexture",
    );
    add(m.normal_texture().is_some(), "normalTexture");
    add(m.occlusion_texture().is_some(), "occlusionTexture");
    add(m.emissive_texture().is_some(), "emissiveTexture");
    add(
        m.transmission()
            .is_some_and(|t| t.transmission_texture().is_some()),
        "transmissionTexture",
    );
    add(
        m.specular().is_some_and(|s| {
            s.specular_texture().is_some() || s.specular_color_texture().is_some()
        }),
        "specular textures",
    );
    let mut skipped = Vec::new();
    if !textures.is_empty() {
        skipped.push(format!(
            "textures are outside lumen's model ({}; the factors are used)",
            textures.join(", ")
        ));
    }
    match m.alpha_mode() {
        gltf::material::AlphaMode::Opaque => {}
        mode => {
            let name = format!("{mode:?}").to_ascii_uppercase();
            skipped.push(format!(
                "alphaMode {name} is outside lumen's model (the surface is opaque)"
            ))
        }
    }
    if !m.double_sided() {
        skipped.push("doubleSided: false is outside lumen's model (both sides are seen)".into());
    }
    skipped
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_specular_mapping_at_its_landmarks() {
        let white = (1.0, 1.0, 1.0);
        // A plain dielectric: F0 = 0.04 at IOR 1.5, whatever the base colour.
        let (c, k) = specular_of((0.8, 0.1, 0.1), 0.0, 0.5, 1.5, 1.0, white);
        assert!((c.0 - 0.04).abs() < 1e-15 && c == (c.0, c.0, c.0));
        // roughness 0.5: α = 0.25, Blinn 2/α² − 2 = 30, Phong 7.5, k_spec 7.5/128.
        assert!((k - 7.5 / 128.0).abs() < 1e-15);
        // A metal reflects its base colour; the roughest surface still has k_spec 1/128.
        let (c, k) = specular_of((0.9, 0.6, 0.2), 1.0, 1.0, 1.5, 1.0, white);
        assert_eq!((c, k), ((0.9, 0.6, 0.2), 1.0 / 128.0));
        // Mirror-smooth: clamped, finite.
        assert_eq!(specular_of(white, 0.0, 0.0, 1.5, 1.0, white).1, 64.0);
        // KHR_materials_specular scales the dielectric F0 (and clamps it at 1).
        let (c, _) = specular_of(white, 0.0, 0.5, 1.5, 0.5, (50.0, 2.0, 0.0));
        assert_eq!((c.0, c.2), (0.5, 0.0));
        assert!((c.1 - 0.04).abs() < 1e-15, "{c:?}");
    }

    #[test]
    fn roughness_of_inverts_the_exponent() {
        for k in [1.0 / 128.0, 0.05, 0.25, 1.0, 10.0] {
            let white = (1.0, 1.0, 1.0);
            let back = specular_of(white, 0.0, roughness_of(k), 1.5, 1.0, white).1;
            assert!((back - k).abs() < 1e-12 * k.max(1.0), "{k} -> {back}");
        }
    }
}
