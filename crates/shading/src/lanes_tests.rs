//! The model over lanes against the scalar model, bit for bit, in f32 and f64 and in both
//! builds of the lanes (AVX2 where the CPU has it, and the baseline): random points,
//! normals, views, materials and lights, with the edge cases placed on purpose (a point light
//! at a lane's point, lanes on the spot's cutoff, back faces, zero exponents, inactive lanes).

use lumen_testkit_base::SplitMix as Rng;

macro_rules! lanes_agree {
    ($name:ident, $m:path, $narrow:expr) => {
        #[test]
        fn $name() {
            use $m::*;
            lumen_wide::set_baseline($narrow);
            let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
            let vec3 = |rng: &mut Rng, r: f64| {
                Vec3::new(
                    rng.range_f64(-r, r) as Real,
                    rng.range_f64(-r, r) as Real,
                    rng.range_f64(-r, r) as Real,
                )
            };
            let materials = [
                Material {
                    diffuse: Vec3::new(0.64, 0.28, 0.2),
                    specular: Vec3::new(0.3, 0.3, 0.3),
                    k_spec: 0.3125,
                    ..Material::default()
                },
                Material {
                    emission: Vec3::new(0.1, 0.0, 0.2),
                    ambient: Vec3::splat(0.035),
                    diffuse: Vec3::splat(0.56),
                    k_trans: 0.5,
                    ..Material::default()
                },
                Material {
                    diffuse: Vec3::new(0.5, 0.0, 0.25),
                    specular: Vec3::new(0.0, 0.0, 1.0),
                    k_spec: 0.0,
                    k_trans: 1.0,
                    ..Material::default()
                },
            ];
            let mut checked = [0usize; 4];
            for trial in 0..200 {
                let position = vec3(&mut rng, 4.0);
                let axis = vec3(&mut rng, 1.0);
                let lights = [
                    Light::Directional(DirectionalLight {
                        direction: vec3(&mut rng, 1.0).normalize(),
                        color: Vec3::new(0.6, 0.6, 0.55),
                    }),
                    Light::Point(PointLight {
                        position,
                        color: Vec3::new(0.9, 0.85, 0.8),
                        attenuation: Attenuation::new(1.0, 0.25, 0.05),
                    }),
                    Light::Spot(SpotLight::new(
                        position,
                        axis,
                        Vec3::new(0.7, 0.8, 1.0),
                        Attenuation::new(1.0, 0.0, 0.02),
                        rng.range_f64(5.0, 80.0) as Real,
                        [0.0, 0.03125, 0.5][rng.below(3) as usize] as Real,
                    )),
                ];
                let mut s = Surfaces::default();
                let mut lanes = Vec::new();
                for k in 0..LANES {
                    let m = &materials[rng.below(3) as usize];
                    let v = vec3(&mut rng, 1.0).normalize();
                    let n = face_forward(vec3(&mut rng, 1.0).normalize(), v);
                    let p = match rng.below(8) {
                        // The point light sits at this point.
                        0 => position,
                        // On the spot's axis, or on its cutoff cone (as nearly as rounding allows).
                        1 => position + axis.normalize() * rng.range_f64(0.5, 3.0) as Real,
                        _ => vec3(&mut rng, 4.0),
                    };
                    if rng.below(10) == 0 {
                        lanes.push(None);
                        continue;
                    }
                    s.set(k, p, n, v, m);
                    lanes.push(Some((p, n, v, m)));
                }
                let mut sums = TermSums::default();
                let mut reached: Vec<Vec<LightTerms>> = vec![Vec::new(); LANES];
                let mut out = LightLanes::default();
                for light in &lights {
                    light.lanes(&s, &mut out);
                    let mut reaches = [false; LANES];
                    for (k, lane) in lanes.iter().enumerate() {
                        let Some((p, n, v, m)) = lane else {
                            assert!(!out.sampled[k], "inactive lane {k} sampled");
                            continue;
                        };
                        let sample = light.sample(*p);
                        assert_eq!(out.sampled[k], sample.is_some(), "trial {trial} lane {k}");
                        let Some(sample) = sample else {
                            checked[0] += 1;
                            continue;
                        };
                        let want = light_terms(m, *n, *v, &sample);
                        let bits = |t: LightTerms| {
                            [t.diffuse, t.specular, t.transmission]
                                .map(|c| c.to_array().map(|x| x.to_bits()))
                        };
                        assert_eq!(bits(out.terms.get(k)), bits(want), "trial {trial} lane {k}");
                        assert_eq!(out.ld.get(k), sample.ld);
                        assert_eq!(out.distance[k].to_bits(), sample.distance.to_bits());
                        assert_eq!(out.contributes(k), !want.is_zero());
                        checked[1 + (!want.is_zero()) as usize] += 1;
                        // Occlusion is the caller's: half the lanes are taken as occluded.
                        if out.contributes(k) && rng.below(2) == 0 {
                            reaches[k] = true;
                            reached[k].push(want);
                        }
                    }
                    sums.add(&out, &reaches);
                }
                for (k, lane) in lanes.iter().enumerate() {
                    let Some((_, _, _, m)) = lane else { continue };
                    let ambient = Vec3::new(1.0, 0.5, 0.25);
                    let want = shade(m, ambient, reached[k].iter().copied());
                    let got = sums.terms(k, m, ambient);
                    assert_eq!(
                        got.total().to_array().map(|x| x.to_bits()),
                        want.total().to_array().map(|x| x.to_bits()),
                        "trial {trial} lane {k}"
                    );
                    checked[3] += reached[k].len();
                }
            }
            // Every case was met: light at P, zero terms, contributing lights, sums of several.
            assert!(checked.iter().all(|&c| c > 100), "{checked:?}");
        }
    };
}

// On a CPU with AVX2 the lanes run in its build unless told otherwise; both builds are checked.
lanes_agree!(
    lanes_agree_with_the_scalar_model_in_f32,
    crate::single,
    false
);
lanes_agree!(
    lanes_agree_with_the_scalar_model_in_f64,
    crate::double,
    false
);
lanes_agree!(
    baseline_lanes_agree_with_the_scalar_model_in_f32,
    crate::single,
    true
);
lanes_agree!(
    baseline_lanes_agree_with_the_scalar_model_in_f64,
    crate::double,
    true
);
