//! The model, written once over `Real` and `Vec3` (compiled in f32 at the crate root and in f64 as [`crate::double`]).

use super::{Real, Vec3};

/// An RGB triple of linear values (intensities, responses or luminance).
pub type Rgb = Vec3;

/// How a surface responds to light: the material of the scene contract.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Material {
    /// `me`: light the surface gives off by itself.
    pub emission: Rgb,
    /// `ma`: response to the ambient light.
    pub ambient: Rgb,
    /// `md`: diffuse response (also used for transmission).
    pub diffuse: Rgb,
    /// `ms`: specular response.
    pub specular: Rgb,
    /// Shininess; the specular exponent is `128 * k_spec`.
    pub k_spec: Real,
    /// Transmission coefficient in `0..=1`.
    pub k_trans: Real,
}

impl Material {
    /// The exponent of the specular term, `128 · k_spec`.
    #[inline]
    pub fn specular_exponent(&self) -> Real {
        128.0 * self.k_spec
    }
}

/// Distance attenuation `A = 1 / (ca + la·d + ga·d²)` of point and spot lights.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Attenuation {
    /// `ca`, the constant coefficient.
    pub constant: Real,
    /// `la`, the linear coefficient.
    pub linear: Real,
    /// `ga`, the quadratic coefficient.
    pub quadratic: Real,
}

impl Attenuation {
    /// Attenuation with the three coefficients `(ca, la, ga)`.
    pub const fn new(constant: Real, linear: Real, quadratic: Real) -> Self {
        Attenuation {
            constant,
            linear,
            quadratic,
        }
    }

    /// `A` at distance `d`.
    #[inline]
    pub fn factor(&self, d: Real) -> Real {
        1.0 / (self.constant + self.linear * d + self.quadratic * d * d)
    }
}

impl Default for Attenuation {
    /// No attenuation: `(1, 0, 0)`.
    fn default() -> Self {
        Attenuation::new(1.0, 0.0, 0.0)
    }
}

/// A light at infinity: constant direction and intensity everywhere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DirectionalLight {
    /// Unit direction the light falls.
    pub direction: Vec3,
    /// `l`: intensity per channel.
    pub color: Rgb,
}

/// A light at a position, shining equally in all directions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointLight {
    /// `P_L`: where the light is.
    pub position: Vec3,
    /// `l`: intensity per channel.
    pub color: Rgb,
    /// How intensity falls with distance.
    pub attenuation: Attenuation,
}

/// A point light restricted to a cone around its axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpotLight {
    /// `P_L`: where the light is.
    pub position: Vec3,
    /// `lo`: unit axis of the cone.
    pub direction: Vec3,
    /// `l`: intensity per channel.
    pub color: Rgb,
    /// How intensity falls with distance.
    pub attenuation: Attenuation,
    /// `cos(CO)`, the cosine of the cutoff angle.
    pub cos_cutoff: Real,
    /// The spot exponent `128 · DO`.
    pub exponent: Real,
}

impl SpotLight {
    /// A spot light from the scene file's quantities: cutoff `CO` in degrees and drop-off `DO`.
    /// The axis `direction` need not be unit (it is normalized here); it must not be zero.
    pub fn new(
        position: Vec3,
        direction: Vec3,
        color: Rgb,
        attenuation: Attenuation,
        cutoff_degrees: Real,
        drop_off: Real,
    ) -> Self {
        SpotLight {
            position,
            direction: direction.normalize(),
            color,
            attenuation,
            cos_cutoff: cutoff_degrees.to_radians().cos(),
            exponent: 128.0 * drop_off,
        }
    }

    /// The cutoff `CO` in degrees, as the scene file gives it (the inverse of [`SpotLight::new`]).
    pub fn cutoff_degrees(&self) -> Real {
        self.cos_cutoff.clamp(-1.0, 1.0).acos().to_degrees()
    }

    /// The drop-off `DO`, as the scene file gives it.
    pub fn drop_off(&self) -> Real {
        self.exponent / 128.0
    }

    /// `SP`: 0 outside the cone (`ld · lo < cos CO`), else `max(0, ld · lo)^(128·DO)`.
    #[inline]
    pub fn spot_factor(&self, ld: Vec3) -> Real {
        let c = ld.dot(self.direction);
        if c < self.cos_cutoff {
            0.0
        } else {
            pow_pos(c, self.exponent)
        }
    }
}

/// One light of any of the three kinds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// A light at infinity.
    Directional(DirectionalLight),
    /// A light at a point.
    Point(PointLight),
    /// A light at a point, limited to a cone.
    Spot(SpotLight),
}

/// What a light delivers at one point: the vectors and factors of the contract.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// `ld`: unit vector in the direction the light falls at the point.
    pub ld: Vec3,
    /// `d`: distance from the point to the light (infinite for directional lights).
    pub distance: Real,
    /// `A`: distance attenuation (1 for directional lights).
    pub attenuation: Real,
    /// `SP`: the spot effect (1 for directional and point lights).
    pub spot: Real,
    /// `l`: the light's intensity.
    pub color: Rgb,
}

impl LightSample {
    /// `A · SP · l`: the intensity arriving before the surface's response.
    #[inline]
    pub fn arriving(&self) -> Rgb {
        self.attenuation * self.spot * self.color
    }
}

impl Light {
    /// The kind's name as every front end writes it: `directional`, `point` or `spot`.
    pub fn kind_name(&self) -> &'static str {
        match self {
            Light::Directional(_) => "directional",
            Light::Point(_) => "point",
            Light::Spot(_) => "spot",
        }
    }

    /// The light's intensity `l`.
    pub fn color(&self) -> Rgb {
        match self {
            Light::Directional(l) => l.color,
            Light::Point(l) => l.color,
            Light::Spot(l) => l.color,
        }
    }

    /// The light seen from point `p`; `None` when a point or spot light sits exactly at `p`
    /// (it contributes nothing there, by the contract).
    #[inline]
    pub fn sample(&self, p: Vec3) -> Option<LightSample> {
        match self {
            Light::Directional(l) => Some(LightSample {
                ld: l.direction,
                distance: Real::INFINITY,
                attenuation: 1.0,
                spot: 1.0,
                color: l.color,
            }),
            Light::Point(l) => {
                let (ld, d) = towards(l.position, p)?;
                Some(LightSample {
                    ld,
                    distance: d,
                    attenuation: l.attenuation.factor(d),
                    spot: 1.0,
                    color: l.color,
                })
            }
            Light::Spot(l) => {
                let (ld, d) = towards(l.position, p)?;
                Some(LightSample {
                    ld,
                    distance: d,
                    attenuation: l.attenuation.factor(d),
                    spot: l.spot_factor(ld),
                    color: l.color,
                })
            }
        }
    }

    /// The per-light terms `R_D`, `R_S`, `R_T` of this light, unoccluded.
    pub fn terms(&self, m: &Material, n: Vec3, v: Vec3, s: &LightSample) -> LightTerms {
        light_terms(m, n, v, s)
    }
}

/// Unit vector from `from` to `to` and the distance, or `None` if they coincide.
#[inline]
fn towards(from: Vec3, to: Vec3) -> Option<(Vec3, Real)> {
    let delta = to - from;
    let d = delta.length();
    // d == 0 is the contract's "light exactly at P"; a non-finite d cannot be normalised.
    (d > 0.0 && d.is_finite()).then(|| (delta / d, d))
}

/// `max(0, x)^e` as the contract defines it: 0 whenever `x <= 0` (even for `e = 0`),
/// 1 for `x > 0` and `e = 0`.
#[inline]
pub fn pow_pos(x: Real, e: Real) -> Real {
    if x <= 0.0 {
        0.0
    } else if e == 0.0 {
        1.0
    } else {
        x.powf(e)
    }
}

/// The normal turned to face the incoming ray: `-n` if `n · v > 0`.
#[inline]
pub fn face_forward(n: Vec3, v: Vec3) -> Vec3 {
    if n.dot(v) > 0.0 {
        -n
    } else {
        n
    }
}

/// `dr = ld + 2(-ld · n) n`: `ld` mirrored about the surface with unit normal `n`.
#[inline]
pub fn reflect(ld: Vec3, n: Vec3) -> Vec3 {
    ld + 2.0 * (-ld).dot(n) * n
}

/// The three per-light terms of the contract, for one light at one point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LightTerms {
    /// `R_D`: diffuse reflection (before the `1 - k_trans` factor).
    pub diffuse: Rgb,
    /// `R_S`: specular reflection.
    pub specular: Rgb,
    /// `R_T`: transmission, diffuse with the reversed normal, scaled by `k_trans`.
    pub transmission: Rgb,
}

impl LightTerms {
    /// True when the light adds nothing here, so its occlusion need not be tested.
    #[inline]
    pub fn is_zero(&self) -> bool {
        self.diffuse == Vec3::ZERO && self.specular == Vec3::ZERO && self.transmission == Vec3::ZERO
    }
}

/// `R_D`, `R_S` and `R_T` of one unoccluded light.
///
/// `n` is the face-forwarded unit normal, `v` the unit direction of the incoming ray.
#[inline]
pub fn light_terms(m: &Material, n: Vec3, v: Vec3, s: &LightSample) -> LightTerms {
    let arriving = s.arriving();
    let cos = n.dot(-s.ld);
    let diffuse = if cos > 0.0 {
        arriving * m.diffuse * cos
    } else {
        Vec3::ZERO
    };
    // Specular only from the lit side, as in OpenGL's fixed-function model. A material with no
    // specular response skips the `powf` (and a huge exponent's inf · 0 = NaN).
    let specular = if cos > 0.0 && m.specular != Vec3::ZERO {
        let dr = reflect(s.ld, n);
        arriving * m.specular * pow_pos((-v).dot(dr), m.specular_exponent())
    } else {
        Vec3::ZERO
    };
    // `max(0, -n · -ld)`: the diffuse term of the back of the thin surface.
    let transmission = if cos < 0.0 && m.k_trans != 0.0 {
        m.k_trans * (arriving * m.diffuse * -cos)
    } else {
        Vec3::ZERO
    };
    LightTerms {
        diffuse,
        specular,
        transmission,
    }
}

/// The five terms of the luminance at one point; their sum is the luminance.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Terms {
    /// `me`.
    pub emission: Rgb,
    /// `a · ma`.
    pub ambient: Rgb,
    /// `(1 - k_trans) · Σ R_D`.
    pub diffuse: Rgb,
    /// `Σ R_S`.
    pub specular: Rgb,
    /// `Σ R_T`.
    pub transmission: Rgb,
}

impl Terms {
    /// The luminance: `me + a·ma + (1 - k_trans)·Σ R_D + Σ R_S + Σ R_T`, summed in that order.
    #[inline]
    pub fn total(&self) -> Rgb {
        self.emission + self.ambient + self.diffuse + self.specular + self.transmission
    }
}

/// The luminance terms at a point, from the terms of the lights that reach it.
///
/// `lights` yields the [`LightTerms`] of every light that is not occluded (occluded lights
/// contribute nothing and are simply left out); they are summed in the order given.
#[inline]
pub fn shade(
    m: &Material,
    ambient_light: Rgb,
    lights: impl IntoIterator<Item = LightTerms>,
) -> Terms {
    let mut sum = LightTerms::default();
    for t in lights {
        sum.diffuse += t.diffuse;
        sum.specular += t.specular;
        sum.transmission += t.transmission;
    }
    shade_sum(m, ambient_light, sum)
}

/// The luminance terms at a point from the sums of its lights' terms (as [`shade`] adds them).
#[inline]
pub fn shade_sum(m: &Material, ambient_light: Rgb, sum: LightTerms) -> Terms {
    Terms {
        emission: m.emission,
        ambient: ambient_light * m.ambient,
        diffuse: (1.0 - m.k_trans) * sum.diffuse,
        specular: sum.specular,
        transmission: sum.transmission,
    }
}
