//! In-page edits: material values, muted and soloed lights. They change the scene in memory
//! only (applied on top of each load of the files), never the user's files.

use std::collections::BTreeSet;

use lumen_scene::format::{Light, Scene, Triple};
use serde_json::Value;

/// One edit, as `POST /api/edit` takes it.
#[derive(Clone, Debug, PartialEq)]
pub enum Edit {
    /// Set one field of a material.
    Material {
        /// The material's name.
        name: String,
        /// The field.
        field: Field,
    },
    /// Mute or unmute light `index`.
    Mute {
        /// The light's index in file order.
        index: usize,
        /// Muted (its colour is zero) or not.
        muted: bool,
    },
    /// Light only this one (`Some`), or every unmuted light again (`None`).
    Solo(Option<usize>),
    /// Drop every edit.
    Reset,
}

/// A material field with its new value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Field {
    /// `emission`.
    Emission(Triple),
    /// `ambient`.
    Ambient(Triple),
    /// `diffuse`.
    Diffuse(Triple),
    /// `specular`.
    Specular(Triple),
    /// `k_spec`.
    KSpec(f64),
    /// `k_trans`.
    KTrans(f64),
}

impl Field {
    fn name(&self) -> &'static str {
        match self {
            Field::Emission(_) => "emission",
            Field::Ambient(_) => "ambient",
            Field::Diffuse(_) => "diffuse",
            Field::Specular(_) => "specular",
            Field::KSpec(_) => "k_spec",
            Field::KTrans(_) => "k_trans",
        }
    }
}

impl Edit {
    /// Reads an edit from the request's JSON, or says what is wrong with it.
    pub fn from_json(v: &Value) -> Result<Edit, String> {
        let obj = v.as_object().ok_or("the edit must be a JSON object")?;
        if obj.get("reset") == Some(&Value::Bool(true)) {
            return Ok(Edit::Reset);
        }
        if let Some(s) = obj.get("solo") {
            return match s {
                Value::Null => Ok(Edit::Solo(None)),
                s => Ok(Edit::Solo(Some(index(s, "solo")?))),
            };
        }
        if let Some(l) = obj.get("light") {
            let muted = obj
                .get("muted")
                .and_then(Value::as_bool)
                .ok_or("a light edit needs \"muted\": true or false")?;
            return Ok(Edit::Mute {
                index: index(l, "light")?,
                muted,
            });
        }
        if let Some(m) = obj.get("material") {
            let name = m.as_str().ok_or("\"material\" must be a name")?.to_string();
            let field = obj
                .get("field")
                .and_then(Value::as_str)
                .ok_or("a material edit needs a \"field\"")?;
            let value = obj
                .get("value")
                .ok_or("a material edit needs a \"value\"")?;
            return Ok(Edit::Material {
                name,
                field: field_of(field, value)?,
            });
        }
        Err("unknown edit: expected \"material\", \"light\", \"solo\" or \"reset\"".into())
    }
}

fn index(v: &Value, what: &str) -> Result<usize, String> {
    v.as_u64()
        .and_then(|i| usize::try_from(i).ok())
        .ok_or_else(|| format!("\"{what}\" must be a light index (a whole number >= 0)"))
}

/// A finite number (also finite in single precision, which the render uses).
fn number(v: &Value) -> Result<f64, String> {
    let x = v.as_f64().ok_or("the value must be a number")?;
    if (x as f32).is_finite() {
        Ok(x)
    } else {
        Err(format!("{x} is too large"))
    }
}

fn field_of(field: &str, value: &Value) -> Result<Field, String> {
    let triple = || -> Result<Triple, String> {
        match value.as_array().map(Vec::as_slice) {
            // `as _`: the format's float type, whichever it is.
            Some([r, g, b]) => Ok((number(r)? as _, number(g)? as _, number(b)? as _)),
            _ => Err(format!("{field} needs [r, g, b]")),
        }
    };
    Ok(match field {
        "emission" => Field::Emission(triple()?),
        "ambient" => Field::Ambient(triple()?),
        "diffuse" => Field::Diffuse(triple()?),
        "specular" => Field::Specular(triple()?),
        "k_spec" => Field::KSpec(number(value)?),
        "k_trans" => Field::KTrans(number(value)?),
        other => return Err(format!("unknown material field {other:?}")),
    })
}

/// Every in-memory edit, applied on top of the scene as loaded.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Edits {
    /// Material fields set, in order (a later value of the same field wins).
    materials: Vec<(String, Field)>,
    /// Muted lights.
    muted: BTreeSet<usize>,
    /// The soloed light.
    solo: Option<usize>,
}

impl Edits {
    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        *self == Edits::default()
    }

    /// Whether light `i` is muted.
    pub fn muted(&self, i: usize) -> bool {
        self.muted.contains(&i)
    }

    /// The soloed light.
    pub fn solo(&self) -> Option<usize> {
        self.solo
    }

    /// Records `edit`; refuses names and indices `scene` does not have.
    pub fn add(&mut self, edit: &Edit, scene: &Scene) -> Result<(), String> {
        let lights = scene.lights.len();
        let known = |i: usize| {
            (i < lights)
                .then_some(())
                .ok_or_else(|| format!("there is no light {i} (the scene has {lights})"))
        };
        match edit {
            Edit::Material { name, field } => {
                if !scene.materials.0.iter().any(|(n, _)| n == name) {
                    return Err(format!("there is no material {name:?}"));
                }
                self.materials
                    .retain(|(n, f)| !(n == name && f.name() == field.name()));
                self.materials.push((name.clone(), *field));
            }
            Edit::Mute { index, muted } => {
                known(*index)?;
                if *muted {
                    self.muted.insert(*index);
                } else {
                    self.muted.remove(index);
                }
            }
            Edit::Solo(s) => {
                if let Some(i) = s {
                    known(*i)?;
                }
                self.solo = *s;
            }
            Edit::Reset => *self = Edits::default(),
        }
        Ok(())
    }

    /// `scene` with the edits applied: material values set; muted lights, and all but the
    /// soloed one, get colour zero (so every light keeps its index).
    pub fn apply(&self, scene: &Scene) -> Scene {
        let mut out = scene.clone();
        for (name, field) in &self.materials {
            for (_, m) in out.materials.0.iter_mut().filter(|(n, _)| n == name) {
                match *field {
                    Field::Emission(v) => m.emission = v,
                    Field::Ambient(v) => m.ambient = v,
                    Field::Diffuse(v) => m.diffuse = v,
                    Field::Specular(v) => m.specular = v,
                    Field::KSpec(v) => m.k_spec = v as _,
                    Field::KTrans(v) => m.k_trans = v as _,
                }
            }
        }
        for (i, light) in out.lights.iter_mut().enumerate() {
            let dark = self.muted.contains(&i) || self.solo.is_some_and(|s| s != i);
            if dark {
                let (Light::Directional { color, .. }
                | Light::Point { color, .. }
                | Light::Spot { color, .. }) = light;
                *color = Default::default();
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn scene() -> Scene {
        lumen_scene::format::from_str(
            r#"Scene(
                camera: (eye: (0, 0, 5), look_at: (0, 0, 0), fov_y: 40, width: 8, height: 8),
                materials: { "a": (diffuse: (0.5, 0.5, 0.5)), "b": (k_spec: 0.2) },
                lights: [
                    Point(position: (0, 2, 0), color: (1, 2, 3)),
                    Directional(direction: (0, -1, 0), color: (0.5, 0.5, 0.5)),
                ],
                objects: [Sphere(center: (0, 0, 0), radius: 1, material: "a")],
            )"#,
        )
        .unwrap()
    }

    fn color(s: &Scene, i: usize) -> Triple {
        match &s.lights[i] {
            Light::Directional { color, .. }
            | Light::Point { color, .. }
            | Light::Spot { color, .. } => *color,
        }
    }

    #[test]
    fn edits_set_fields_and_darken_lights_by_index() {
        let base = scene();
        let mut edits = Edits::default();
        let parse = |v: serde_json::Value| Edit::from_json(&v).unwrap();
        let diffuse = parse(json!({"material": "a", "field": "diffuse", "value": [1, 0, 0.25]}));
        edits.add(&diffuse, &base).unwrap();
        edits
            .add(
                &parse(json!({"material": "b", "field": "k_spec", "value": 0.75})),
                &base,
            )
            .unwrap();
        let s = edits.apply(&base);
        assert_eq!(s.materials.0[0].1.diffuse, (1.0, 0.0, 0.25));
        assert_eq!(s.materials.0[1].1.k_spec, 0.75);
        assert_eq!(color(&s, 0), (1.0, 2.0, 3.0));

        edits
            .add(&parse(json!({"light": 1, "muted": true})), &base)
            .unwrap();
        let s = edits.apply(&base);
        assert_eq!(
            (color(&s, 0), color(&s, 1)),
            ((1.0, 2.0, 3.0), (0.0, 0.0, 0.0))
        );
        // Solo darkens every other light; unsoloing gives back the unmuted ones.
        edits
            .add(&parse(json!({"light": 1, "muted": false})), &base)
            .unwrap();
        edits.add(&parse(json!({"solo": 1})), &base).unwrap();
        let s = edits.apply(&base);
        assert_eq!(
            (color(&s, 0), color(&s, 1)),
            ((0.0, 0.0, 0.0), (0.5, 0.5, 0.5))
        );
        edits.add(&parse(json!({"solo": null})), &base).unwrap();
        assert_eq!(edits.apply(&base).lights, base.lights);
        edits.add(&parse(json!({"reset": true})), &base).unwrap();
        assert!(edits.is_empty());
        assert_eq!(edits.apply(&base), base);
    }

    #[test]
    fn bad_edits_are_refused_with_a_reason() {
        let base = scene();
        for bad in [
            json!([1, 2]),
            json!({"material": "a", "field": "shine", "value": 1}),
            json!({"material": "a", "field": "diffuse", "value": 1}),
            json!({"material": "a", "field": "k_spec", "value": 1e300}),
            json!({"light": -1, "muted": true}),
            json!({"light": 0}),
            json!({"nothing": 0}),
        ] {
            assert!(Edit::from_json(&bad).is_err(), "{bad}");
        }
        let mut edits = Edits::default();
        let missing = Edit::from_json(&json!({"material": "zz", "field": "k_spec", "value": 0.1}));
        assert!(edits.add(&missing.unwrap(), &base).is_err());
        assert!(edits.add(&Edit::Solo(Some(2)), &base).is_err());
        assert!(edits.is_empty());
    }
}
