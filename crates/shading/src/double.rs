//! The model in f64: the reference path (`--precision f64`).
//!
//! The same source as [`crate::single`], compiled with `Real = f64`. The `From` conversions
//! widen the scene's f32 values exactly; a spot light's cutoff cosine is best recomputed from
//! its angle with [`SpotLight::new`], since widening the f32 cosine keeps its f32 rounding.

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

/// Widens an f32 directional light exactly.
impl From<crate::single::DirectionalLight> for DirectionalLight {
    fn from(l: crate::single::DirectionalLight) -> Self {
        DirectionalLight {
            direction: l.direction.as_dvec3(),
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
