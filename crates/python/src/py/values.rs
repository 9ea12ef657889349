//! Scene values as Python sees them: materials, lights and the camera as dicts of every
//! field, edit values from Python numbers and tuples, meshes from numpy arrays.

use std::sync::Arc;

use lumen_scene::format::{Camera, Light, MeshData, Object};
use lumen_session::edit::Value;
use numpy::PyReadonlyArray2;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// An edit's value: one number, or three.
#[derive(FromPyObject)]
pub enum PyValue {
    /// A number (`k_spec`, `cutoff`, `fov_y`, ...).
    Number(f64),
    /// Three numbers (colours, positions, directions).
    Triple((f64, f64, f64)),
}

impl From<PyValue> for Value {
    fn from(v: PyValue) -> Value {
        match v {
            PyValue::Number(x) => Value::Number(x),
            PyValue::Triple(t) => Value::Triple(t),
        }
    }
}

/// Every field of a material, defaults included.
pub fn material<'py>(
    py: Python<'py>,
    m: &lumen_scene::format::Material,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("emission", m.emission)?;
    d.set_item("ambient", m.ambient)?;
    d.set_item("diffuse", m.diffuse)?;
    d.set_item("specular", m.specular)?;
    d.set_item("k_spec", m.k_spec)?;
    d.set_item("k_trans", m.k_trans)?;
    Ok(d)
}

/// Every field of a light, by its kind, with its `kind` and `name`.
pub fn light<'py>(py: Python<'py>, l: &Light) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("kind", l.kind())?;
    d.set_item("name", l.name())?;
    match l {
        Light::Directional {
            direction, color, ..
        } => {
            d.set_item("direction", *direction)?;
            d.set_item("color", *color)?;
        }
        Light::Point {
            position,
            color,
            attenuation,
            ..
        } => {
            d.set_item("position", *position)?;
            d.set_item("color", *color)?;
            d.set_item("attenuation", *attenuation)?;
        }
        Light::Spot {
            position,
            direction,
            color,
            attenuation,
            cutoff,
            drop_off,
            ..
        } => {
            d.set_item("position", *position)?;
            d.set_item("direction", *direction)?;
            d.set_item("color", *color)?;
            d.set_item("attenuation", *attenuation)?;
            d.set_item("cutoff", *cutoff)?;
            d.set_item("drop_off", *drop_off)?;
        }
    }
    Ok(d)
}

/// Every field of the camera.
pub fn camera<'py>(py: Python<'py>, c: &Camera) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("eye", c.eye)?;
    d.set_item("look_at", c.look_at)?;
    d.set_item("up", c.up)?;
    d.set_item("fov_y", c.fov_y)?;
    d.set_item("width", c.width)?;
    d.set_item("height", c.height)?;
    Ok(d)
}

/// Rows of an `(N, 3)` array as triples, or why it is not one (`what` names the argument).
fn triples(what: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<(f64, f64, f64)>> {
    let view = a.as_array();
    if view.ncols() != 3 {
        let shape = view.shape();
        return Err(PyValueError::new_err(format!(
            "{what} must have shape (N, 3), got ({}, {})",
            shape[0], shape[1]
        )));
    }
    Ok(view
        .rows()
        .into_iter()
        .map(|r| (r[0], r[1], r[2]))
        .collect())
}

/// A mesh object from numpy arrays: `vertices` (N, 3) floats, `faces` (M, 3) indices,
/// optional `normals` (N, 3). Shapes and index signs are checked here; everything else
/// (indices in range, finite values, the triangle budget) by the scene's validation.
pub fn mesh(
    vertices: &PyReadonlyArray2<'_, f64>,
    faces: &PyReadonlyArray2<'_, i64>,
    normals: Option<&PyReadonlyArray2<'_, f64>>,
    material: String,
    name: Option<String>,
) -> PyResult<Object> {
    let positions = triples("vertices", vertices)?;
    let faces_view = faces.as_array();
    if faces_view.ncols() != 3 {
        let shape = faces_view.shape();
        return Err(PyValueError::new_err(format!(
            "faces must have shape (M, 3), got ({}, {})",
            shape[0], shape[1]
        )));
    }
    let index = |i: i64| {
        u32::try_from(i).map_err(|_| {
            PyValueError::new_err(format!(
                "faces: {i} is not a vertex index (0..{})",
                positions.len()
            ))
        })
    };
    let faces = faces_view
        .rows()
        .into_iter()
        .map(|r| Ok((index(r[0])?, index(r[1])?, index(r[2])?)))
        .collect::<PyResult<Vec<_>>>()?;
    let normals = match normals {
        Some(n) => triples("normals", n)?,
        None => Vec::new(),
    };
    Ok(Object::Mesh {
        name,
        path: String::new(),
        data: Some(Arc::new(MeshData {
            positions,
            normals,
            faces,
        })),
        material,
        transform: Default::default(),
        matrix: None,
    })
}
