//! The name tables `lumen_rt` checks against, taken from the crates that define them, so the
//! Python layer lists no AOV or edit field itself.

use lumen_render::aov::Aov;
use lumen_session::edit::{
    CameraField, LightField, MaterialField, Value, CAMERA_FIELDS, LIGHT_FIELDS, MATERIAL_FIELDS,
};
use pyo3::prelude::*;

/// Adds `AOVS` and the `*_FIELDS` tables (each a pair: the fields that take three numbers,
/// the fields that take one) to the module.
pub fn add(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let aovs: Vec<&str> = Aov::ALL.iter().map(|a| a.name()).collect();
    m.add("AOVS", aovs)?;
    // A field takes a triple exactly when the session's own parser accepts one for it.
    let triple = Value::Triple((0.0, 0.0, 0.0));
    m.add(
        "MATERIAL_FIELDS",
        split(&MATERIAL_FIELDS, |f| MaterialField::new(f, triple).is_ok()),
    )?;
    m.add(
        "LIGHT_FIELDS",
        split(&LIGHT_FIELDS, |f| LightField::new(f, triple).is_ok()),
    )?;
    m.add(
        "CAMERA_FIELDS",
        split(&CAMERA_FIELDS, |f| CameraField::new(f, triple).is_ok()),
    )?;
    Ok(())
}

/// The fields that take a triple, then the others, each in the table's order.
fn split(
    fields: &[&'static str],
    takes_triple: impl Fn(&str) -> bool,
) -> (Vec<&'static str>, Vec<&'static str>) {
    fields.iter().partition(|f| takes_triple(f))
}
