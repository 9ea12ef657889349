//! `KHR_lights_punctual` lights as lumen lights: colour `color · intensity · light_scale / π`;
//! directional and point lights exactly, spot cones fitted, `range` reported.

use glam::{DAffine3, DVec3};
use lumen_scene::format::Light;

use crate::extras;

/// lumen's spot `drop_off` that best matches glTF's smooth cone from `inner` to `outer`
/// (degrees), with the cutoff at `outer`.
///
/// glTF's fall-off (the extension's reference implementation) is `t²` with
/// `t = clamp((cos θ − cos outer) / (cos inner − cos outer), 0, 1)`; lumen's is
/// `cos θ ^ (128 · DO)` inside the cutoff. `DO` minimises the squared difference of the two
/// over 256 directions spread evenly in solid angle across the cone (evenly in `cos θ` from
/// `cos outer` to 1), found by golden-section search in `0..=64`. A hard cone (`inner =
/// outer`) gives 0, exactly; 17.5°..25° gives about 0.085.
pub fn spot_drop_off(inner: f64, outer: f64) -> f64 {
    let (ci, co) = (inner.to_radians().cos(), outer.to_radians().cos());
    if ci.partial_cmp(&co) != Some(std::cmp::Ordering::Greater) {
        return 0.0;
    }
    const N: usize = 256;
    let error = |drop_off: f64| -> f64 {
        (0..N)
            .map(|k| {
                let u = co + (1.0 - co) * (k as f64 + 0.5) / N as f64;
                let t = ((u - co) / (ci - co)).clamp(0.0, 1.0);
                (u.powf(128.0 * drop_off) - t * t).powi(2)
            })
            .sum()
    };
    let (mut lo, mut hi) = (0.0_f64, 64.0_f64);
    let phi = (5.0_f64.sqrt() - 1.0) / 2.0;
    for _ in 0..100 {
        let a = hi - phi * (hi - lo);
        let b = lo + phi * (hi - lo);
        if error(a) <= error(b) {
            hi = b;
        } else {
            lo = a;
        }
    }
    (lo + hi) / 2.0
}

/// The inner cone angle (degrees) whose [`spot_drop_off`] with `outer` is `drop_off`: the
/// writer's inverse, by bisection (the fitted drop-off falls as the inner angle grows).
/// Kept below `outer` (glTF requires it), and 0 for drop-offs steeper than any cone gives.
pub(crate) fn inner_for(outer: f64, drop_off: f64) -> f64 {
    let top = outer * (1.0 - 1e-4);
    if drop_off <= spot_drop_off(top, outer) {
        return top;
    }
    let (mut lo, mut hi) = (0.0, top);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if spot_drop_off(mid, outer) > drop_off {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The light a node places, and the notes on what was approximated.
pub(crate) fn convert(
    light: &gltf::khr_lights_punctual::Light,
    world: &DAffine3,
    node_name: Option<&str>,
    light_scale: f64,
    lumen_file: bool,
) -> (Light, Vec<String>) {
    let name = light.name().or(node_name).map(str::to_string);
    if lumen_file {
        if let Some(exact) = extras::get::<Light>(light.extras(), "light") {
            return (scaled(exact, light_scale), Vec::new());
        }
    }
    let s = light_scale / std::f64::consts::PI;
    let i = light.intensity() as f64 * s;
    let [r, g, b] = light.color().map(f64::from);
    let color = (r * i, g * i, b * i);
    let position = world.translation.into();
    let direction: (f64, f64, f64) = world
        .transform_vector3(DVec3::NEG_Z)
        .normalize_or_zero()
        .into();
    let mut notes = Vec::new();
    if let Some(range) = light.range() {
        notes.push(format!(
            "range {range} is outside lumen's model (ignored: the light reaches everywhere)"
        ));
    }
    let converted = match light.kind() {
        gltf::khr_lights_punctual::Kind::Directional => Light::Directional {
            name,
            direction,
            color,
        },
        gltf::khr_lights_punctual::Kind::Point => Light::Point {
            name,
            position,
            color,
            attenuation: (0.0, 0.0, 1.0),
        },
        gltf::khr_lights_punctual::Kind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => {
            let inner = (inner_cone_angle as f64).to_degrees();
            let outer = (outer_cone_angle as f64).to_degrees();
            let drop_off = spot_drop_off(inner, outer);
            notes.push(format!(
                "smooth cone {}°..{}° → cutoff {}°, drop_off {drop_off:.3}",
                short(inner),
                short(outer),
                short(outer)
            ));
            Light::Spot {
                name,
                position,
                direction,
                color,
                attenuation: (0.0, 0.0, 1.0),
                cutoff: outer,
                drop_off,
            }
        }
    };
    (converted, notes)
}

/// A lumen light from lumen's extras, its colour times `light_scale`.
fn scaled(mut light: Light, light_scale: f64) -> Light {
    let (Light::Directional { color, .. } | Light::Point { color, .. } | Light::Spot { color, .. }) =
        &mut light;
    *color = (
        color.0 * light_scale,
        color.1 * light_scale,
        color.2 * light_scale,
    );
    light
}

/// An angle in degrees as a person writes it: `25`, `17.5`, `22.918` (f32 noise rounded off).
fn short(deg: f64) -> String {
    let rounded = format!("{deg:.3}");
    let trimmed = rounded.trim_end_matches('0').trim_end_matches('.');
    trimmed.to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hard_cone_needs_no_drop_off() {
        assert_eq!(spot_drop_off(25.0, 25.0), 0.0);
        assert_eq!(spot_drop_off(30.0, 25.0), 0.0);
    }

    #[test]
    fn the_fit_is_the_least_squares_minimum() {
        let best = spot_drop_off(17.5, 25.0);
        assert!(best > 0.0 && best < 1.0, "{best}");
        // A second method: a fine scan of the same error.
        let (ci, co) = (17.5_f64.to_radians().cos(), 25.0_f64.to_radians().cos());
        let error = |d: f64| -> f64 {
            (0..256)
                .map(|k| {
                    let u = co + (1.0 - co) * (k as f64 + 0.5) / 256.0;
                    let t = ((u - co) / (ci - co)).clamp(0.0, 1.0);
                    (u.powf(128.0 * d) - t * t).powi(2)
                })
                .sum()
        };
        let scan = (0..20000)
            .map(|k| k as f64 * 1e-4)
            .min_by(|a, b| error(*a).total_cmp(&error(*b)))
            .unwrap();
        assert!((best - scan).abs() < 2e-4, "{best} against {scan}");
    }

    #[test]
    fn the_writers_inner_angle_gives_the_drop_off_back() {
        for (inner, outer) in [(20.0, 30.0), (5.0, 45.0), (17.5, 25.0)] {
            let d = spot_drop_off(inner, outer);
            let back = inner_for(outer, d);
            assert!((back - inner).abs() < 1e-6, "{inner}..{outer}: {back}");
        }
        // No drop-off: just under the outer angle (glTF wants inner < outer).
        assert!((inner_for(30.0, 0.0) - 30.0 * (1.0 - 1e-4)).abs() < 1e-12);
        // Steeper than any cone can fit: the widest smooth cone, from 0.
        assert!(inner_for(30.0, 1e3) < 1e-9);
    }

    #[test]
    fn angles_print_short() {
        assert_eq!(short(25.0), "25");
        assert_eq!(short(17.5), "17.5");
        assert_eq!(short(22.918_311_805_232_9), "22.918");
    }
}
