//! `lumen_rt.SceneError`: a `ValueError` whose `str()` is the command line's message and
//! whose `file`, `line` and `column` say where the problem is.

use std::path::Path;

use lumen_load::LoadError;
use lumen_scene::SceneError as LibSceneError;
use lumen_session::{EditError, RenderFailure};
use pyo3::exceptions::PyRuntimeError;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

pyo3::create_exception!(
    lumen_rt,
    SceneError,
    PyValueError,
    "A scene that lumen refuses: str() is the command line's message (file:line:column: ...); \
     .file, .line and .column say where (None when unknown, as for a dict)."
);

/// A `SceneError` with `message` and its place.
pub fn scene_error(
    py: Python<'_>,
    message: String,
    file: Option<&Path>,
    line: Option<usize>,
    column: Option<usize>,
) -> PyErr {
    let err = SceneError::new_err(message);
    let value = err.value(py);
    let file = file.map(|f| f.to_string_lossy().into_owned());
    // Setting attributes on a fresh exception instance cannot fail but by memory.
    let _ = value.setattr("file", file);
    let _ = value.setattr("line", line);
    let _ = value.setattr("column", column);
    err
}

/// The error of a file that could not be loaded, as `lumen` prints it.
pub fn load_error(py: Python<'_>, e: &LoadError) -> PyErr {
    scene_error(py, e.to_string(), e.file(), e.line(), e.column())
}

/// The error of an invalid scene; `from_dict`: the scene came from a dict, so it has no
/// file and the message is the field's alone.
pub fn invalid_scene(py: Python<'_>, e: &LibSceneError, from_dict: bool) -> PyErr {
    if from_dict {
        return scene_error(py, e.message.clone(), None, None, None);
    }
    let (line, column) = (e.location.map(|l| l.line), e.location.map(|l| l.column));
    scene_error(py, e.to_string(), Some(&e.file), line, column)
}

/// An error about the scene with no place in a file (a refused edit, say).
pub fn refused(py: Python<'_>, message: String) -> PyErr {
    scene_error(py, message, None, None, None)
}

/// A refused or invalid edit; `from_dict` as for [`invalid_scene`].
pub fn edit_error(py: Python<'_>, e: &EditError, from_dict: bool) -> PyErr {
    match e {
        EditError::Invalid(e) => invalid_scene(py, e, from_dict),
        other => refused(py, other.to_string()),
    }
}

/// A render that made no image; `file`: the scene's file, `None` for a scene from a dict
/// (the message is then the reason alone).
pub fn render_failure(py: Python<'_>, e: &RenderFailure, file: Option<&Path>) -> PyErr {
    match e {
        RenderFailure::Scene { source, .. } if file.is_none() => {
            scene_error(py, source.to_string(), None, None, None)
        }
        RenderFailure::Scene { .. } => scene_error(py, e.to_string(), file, None, None),
        RenderFailure::Cancelled => PyRuntimeError::new_err("the render was abandoned"),
    }
}
