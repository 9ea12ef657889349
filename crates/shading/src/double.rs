//! The model in f64: the reference path (`--precision f64`).
//!
//! The same source as the f32 items at the crate root, compiled with `Real = f64`. Scenes are described in
//! f64 (the values their files give); the `From` conversions round them to the f32 of the fast
//! path, and widen f32 values exactly the other way (renormalising light directions, since unit
//! in f32 is not unit in f64).

/// The working float type of this instantiation.
pub type Real = f64;
/// 3-vector of [`Real`].
pub type Vec3 = glam::DVec3;

#[path = "model.rs"]
mod model;

pub use model::*;

#[path = "lanes.rs"]
mod lanes;

pub use lanes::*;

/// Widens an f32 material exactly.
impl From<crate::single::Material> for Material {
    fn from(m: crate::single::Material) -> Self {
        Material {
            emission: m.emission.as_dvec3(),
            ambient: m.ambient.as_dvec3(),
            diffuse: m.diffuse.as_dvec3(),
            specular: m.specular.as_dvec3(),
            k_spec: f64::from(m.k_spec),
            k_trans: f64::from(m.k_trans),
        }
    }
}

/// Widens f32 attenuation coefficients exactly.
impl From<crate::single::Attenuation> for Attenuation {
    fn from(a: crate::single::Attenuation) -> Self {
        Attenuation::new(
            f64::from(a.constant),
            f64::from(a.linear),
            f64::from(a.quadratic),
        )
    }
}

/// Widens an f32 directional light, its direction renormalised in f64.
impl From<crate::single::DirectionalLight> for DirectionalLight {
    fn from(l: crate::single::DirectionalLight) -> Self {
        DirectionalLight {
            direction: l.direction.as_dvec3().normalize(),
            color: l.color.as_dvec3(),
        }
    }
}

/// Widens an f32 point light exactly.
impl From<crate::single::PointLight> for PointLight {
    fn from(l: crate::single::PointLight) -> Self {
        PointLight {
            position: l.position.as_dvec3(),
            color: l.color.as_dvec3(),
            attenuation: l.attenuation.into(),
        }
    }
}

/// Widens an f32 spot light, its axis renormalised in f64 and its cutoff cosine as stored.
impl From<crate::single::SpotLight> for SpotLight {
    fn from(l: crate::single::SpotLight) -> Self {
        SpotLight {
            position: l.position.as_dvec3(),
            direction: l.direction.as_dvec3().normalize(),
            color: l.color.as_dvec3(),
            attenuation: l.attenuation.into(),
            cos_cutoff: f64::from(l.cos_cutoff),
            exponent: f64::from(l.exponent),
        }
    }
}

/// Widens an f32 light, kind by kind.
impl From<crate::single::Light> for Light {
    fn from(l: crate::single::Light) -> Self {
        match l {
            crate::single::Light::Directional(d) => Light::Directional(d.into()),
            crate::single::Light::Point(p) => Light::Point(p.into()),
            crate::single::Light::Spot(s) => Light::Spot(s.into()),
        }
    }
}

/// Rounds the five f64 terms to f32.
impl From<Terms> for crate::single::Terms {
    fn from(t: Terms) -> Self {
        crate::single::Terms {
            emission: t.emission.as_vec3(),
            ambient: t.ambient.as_vec3(),
            diffuse: t.diffuse.as_vec3(),
            specular: t.specular.as_vec3(),
            transmission: t.transmission.as_vec3(),
        }
    }
}

/// Rounds an f64 material to the f32 of the fast path.
impl From<Material> for crate::single::Material {
    fn from(m: Material) -> Self {
        crate::single::Material {
            emission: m.emission.as_vec3(),
            ambient: m.ambient.as_vec3(),
            diffuse: m.diffuse.as_vec3(),
            specular: m.specular.as_vec3(),
            k_spec: m.k_spec as f32,
            k_trans: m.k_trans as f32,
        }
    }
}

/// Rounds f64 attenuation coefficients to f32.
impl From<Attenuation> for crate::single::Attenuation {
    fn from(a: Attenuation) -> Self {
        crate::single::Attenuation::new(a.constant as f32, a.linear as f32, a.quadratic as f32)
    }
}

/// Rounds an f64 light to f32, kind by kind; a spot light's cutoff cosine is the f64 one
/// rounded. Directions are made unit in f32 as the f32 scene reader always made them: scaled
/// to a largest component of 1 (here in f64, which recovers the written ratios), rounded,
/// then normalised (a spot axis once more, as `SpotLight::new` did), so an f32 render near
/// the origin keeps its earlier bits.
impl From<Light> for crate::single::Light {
    fn from(l: Light) -> Self {
        use crate::single as s;
        let unit = |v: Vec3| (v / v.abs().max_element()).as_vec3().normalize();
        match l {
            Light::Directional(d) => s::Light::Directional(s::DirectionalLight {
                direction: unit(d.direction),
                color: d.color.as_vec3(),
            }),
            Light::Point(p) => s::Light::Point(s::PointLight {
                position: p.position.as_vec3(),
                color: p.color.as_vec3(),
                attenuation: p.attenuation.into(),
            }),
            Light::Spot(p) => s::Light::Spot(s::SpotLight {
                position: p.position.as_vec3(),
                direction: unit(p.direction).normalize(),
                color: p.color.as_vec3(),
                attenuation: p.attenuation.into(),
                cos_cutoff: p.cos_cutoff as f32,
                exponent: p.exponent as f32,
            }),
        }
    }
}

impl Light {
    /// The same light with its position (if it has one) moved by `-origin`: the light in
    /// coordinates whose origin is `origin`.
    pub fn relative_to(&self, origin: Vec3) -> Light {
        let mut l = *self;
        match &mut l {
            Light::Directional(_) => {}
            Light::Point(p) => p.position -= origin,
            Light::Spot(s) => s.position -= origin,
        }
        l
    }
}
