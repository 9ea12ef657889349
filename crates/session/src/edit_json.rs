//! An edit as JSON, as the page posts it to `/api/edit`, read into an [`Edit`]:
//!
//! - `{"material": "red", "field": "diffuse", "value": [1, 0, 0]}`
//! - `{"light": 1, "field": "position", "value": [1.0, 1.5, -2.0]}` (index or name)
//! - `{"light": "lamp", "muted": true}`, `{"solo": 1}`, `{"solo": null}`
//! - `{"camera": "eye", "value": [0.0, 2.0, 8.0]}`
//! - `{"reset": true}`

use crate::edit::{CameraField, Edit, LightField, LightRef, MaterialField, Value};
use serde_json::Value as Json;

/// Reads an edit from the request's JSON, or says what is wrong with it.
pub fn edit(v: &Json) -> Result<Edit, String> {
    let obj = v.as_object().ok_or("the edit must be a JSON object")?;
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
            let muted = muted.as_bool().ok_or("\"muted\" must be true or false")?;
            return Ok(Edit::Mute { light, muted });
        }
        let (field, value) = field_and_value(obj, "a light edit needs \"muted\" or a \"field\"")?;
        return Ok(Edit::Light {
            light,
            field: LightField::new(field, value)?,
        });
    }
    if let Some(m) = obj.get("material") {
        let name = m.as_str().ok_or("\"material\" must be a name")?.to_string();
        let (field, value) = field_and_value(obj, "a material edit needs a \"field\"")?;
        return Ok(Edit::Material {
            name,
            field: MaterialField::new(field, value)?,
        });
    }
    if let Some(c) = obj.get("camera") {
        let field = c
            .as_str()
            .ok_or("\"camera\" must name a field, such as \"eye\"")?;
        let value = value(
            obj.get("value").ok_or("a camera edit needs a \"value\"")?,
            field,
        )?;
        return Ok(Edit::Camera(CameraField::new(field, value)?));
    }
    Err("unknown edit: expected \"material\", \"light\", \"camera\", \"solo\" or \"reset\"".into())
}

/// The `"field"` and `"value"` of a material or light edit.
fn field_and_value<'a>(
    obj: &'a serde_json::Map<String, Json>,
    missing: &str,
) -> Result<(&'a str, Value), String> {
    let field = obj.get("field").and_then(Json::as_str).ok_or(missing)?;
    let v = obj
        .get("value")
        .ok_or_else(|| format!("the edit of {field:?} needs a \"value\""))?;
    Ok((field, value(v, field)?))
}

/// A light by index (a whole number >= 0) or by name.
fn light_ref(v: &Json, what: &str) -> Result<LightRef, String> {
    if let Some(name) = v.as_str() {
        return Ok(LightRef::Name(name.to_string()));
    }
    v.as_u64()
        .and_then(|i| usize::try_from(i).ok())
        .map(LightRef::Index)
        .ok_or_else(|| format!("\"{what}\" must be a light index (a whole number >= 0) or name"))
}

/// A number or `[x, y, z]`, each finite (in single precision too, which the render uses).
fn value(v: &Json, field: &str) -> Result<Value, String> {
    match v {
        Json::Array(items) => match items.as_slice() {
            [x, y, z] => Ok(Value::Triple((number(x)?, number(y)?, number(z)?))),
            _ => Err(format!("{field} needs three numbers [x, y, z]")),
        },
        v => Ok(Value::Number(number(v)?)),
    }
}

fn number(v: &Json) -> Result<f64, String> {
    let x = v
        .as_f64()
        .ok_or("the value must be a number or [x, y, z]")?;
    if (x as f32).is_finite() {
        Ok(x)
    } else {
        Err(format!("{x} is too large"))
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
            let e = edit(&bad).expect_err("refused");
            assert!(e.contains(why), "{bad}: {e}");
        }
    }
}
