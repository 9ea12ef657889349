//! An edit as JSON, as the page posts it to `/api/edit`, read into an [`Edit`]:
//!
//! - `{"material": "red", "field": "diffuse", "value": [1, 0, 0]}`
//! - `{"light": 1, "field": "position", "value": [1.0, 1.5, -2.0]}` (index or name)
//! - `{"light": "lamp", "muted": true}`, `{"solo": 1}`, `{"solo": null}`
//! - `{"camera": "eye", "value": [0.0, 2.0, 8.0]}`
//! - `{"reset": true}`

use crate::edit::{CameraField, Edit, LightField, LightRef, MaterialField, Value};
use crate::EditError;
use serde_json::Value as Json;

/// Why a request's JSON is not an edit, or the edit was refused: the 400 answer's text.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BadEdit {
    /// Not a JSON object.
    #[error("the edit must be a JSON object")]
    NotAnObject,
    /// `"muted"` is not a boolean.
    #[error("\"muted\" must be true or false")]
    Muted,
    /// A light edit with neither `"muted"` nor `"field"`.
    #[error("a light edit needs \"muted\" or a \"field\"")]
    LightNeedsField,
    /// A material edit without `"field"`.
    #[error("a material edit needs a \"field\"")]
    MaterialNeedsField,
    /// `"material"` is not a string.
    #[error("\"material\" must be a name")]
    MaterialName,
    /// `"camera"` is not a string.
    #[error("\"camera\" must name a field, such as \"eye\"")]
    CameraField,
    /// A camera edit without `"value"`.
    #[error("a camera edit needs a \"value\"")]
    CameraNeedsValue,
    /// A material or light edit of this field without `"value"`.
    #[error("the edit of {0:?} needs a \"value\"")]
    NeedsValue(String),
    /// `"light"` or `"solo"` (the key) is neither an index nor a name.
    #[error("\"{0}\" must be a light index (a whole number >= 0) or name")]
    LightRef(&'static str),
    /// A value that is neither a number nor a list of three.
    #[error("the value must be a number or [x, y, z]")]
    NotANumber,
    /// A number beyond single precision (the render's).
    #[error("{0} is too large")]
    TooLarge(f64),
    /// None of the known keys.
    #[error("unknown edit: expected \"material\", \"light\", \"camera\", \"solo\" or \"reset\"")]
    Unknown,
    /// A field or value the session refuses.
    #[error(transparent)]
    Edit(#[from] EditError),
}

/// Reads an edit from the request's JSON, or says what is wrong with it.
pub fn edit(v: &Json) -> Result<Edit, BadEdit> {
    let obj = v.as_object().ok_or(BadEdit::NotAnObject)?;
    if obj.get("reset") == Some(&Json::Bool(true)) {
        return Ok(Edit::Reset);
    }
    if let Some(s) = obj.get("solo") {
        return match s {
            Json::Null => Ok(Edit::Solo(None)),
            s => Ok(Edit::Solo(Some(light_ref(s, "solo")?))),
        };
    }
    if let Some(l) = obj.get("light") {
        let light = light_ref(l, "light")?;
        if let Some(muted) = obj.get("muted") {
            let muted = muted.as_bool().ok_or(BadEdit::Muted)?;
            return Ok(Edit::Mute { light, muted });
        }
        let (field, value) = field_and_value(obj, BadEdit::LightNeedsField)?;
        return Ok(Edit::Light {
            light,
            field: LightField::new(field, value)?,
        });
    }
    if let Some(m) = obj.get("material") {
        let name = m.as_str().ok_or(BadEdit::MaterialName)?.to_string();
        let (field, value) = field_and_value(obj, BadEdit::MaterialNeedsField)?;
        return Ok(Edit::Material {
            name,
            field: MaterialField::new(field, value)?,
        });
    }
    if let Some(c) = obj.get("camera") {
        let field = c.as_str().ok_or(BadEdit::CameraField)?;
        let value = value(obj.get("value").ok_or(BadEdit::CameraNeedsValue)?, field)?;
        return Ok(Edit::Camera(CameraField::new(field, value)?));
    }
    Err(BadEdit::Unknown)
}

/// The `"field"` and `"value"` of a material or light edit.
fn field_and_value(
    obj: &serde_json::Map<String, Json>,
    missing: BadEdit,
) -> Result<(&str, Value), BadEdit> {
    let field = obj.get("field").and_then(Json::as_str).ok_or(missing)?;
    let v = obj
        .get("value")
        .ok_or_else(|| BadEdit::NeedsValue(field.to_string()))?;
    Ok((field, value(v, field)?))
}

/// A light by index (a whole number >= 0) or by name.
fn light_ref(v: &Json, what: &'static str) -> Result<LightRef, BadEdit> {
    if let Some(name) = v.as_str() {
        return Ok(LightRef::Name(name.to_string()));
    }
    v.as_u64()
        .and_then(|i| usize::try_from(i).ok())
        .map(LightRef::Index)
        .ok_or(BadEdit::LightRef(what))
}

/// A number or `[x, y, z]`, each finite (in single precision too, which the render uses).
fn value(v: &Json, field: &str) -> Result<Value, BadEdit> {
    match v {
        Json::Array(items) => match items.as_slice() {
            [x, y, z] => Ok(Value::Triple((number(x)?, number(y)?, number(z)?))),
            _ => Err(EditError::NeedsTriple(field.to_string()).into()),
        },
        v => Ok(Value::Number(number(v)?)),
    }
}

fn number(v: &Json) -> Result<f64, BadEdit> {
    let x = v.as_f64().ok_or(BadEdit::NotANumber)?;
    if (x as f32).is_finite() {
        Ok(x)
    } else {
        Err(BadEdit::TooLarge(x))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn every_form_reads_into_its_edit() {
        let cases = [
            (json!({"reset": true}), Edit::Reset),
            (json!({"solo": null}), Edit::Solo(None)),
            (json!({"solo": "lamp"}), Edit::Solo(Some("lamp".into()))),
            (
                json!({"light": 1, "muted": true}),
                Edit::Mute {
                    light: 1.into(),
                    muted: true,
                },
            ),
            (
                json!({"light": "lamp", "field": "position", "value": [1.0, 1.5, -2.0]}),
                Edit::Light {
                    light: "lamp".into(),
                    field: LightField::Position((1.0, 1.5, -2.0)),
                },
            ),
            (
                json!({"light": 0, "field": "drop_off", "value": 0.25}),
                Edit::Light {
                    light: 0.into(),
                    field: LightField::DropOff(0.25),
                },
            ),
            (
                json!({"material": "a", "field": "diffuse", "value": [1, 0, 0.25]}),
                Edit::Material {
                    name: "a".into(),
                    field: MaterialField::Diffuse((1.0, 0.0, 0.25)),
                },
            ),
            (
                json!({"camera": "fov_y", "value": 35}),
                Edit::Camera(CameraField::FovY(35.0)),
            ),
        ];
        for (j, expected) in cases {
            assert_eq!(edit(&j), Ok(expected), "{j}");
        }
    }

    #[test]
    fn malformed_edits_are_refused_with_a_reason() {
        for (bad, why) in [
            (json!([1, 2]), "must be a JSON object"),
            (
                json!({"material": "a", "field": "shine", "value": 1}),
                "unknown material field",
            ),
            (
                json!({"material": "a", "field": "diffuse", "value": 1}),
                "three numbers",
            ),
            (
                json!({"material": "a", "field": "k_spec", "value": 1e300}),
                "too large",
            ),
            (json!({"light": -1, "muted": true}), "light index"),
            (json!({"light": 0}), "needs \"muted\" or a \"field\""),
            (
                json!({"light": 0, "field": "position"}),
                "needs a \"value\"",
            ),
            (
                json!({"light": 0, "field": "position", "value": [1, 2]}),
                "three numbers",
            ),
            (json!({"camera": "eye", "value": "up"}), "must be a number"),
            (
                json!({"camera": "width", "value": 3}),
                "unknown camera field",
            ),
            (json!({"nothing": 0}), "unknown edit"),
        ] {
            let e = edit(&bad).expect_err("refused").to_string();
            assert!(e.contains(why), "{bad}: {e}");
        }
    }
}
