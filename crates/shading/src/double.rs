//! The model in f64: the reference path (`--precision f64`).
//!
//! The same source as [`crate::single`], compiled with `Real = f64`. The `From` conversions
//! widen the scene's f32 values exactly, and renormalise light directions (unit in f32 is not
//! unit in f64). A spot light's cutoff cosine is widened as stored, with its f32 rounding:
//! recompute it from the angle with [`SpotLight::new`] to get the f64 cosine instead.

/// The working float type of this instantiation.
pub type Real = f64;
/// 3-vector of [`Real`].
pub type Vec3 = glam::DVec3;

#[path = "model.rs"]
mod model;

pub use model::*;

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
