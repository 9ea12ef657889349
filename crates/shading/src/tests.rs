//! Unit tests of the five-term luminance model against values worked out by hand
//! from the scene contract (`scene-format.md` §3).
//!
//! Unless a test says otherwise the geometry is: hit point `P` at the origin, surface
//! normal `n = +Y`, viewer looking straight down (`v = -Y`). Light directions are built
//! from 30/45/60 degree angles so that `n · -ld` is 1, 1/2, √½ or √3/2.

use super::*;

/// `√½` (f32): cos 45°.
const H: f32 = std::f32::consts::FRAC_1_SQRT_2;
/// `√3/2` (f32): cos 30° = sin 60°.
const SQRT3_2: f32 = 0.866_025_4;
/// `√3` (f32).
const SQRT3: f32 = 1.732_050_8;

/// A diffuse response with three distinct, binary-friendly channels.
const MD: Vec3 = Vec3::new(0.8, 0.4, 0.2);
/// A specular response with three distinct, binary-friendly channels.
const MS: Vec3 = Vec3::new(1.0, 0.5, 0.25);

/// Component-wise `actual ≈ expected` within 1e-6 relative (absolute below 1).
#[track_caller]
fn assert_near(actual: Vec3, expected: Vec3) {
    let ok = (0..3).all(|i| (actual[i] - expected[i]).abs() <= 1e-6 * expected[i].abs().max(1.0));
    assert!(ok, "got {actual:?}, expected {expected:?}");
}

fn directional(direction: Vec3, color: Rgb) -> Light {
    Light::Directional(DirectionalLight { direction, color })
}

fn point(position: Vec3, color: Rgb, attenuation: Attenuation) -> Light {
    Light::Point(PointLight {
        position,
        color,
        attenuation,
    })
}

fn diffuse_only(md: Rgb) -> Material {
    Material {
        diffuse: md,
        ..Material::default()
    }
}

/// The terms of `light` at the origin with normal `n` and view direction `v`.
#[track_caller]
fn terms_at_origin(light: &Light, m: &Material, n: Vec3, v: Vec3) -> LightTerms {
    let s = light.sample(Vec3::ZERO).expect("light is not at P");
    light.terms(m, n, v, &s)
}

// ---------------------------------------------------------------- emission and ambient

#[test]
fn emission_alone_is_the_total() {
    let m = Material {
        emission: Vec3::new(0.25, 0.5, 1.0),
        ambient: Vec3::ONE,
        diffuse: MD,
        specular: MS,
        k_spec: 0.25,
        k_trans: 0.5,
    };
    let t = shade(&m, Vec3::ZERO, []);
    // No lights, a = 0: luminance = me exactly (k_trans does not scale emission).
    assert_eq!(t.total(), Vec3::new(0.25, 0.5, 1.0));
    assert_eq!(t.ambient, Vec3::ZERO);
    assert_eq!(t.diffuse, Vec3::ZERO);
    assert_eq!(t.specular, Vec3::ZERO);
    assert_eq!(t.transmission, Vec3::ZERO);
}

#[test]
fn ambient_alone_is_a_times_ma() {
    let m = Material {
        ambient: Vec3::new(0.2, 0.4, 0.1),
        diffuse: MD,
        k_trans: 0.5, // must not scale the ambient term
        ..Material::default()
    };
    let t = shade(&m, Vec3::new(0.5, 0.25, 2.0), []);
    // a·ma = (0.5·0.2, 0.25·0.4, 2·0.1) = (0.1, 0.1, 0.2)
    assert_near(t.ambient, Vec3::new(0.1, 0.1, 0.2));
    assert_near(t.total(), Vec3::new(0.1, 0.1, 0.2));
}

// ---------------------------------------------------------------- directional lights

#[test]
fn directional_sample_has_no_attenuation_spot_or_distance() {
    let ld = Vec3::new(SQRT3_2, -0.5, 0.0);
    let s = directional(ld, Vec3::ONE)
        .sample(Vec3::new(5.0, -3.0, 1.0))
        .unwrap();
    assert_eq!(s.ld, ld);
    assert_eq!(s.attenuation, 1.0);
    assert_eq!(s.spot, 1.0);
    assert_eq!(s.distance, f32::INFINITY);
}

#[test]
fn directional_light_at_60_degrees_from_the_normal() {
    // ld 60° from -n: n·-ld = 0·(-√3/2) + 1·0.5 + 0 = 0.5 exactly.
    let light = directional(Vec3::new(SQRT3_2, -0.5, 0.0), Vec3::new(1.0, 0.5, 2.0));
    let m = diffuse_only(MD);
    let lt = terms_at_origin(&light, &m, Vec3::Y, Vec3::NEG_Y);
    // R_D = md·l·0.5 = (0.8·1, 0.4·0.5, 0.2·2)·0.5 = (0.4, 0.1, 0.2)
    assert_near(lt.diffuse, Vec3::new(0.4, 0.1, 0.2));
    assert_eq!(lt.specular, Vec3::ZERO); // ms = 0
    assert_eq!(lt.transmission, Vec3::ZERO); // k_trans = 0
                                             // k_trans = 0: luminance = R_D
    assert_near(
        shade(&m, Vec3::ZERO, [lt]).total(),
        Vec3::new(0.4, 0.1, 0.2),
    );
}

// ---------------------------------------------------------------- point lights, attenuation

/// `(A, R_D)` of a white point light `d` above the origin, md = (0.5, 0.25, 1).
fn point_above(d: f32, attenuation: Attenuation) -> (f32, Vec3) {
    let light = point(Vec3::new(0.0, d, 0.0), Vec3::ONE, attenuation);
    let s = light.sample(Vec3::ZERO).unwrap();
    // P - P_L = (0, -d, 0): ld = -Y exactly, distance d, n·-ld = 1.
    assert_eq!(s.ld, Vec3::NEG_Y);
    assert_eq!(s.distance, d);
    assert_eq!(s.spot, 1.0);
    let m = diffuse_only(Vec3::new(0.5, 0.25, 1.0));
    (
        s.attenuation,
        light.terms(&m, Vec3::Y, Vec3::NEG_Y, &s).diffuse,
    )
}

#[test]
fn point_light_constant_attenuation_only() {
    // A = 1/ca = 1/2 at any distance.
    for d in [2.0, 4.0] {
        let (a, rd) = point_above(d, Attenuation::new(2.0, 0.0, 0.0));
        assert_eq!(a, 0.5);
        assert_eq!(rd, Vec3::new(0.25, 0.125, 0.5)); // 0.5·md
    }
}

#[test]
fn point_light_linear_attenuation_only() {
    // A = 1/(la·d): d = 2 -> 1/2, d = 4 -> 1/4.
    let (a, rd) = point_above(2.0, Attenuation::new(0.0, 1.0, 0.0));
    assert_eq!(a, 0.5);
    assert_eq!(rd, Vec3::new(0.25, 0.125, 0.5)); // 0.5·md
    let (a, rd) = point_above(4.0, Attenuation::new(0.0, 1.0, 0.0));
    assert_eq!(a, 0.25);
    assert_eq!(rd, Vec3::new(0.125, 0.0625, 0.25)); // 0.25·md
}

#[test]
fn point_light_quadratic_attenuation_only() {
    // A = 1/(ga·d²): d = 2 -> 1/4, d = 4 -> 1/16.
    let (a, rd) = point_above(2.0, Attenuation::new(0.0, 0.0, 1.0));
    assert_eq!(a, 0.25);
    assert_eq!(rd, Vec3::new(0.125, 0.0625, 0.25)); // 0.25·md
    let (a, rd) = point_above(4.0, Attenuation::new(0.0, 0.0, 1.0));
    assert_eq!(a, 0.0625);
    assert_eq!(rd, Vec3::new(0.031_25, 0.015_625, 0.0625)); // md/16
}

#[test]
fn point_light_combined_attenuation() {
    let att = Attenuation::new(1.0, 0.5, 0.25);
    // d = 2: 1 + 0.5·2 + 0.25·4 = 3 -> A = 1/3
    let (a, rd) = point_above(2.0, att);
    assert!((a - 1.0 / 3.0).abs() <= 1e-7);
    assert_near(rd, Vec3::new(0.5, 0.25, 1.0) / 3.0);
    // d = 3: 1 + 0.5·3 + 0.25·9 = 4.75 -> A = 4/19 ≈ 0.210526
    let (a, rd) = point_above(3.0, att);
    assert!((a - 4.0 / 19.0).abs() <= 1e-7);
    assert_near(rd, Vec3::new(0.5, 0.25, 1.0) * (4.0 / 19.0));
    // The default is no attenuation: (1, 0, 0).
    assert_eq!(Attenuation::default(), Attenuation::new(1.0, 0.0, 0.0));
}

#[test]
fn point_light_at_45_degrees() {
    // P_L = (-2, 2, 0): d = 2√2, ld = (√½, -√½, 0), n·-ld = √½.
    // la = 1: A = 1/(2√2); A·cos = 1/(2√2)·1/√2 = 1/4.
    let light = point(
        Vec3::new(-2.0, 2.0, 0.0),
        Vec3::ONE,
        Attenuation::new(0.0, 1.0, 0.0),
    );
    let s = light.sample(Vec3::ZERO).unwrap();
    assert!((s.distance - 2.828_427).abs() <= 1e-6);
    assert_near(s.ld, Vec3::new(H, -H, 0.0));
    let lt = light.terms(&diffuse_only(MD), Vec3::Y, Vec3::NEG_Y, &s);
    assert_near(lt.diffuse, MD * 0.25); // (0.2, 0.1, 0.05)
}

// ---------------------------------------------------------------- spot lights

/// A white spot 2 above the origin (ld = -Y, d = 2, A = 1) with axis `lo`.
fn spot_above(lo: Vec3, cutoff_degrees: f32, drop_off: f32) -> Light {
    Light::Spot(SpotLight::new(
        Vec3::new(0.0, 2.0, 0.0),
        lo,
        Vec3::ONE,
        Attenuation::default(),
        cutoff_degrees,
        drop_off,
    ))
}

/// Axis 30° off -Y: ld·lo = (-1)·(-√3/2) = cos 30° ≈ 0.8660254 for ld = -Y.
const AXIS_30: Vec3 = Vec3::new(0.5, -SQRT3_2, 0.0);

#[test]
fn spot_new_converts_the_scene_quantities() {
    let s = SpotLight::new(
        Vec3::ZERO,
        Vec3::NEG_Y,
        Vec3::ONE,
        Attenuation::default(),
        60.0,
        0.25,
    );
    // cos 60° = 0.5 (f32 gives 0.49999997, which is <= 0.5: a dot of exactly 0.5 is inside).
    assert!((s.cos_cutoff - 0.5).abs() <= 1e-7);
    assert!(s.cos_cutoff <= 0.5);
    // 128·0.25 = 32
    assert_eq!(s.exponent, 32.0);
    // The scene file's axis need not be unit; lo is the normalized axis.
    let s = SpotLight::new(
        Vec3::ZERO,
        Vec3::new(0.0, -2.0, 0.0),
        Vec3::ONE,
        Attenuation::default(),
        60.0,
        0.0,
    );
    assert_eq!(s.direction, Vec3::NEG_Y);
    // So on the axis ld·lo = 1 and SP = 1^1 = 1 (an unnormalized axis would give 2).
    let on_axis = SpotLight { exponent: 1.0, ..s };
    assert_eq!(on_axis.spot_factor(Vec3::NEG_Y), 1.0);
}

#[test]
fn spot_inside_with_drop_off_zero_is_a_flat_cone() {
    // θ = 30° < CO = 60°, DO = 0: SP = (cos 30°)^0 = 1.
    let light = spot_above(AXIS_30, 60.0, 0.0);
    let s = light.sample(Vec3::ZERO).unwrap();
    assert_eq!(s.spot, 1.0);
    assert_eq!(s.attenuation, 1.0);
    // R_D = A·SP·md·l·1 = md
    assert_near(
        light
            .terms(&diffuse_only(MD), Vec3::Y, Vec3::NEG_Y, &s)
            .diffuse,
        MD,
    );
}

#[test]
fn spot_drop_off_gives_cos_to_the_128_do() {
    // DO = 1/128 -> exponent 1: SP = cos 30° = √3/2
    let light = spot_above(AXIS_30, 60.0, 1.0 / 128.0);
    let s = light.sample(Vec3::ZERO).unwrap();
    assert!((s.spot - SQRT3_2).abs() <= 1e-6);
    let lt = light.terms(&diffuse_only(MD), Vec3::Y, Vec3::NEG_Y, &s);
    assert_near(lt.diffuse, MD * SQRT3_2); // (0.69282, 0.34641, 0.17321)
                                           // DO = 2/128 -> exponent 2: SP = cos² 30° = 3/4
    let s = spot_above(AXIS_30, 60.0, 2.0 / 128.0)
        .sample(Vec3::ZERO)
        .unwrap();
    assert!((s.spot - 0.75).abs() <= 1e-6);
}

#[test]
fn spot_exactly_at_the_cutoff_counts_as_inside() {
    // P_L = (-√3, 1, 0): P - P_L = (√3, -1, 0), d = √(3 + 1) = 2 (exact in f32),
    // ld = (√3/2, -0.5, 0), lo = -Y: ld·lo = 0.5 exactly = cos 60°. A = 1, n·-ld = 0.5.
    let spot = |drop_off| {
        Light::Spot(SpotLight::new(
            Vec3::new(-SQRT3, 1.0, 0.0),
            Vec3::NEG_Y,
            Vec3::ONE,
            Attenuation::default(),
            60.0,
            drop_off,
        ))
    };
    let m = diffuse_only(MD);
    let s = spot(0.0).sample(Vec3::ZERO).unwrap();
    assert_eq!(s.distance, 2.0);
    assert_eq!(s.ld.dot(Vec3::NEG_Y), 0.5); // the geometry is exactly at the cutoff
                                            // DO = 0: SP = 0.5^0 = 1; R_D = md·0.5
    assert_eq!(s.spot, 1.0);
    assert_near(
        spot(0.0).terms(&m, Vec3::Y, Vec3::NEG_Y, &s).diffuse,
        MD * 0.5,
    );
    // DO = 1/128: SP = 0.5; R_D = md·0.5·0.5 = (0.2, 0.1, 0.05)
    let s = spot(1.0 / 128.0).sample(Vec3::ZERO).unwrap();
    assert_eq!(s.spot, 0.5);
    assert_near(
        spot(1.0 / 128.0)
            .terms(&m, Vec3::Y, Vec3::NEG_Y, &s)
            .diffuse,
        Vec3::new(0.2, 0.1, 0.05),
    );
    // DO = 2/128: SP = 0.25
    assert_eq!(spot(2.0 / 128.0).sample(Vec3::ZERO).unwrap().spot, 0.25);
}

#[test]
fn spot_cutoff_boundary_is_inclusive() {
    // cos CO set to exactly 0.5; ld·lo = 0.5 is inside, one ulp below is outside.
    let spot = SpotLight {
        position: Vec3::ZERO,
        direction: Vec3::NEG_Y,
        color: Vec3::ONE,
        attenuation: Attenuation::default(),
        cos_cutoff: 0.5,
        exponent: 0.0,
    };
    assert_eq!(spot.spot_factor(Vec3::new(SQRT3_2, -0.5, 0.0)), 1.0);
    assert_eq!(
        spot.spot_factor(Vec3::new(SQRT3_2, -0.499_999_97, 0.0)),
        0.0
    );
}

#[test]
fn spot_just_outside_the_cutoff_is_zero() {
    // Axis with ld·lo = 0.4999 < cos 60° (θ ≈ 60.007°): SP = 0, even with DO = 0.
    let lo = Vec3::new(0.866_083_1, -0.4999, 0.0);
    for drop_off in [0.0, 1.0 / 128.0] {
        let light = spot_above(lo, 60.0, drop_off);
        let s = light.sample(Vec3::ZERO).unwrap();
        assert_eq!(s.spot, 0.0);
        let m = Material {
            diffuse: MD,
            specular: MS,
            ..Material::default()
        };
        assert_eq!(
            light.terms(&m, Vec3::Y, Vec3::NEG_Y, &s),
            LightTerms::default()
        );
    }
}

#[test]
fn spot_with_90_degree_cutoff_is_zero_at_and_behind_its_plane() {
    let spot = SpotLight::new(
        Vec3::ZERO,
        Vec3::NEG_Y,
        Vec3::ONE,
        Attenuation::default(),
        90.0,
        0.0,
    );
    // ld ⟂ lo: max(0, 0)^0 = 0 by the contract (not 1).
    assert_eq!(spot.spot_factor(Vec3::X), 0.0);
    // ld·lo = -0.5: 0.
    assert_eq!(spot.spot_factor(Vec3::new(SQRT3_2, 0.5, 0.0)), 0.0);
    // ld·lo = 0.5: inside, flat.
    assert_eq!(spot.spot_factor(Vec3::new(SQRT3_2, -0.5, 0.0)), 1.0);
}

// ---------------------------------------------------------------- specular

fn shiny(k_spec: f32) -> Material {
    Material {
        specular: MS,
        k_spec,
        ..Material::default()
    }
}

#[test]
fn specular_with_the_viewer_along_the_mirror_direction() {
    // ld = -Y: dr = -Y + 2·1·Y = Y; v = -Y: -v·dr = 1, so 1^32 = 1 and R_S = A·SP·ms·l.
    let m = shiny(0.25);
    assert_eq!(m.specular_exponent(), 32.0);
    let light = directional(Vec3::NEG_Y, Vec3::splat(2.0));
    // A = SP = 1: R_S = ms·2 = (2, 1, 0.5)
    assert_eq!(
        terms_at_origin(&light, &m, Vec3::Y, Vec3::NEG_Y).specular,
        Vec3::new(2.0, 1.0, 0.5)
    );
    // Point light 2 above, ga = 1: A = 1/4, R_S = ms·2/4 = (0.5, 0.25, 0.125)
    let light = point(
        Vec3::new(0.0, 2.0, 0.0),
        Vec3::splat(2.0),
        Attenuation::new(0.0, 0.0, 1.0),
    );
    assert_eq!(
        terms_at_origin(&light, &m, Vec3::Y, Vec3::NEG_Y).specular,
        Vec3::new(0.5, 0.25, 0.125)
    );
}

#[test]
fn specular_at_60_degrees_off_the_mirror_direction() {
    // ld = -Y, dr = Y; -v = (√3/2, 0.5, 0) (60° from dr): -v·dr = 0.5 exactly; n·v = -0.5 <= 0.
    let light = directional(Vec3::NEG_Y, Vec3::ONE);
    let v = Vec3::new(-SQRT3_2, -0.5, 0.0);
    assert_eq!(face_forward(Vec3::Y, v), Vec3::Y);
    // k_spec = 1/128 -> exponent 1: R_S = 0.5·ms = (0.5, 0.25, 0.125)
    assert_near(
        terms_at_origin(&light, &shiny(1.0 / 128.0), Vec3::Y, v).specular,
        MS * 0.5,
    );
    // k_spec = 2/128 -> exponent 2: R_S = 0.25·ms
    assert_near(
        terms_at_origin(&light, &shiny(2.0 / 128.0), Vec3::Y, v).specular,
        MS * 0.25,
    );
    // k_spec = 1/4 -> exponent 32: 0.5^32 = 2^-32
    assert_near(
        terms_at_origin(&light, &shiny(0.25), Vec3::Y, v).specular,
        MS * (1.0 / 4_294_967_296.0),
    );
}

#[test]
fn specular_at_45_degrees_off_the_mirror_direction() {
    // ld = (√½, -√½, 0): dr = (√½, √½, 0); v = -Y: -v·dr = √½.
    let light = directional(Vec3::new(H, -H, 0.0), Vec3::ONE);
    // exponent 1: R_S = √½·ms
    assert_near(
        terms_at_origin(&light, &shiny(1.0 / 128.0), Vec3::Y, Vec3::NEG_Y).specular,
        MS * H,
    );
    // exponent 2: R_S = ½·ms
    assert_near(
        terms_at_origin(&light, &shiny(2.0 / 128.0), Vec3::Y, Vec3::NEG_Y).specular,
        MS * 0.5,
    );
}

#[test]
fn specular_with_k_spec_zero_is_a_flat_highlight() {
    let m = Material {
        diffuse: MD,
        ..shiny(0.0)
    };
    // ld = -Y, -v at 60° from dr = Y: -v·dr = 0.5 > 0 -> 0.5^0 = 1: R_S = ms·l = ms
    let light = directional(Vec3::NEG_Y, Vec3::ONE);
    let lt = terms_at_origin(&light, &m, Vec3::Y, Vec3::new(-SQRT3_2, -0.5, 0.0));
    assert_eq!(lt.specular, MS);

    // ld = (√½, -√½, 0), dr = (√½, √½, 0).
    let light = directional(Vec3::new(H, -H, 0.0), Vec3::ONE);
    // -v = (-√½, √½, 0): -v·dr = -½ + ½ = 0 -> max(0, 0)^0 = 0; n·v = -√½ <= 0.
    let lt = terms_at_origin(&light, &m, Vec3::Y, Vec3::new(H, -H, 0.0));
    assert_eq!(lt.specular, Vec3::ZERO);
    assert_near(lt.diffuse, MD * H); // the light is in front: n·-ld = √½
                                     // -v = (-√3/2, 0.5, 0): -v·dr = √½·(0.5 - √3/2) < 0 -> 0; n·v = -0.5 <= 0.
    let lt = terms_at_origin(&light, &m, Vec3::Y, Vec3::new(SQRT3_2, -0.5, 0.0));
    assert_eq!(lt.specular, Vec3::ZERO);
}

// ---------------------------------------------------------------- light behind the surface

#[test]
fn light_behind_an_opaque_surface_contributes_nothing() {
    let m = Material {
        diffuse: MD,
        specular: MS,
        k_spec: 0.0, // a flat highlight would show any leak
        k_trans: 0.0,
        ..Material::default()
    };
    // ld = +Y (n·-ld = -1) and ld 60° behind (n·-ld = -0.5). For the second, dr would be
    // (√3/2, -0.5, 0) and -v = (√3/2, -0.5, 0) would see it head-on: still 0.
    for (ld, v) in [
        (Vec3::Y, Vec3::NEG_Y),
        (Vec3::new(SQRT3_2, 0.5, 0.0), Vec3::new(-SQRT3_2, 0.5, 0.0)),
    ] {
        let lt = terms_at_origin(&directional(ld, Vec3::ONE), &m, Vec3::Y, v);
        assert_eq!(lt.diffuse, Vec3::ZERO);
        assert_eq!(lt.specular, Vec3::ZERO);
        assert_eq!(lt.transmission, Vec3::ZERO);
        assert!(lt.is_zero());
    }
}

#[test]
fn grazing_light_contributes_nothing() {
    // ld = X: n·-ld = 0: diffuse 0, specular 0 (not > 0), transmission max(0, -0) = 0.
    let m = Material {
        diffuse: MD,
        specular: MS,
        k_trans: 0.5,
        ..Material::default()
    };
    assert!(terms_at_origin(&directional(Vec3::X, Vec3::ONE), &m, Vec3::Y, Vec3::NEG_Y).is_zero());
}

#[test]
fn thin_surface_lit_from_behind_transmits() {
    let m = Material {
        diffuse: MD,
        specular: MS,
        k_spec: 0.0,
        k_trans: 0.5,
        ..Material::default()
    };
    // Directional 60° behind: n·-ld = -0.5, |cos| = 0.5.
    // R_T = k_trans·A·SP·md·l·0.5 = 0.5·0.5·md = (0.2, 0.1, 0.05)
    let lt = terms_at_origin(
        &directional(Vec3::new(SQRT3_2, 0.5, 0.0), Vec3::ONE),
        &m,
        Vec3::Y,
        Vec3::NEG_Y,
    );
    assert_near(lt.transmission, Vec3::new(0.2, 0.1, 0.05));
    assert_eq!(lt.diffuse, Vec3::ZERO);
    assert_eq!(lt.specular, Vec3::ZERO);
    // Point light 2 below, ga = 1: A = 1/4, ld = +Y, |cos| = 1.
    // R_T = 0.5·0.25·md = (0.1, 0.05, 0.025)
    let below = point(
        Vec3::new(0.0, -2.0, 0.0),
        Vec3::ONE,
        Attenuation::new(0.0, 0.0, 1.0),
    );
    let lt = terms_at_origin(&below, &m, Vec3::Y, Vec3::NEG_Y);
    assert_near(lt.transmission, Vec3::new(0.1, 0.05, 0.025));
    assert_eq!(lt.diffuse, Vec3::ZERO);
}

#[test]
fn transmissive_surface_scales_diffuse_from_the_front_by_one_minus_k_trans() {
    let m = Material {
        diffuse: MD,
        k_trans: 0.5,
        ..Material::default()
    };
    // Light straight above: R_D = md·1 = md (unscaled per light), R_T = 0.
    let lt = terms_at_origin(
        &directional(Vec3::NEG_Y, Vec3::ONE),
        &m,
        Vec3::Y,
        Vec3::NEG_Y,
    );
    assert_eq!(lt.diffuse, MD);
    assert_eq!(lt.transmission, Vec3::ZERO);
    // Luminance diffuse = (1 - 0.5)·md = (0.4, 0.2, 0.1)
    let t = shade(&m, Vec3::ZERO, [lt]);
    assert_near(t.diffuse, Vec3::new(0.4, 0.2, 0.1));
    assert_near(t.total(), Vec3::new(0.4, 0.2, 0.1));
}

// ---------------------------------------------------------------- vector helpers

#[test]
fn face_forward_flips_the_normal_only_when_n_dot_v_is_positive() {
    // n·v = -1: kept
    assert_eq!(face_forward(Vec3::Y, Vec3::NEG_Y), Vec3::Y);
    // n·v = 1: flipped
    assert_eq!(face_forward(Vec3::Y, Vec3::Y), Vec3::NEG_Y);
    // n·v = 0.5: flipped; n·v = -0.5: kept
    assert_eq!(
        face_forward(Vec3::Y, Vec3::new(SQRT3_2, 0.5, 0.0)),
        Vec3::NEG_Y
    );
    assert_eq!(
        face_forward(Vec3::Y, Vec3::new(SQRT3_2, -0.5, 0.0)),
        Vec3::Y
    );
    // n·v = 0: kept (only n·v > 0 flips)
    assert_eq!(face_forward(Vec3::Y, Vec3::X), Vec3::Y);
}

#[test]
fn reflect_mirrors_ld_about_the_normal() {
    // 45°: (√½, -√½, 0) + 2·√½·Y = (√½, √½, 0)
    assert_eq!(
        reflect(Vec3::new(H, -H, 0.0), Vec3::Y),
        Vec3::new(H, H, 0.0)
    );
    // normal incidence: -Y + 2·1·Y = Y
    assert_eq!(reflect(Vec3::NEG_Y, Vec3::Y), Vec3::Y);
    // 45° normal n = (√½, √½, 0), ld = -Y: -Y + 2·√½·n = (1, 0, 0)
    assert_near(reflect(Vec3::NEG_Y, Vec3::new(H, H, 0.0)), Vec3::X);
    // 60°: (√3/2, -0.5, 0) -> (√3/2, 0.5, 0)
    assert_eq!(
        reflect(Vec3::new(SQRT3_2, -0.5, 0.0), Vec3::Y),
        Vec3::new(SQRT3_2, 0.5, 0.0)
    );
}

#[test]
fn pow_pos_edge_cases() {
    // x <= 0 gives 0, for e = 0 as well as e > 0.
    assert_eq!(pow_pos(0.0, 0.0), 0.0);
    assert_eq!(pow_pos(-0.0, 0.0), 0.0);
    assert_eq!(pow_pos(-1.0, 0.0), 0.0);
    assert_eq!(pow_pos(0.0, 2.0), 0.0);
    assert_eq!(pow_pos(-0.5, 2.0), 0.0); // max(0, -0.5)² = 0, not 0.25
                                         // x > 0, e = 0: 1
    assert_eq!(pow_pos(0.5, 0.0), 1.0);
    assert_eq!(pow_pos(1e-30, 0.0), 1.0);
    // x > 0, e > 0: x^e
    assert_eq!(pow_pos(0.5, 1.0), 0.5);
    assert_eq!(pow_pos(0.5, 2.0), 0.25);
    assert_eq!(pow_pos(0.25, 0.5), 0.5);
    assert_eq!(pow_pos(2.0, 3.0), 8.0);
}

// ---------------------------------------------------------------- lights at P

#[test]
fn point_and_spot_lights_exactly_at_p_contribute_nothing() {
    let p = Vec3::new(1.0, 2.0, 3.0);
    assert_eq!(point(p, Vec3::ONE, Attenuation::default()).sample(p), None);
    let spot = SpotLight::new(p, Vec3::NEG_Y, Vec3::ONE, Attenuation::default(), 90.0, 0.0);
    assert_eq!(Light::Spot(spot).sample(p), None);
    // A light at P is simply left out: luminance = me + a·ma.
    let m = Material {
        emission: Vec3::splat(0.25),
        diffuse: Vec3::ONE,
        ..Material::default()
    };
    let lights = [point(p, Vec3::ONE, Attenuation::default())];
    let terms = lights
        .iter()
        .filter_map(|l| l.sample(p).map(|s| l.terms(&m, Vec3::Y, Vec3::NEG_Y, &s)));
    assert_eq!(shade(&m, Vec3::ZERO, terms).total(), Vec3::splat(0.25));
}

// ---------------------------------------------------------------- sums and the total

#[test]
fn two_lights_sum() {
    let m = Material {
        diffuse: MD,
        specular: MS,
        k_spec: 1.0 / 128.0, // exponent 1
        ..Material::default()
    };
    // Light 1: ld = -Y, l = 1: R_D = md·1, dr = Y, -v·dr = 1: R_S = ms.
    let l1 = directional(Vec3::NEG_Y, Vec3::ONE);
    // Light 2: ld 60° off, l = 2: R_D = 2·md·0.5 = md; dr = (√3/2, 0.5, 0), -v·dr = 0.5: R_S = 2·ms·0.5 = ms.
    let l2 = directional(Vec3::new(SQRT3_2, -0.5, 0.0), Vec3::splat(2.0));
    let t = shade(
        &m,
        Vec3::ZERO,
        [l1, l2]
            .iter()
            .map(|l| terms_at_origin(l, &m, Vec3::Y, Vec3::NEG_Y)),
    );
    assert_near(t.diffuse, MD * 2.0); // (1.6, 0.8, 0.4)
    assert_near(t.specular, MS * 2.0); // (2, 1, 0.5)
    assert_eq!(t.transmission, Vec3::ZERO);
    assert_near(t.total(), Vec3::new(3.6, 1.8, 0.9));
}

#[test]
fn all_five_terms() {
    let m = Material {
        emission: Vec3::new(0.1, 0.2, 0.3),
        ambient: Vec3::new(0.5, 0.5, 1.0),
        diffuse: MD,
        specular: MS,
        k_spec: 1.0 / 128.0, // exponent 1
        k_trans: 0.25,
    };
    let a = Vec3::new(0.2, 0.4, 0.5);
    // Viewer at 60° from the normal: v = (-√3/2, -0.5, 0), n·v = -0.5, so n = Y is kept.
    let v = Vec3::new(-SQRT3_2, -0.5, 0.0);
    let n = face_forward(Vec3::Y, v);
    assert_eq!(n, Vec3::Y);
    // In front: point 2 above, l = 2, ga = 1: A = 1/4, A·l = 0.5, ld = -Y, n·-ld = 1.
    //   R_D = 0.5·md = (0.4, 0.2, 0.1); dr = Y, -v·dr = 0.5: R_S = 0.5·ms·0.5 = (0.25, 0.125, 0.0625).
    let front = point(
        Vec3::new(0.0, 2.0, 0.0),
        Vec3::splat(2.0),
        Attenuation::new(0.0, 0.0, 1.0),
    );
    // Behind: directional ld = +Y, l = 1: R_T = 0.25·md·1 = (0.2, 0.1, 0.05).
    let behind = directional(Vec3::Y, Vec3::ONE);
    let t = shade(
        &m,
        a,
        [front, behind].iter().map(|l| terms_at_origin(l, &m, n, v)),
    );
    assert_eq!(t.emission, Vec3::new(0.1, 0.2, 0.3)); // me
    assert_near(t.ambient, Vec3::new(0.1, 0.2, 0.5)); // a·ma
    assert_near(t.diffuse, Vec3::new(0.3, 0.15, 0.075)); // (1 - 0.25)·(0.4, 0.2, 0.1)
    assert_near(t.specular, Vec3::new(0.25, 0.125, 0.0625));
    assert_near(t.transmission, Vec3::new(0.2, 0.1, 0.05));
    // r: 0.1 + 0.1 + 0.3 + 0.25 + 0.2 = 0.95
    // g: 0.2 + 0.2 + 0.15 + 0.125 + 0.1 = 0.775
    // b: 0.3 + 0.5 + 0.075 + 0.0625 + 0.05 = 0.9875
    assert_near(t.total(), Vec3::new(0.95, 0.775, 0.9875));
}

#[test]
fn total_sums_left_to_right_in_contract_order() {
    // f32: 1 + 2^-24 rounds (to even) back to 1, so me + a·ma + ΣR_D left to right is 1,
    // whereas adding the two small terms first would give 1 + 2^-23.
    let tiny = Vec3::splat(1.0 / 16_777_216.0);
    let t = Terms {
        emission: Vec3::ONE,
        ambient: tiny,
        diffuse: tiny,
        specular: Vec3::ZERO,
        transmission: Vec3::ZERO,
    };
    assert_eq!(t.total(), Vec3::ONE);
    // The same with the small terms last (ΣR_S, ΣR_T).
    let t = Terms {
        specular: tiny,
        transmission: tiny,
        ..Terms {
            emission: Vec3::ONE,
            ..Terms::default()
        }
    };
    assert_eq!(t.total(), Vec3::ONE);
}

#[test]
fn light_terms_is_zero() {
    let m = Material {
        diffuse: MD,
        specular: MS,
        ..Material::default()
    };
    // Behind an opaque surface.
    assert!(terms_at_origin(&directional(Vec3::Y, Vec3::ONE), &m, Vec3::Y, Vec3::NEG_Y).is_zero());
    // SP = 0: spot axis pointing away (ld·lo = -1 < cos 30°).
    let away = spot_above(Vec3::Y, 30.0, 0.0);
    assert!(terms_at_origin(&away, &m, Vec3::Y, Vec3::NEG_Y).is_zero());
    // Lit from the front: not zero.
    assert!(!terms_at_origin(
        &directional(Vec3::NEG_Y, Vec3::ONE),
        &m,
        Vec3::Y,
        Vec3::NEG_Y
    )
    .is_zero());
    // Transmission only: not zero.
    let thin = Material { k_trans: 0.5, ..m };
    assert!(!terms_at_origin(
        &directional(Vec3::Y, Vec3::ONE),
        &thin,
        Vec3::Y,
        Vec3::NEG_Y
    )
    .is_zero());
}

#[test]
fn each_kind_has_the_name_the_probe_and_the_page_write() {
    let a = Attenuation::default();
    let kinds = [
        directional(Vec3::Y, Rgb::ONE).kind_name(),
        point(Vec3::ZERO, Rgb::ONE, a).kind_name(),
        spot_above(-Vec3::Y, 30.0, 1.0).kind_name(),
    ];
    assert_eq!(kinds, ["directional", "point", "spot"]);
}
