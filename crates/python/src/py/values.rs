//! Scene values as Python sees them: the session's summary values (materials, lights, the
//! camera) as dicts through serde, edit values from Python numbers and tuples, meshes from
//! numpy arrays, and frames as numpy arrays.

use std::sync::Arc;

use lumen_render::Frame;
use lumen_scene::format::{MeshData, Object};
use lumen_session::edit::Value;
use numpy::ndarray::Array3;
use numpy::{PyArray3, PyReadonlyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

use crate::image::flatten;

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

/// A summary value (`lumen_session::summary`) as Python sees it: structs as dicts, triples
/// as tuples.
pub fn to_py<'py>(py: Python<'py>, value: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    pythonize::pythonize(py, value).map_err(|e| PyRuntimeError::new_err(e.to_string()))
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

/// A frame as a numpy `(H, W, 3)` float32 array that owns the frame's buffer.
pub fn to_numpy<'py>(py: Python<'py>, frame: Frame) -> PyResult<Bound<'py, PyArray3<f32>>> {
    let flat = flatten(frame);
    let array = Array3::from_shape_vec((flat.height, flat.width, 3), flat.values)
        .map_err(|e| PyRuntimeError::new_err(format!("lumen: internal error: {e}")))?;
    Ok(numpy::PyArray3::from_owned_array(py, array))
}
