//! Edits, the values they show, and the scene as a dict or a file: the parts of the native
//! scene that are about the scene's content rather than its images.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use lumen_scene::format::Scene;
use lumen_scene::{Loaded, MeshCache};
use lumen_session::edit::{CameraField, Edit, LightField, LightRef, MaterialField};
use lumen_session::edit_json::{self, BadEdit};
use lumen_session::summary;
use lumen_session::EditError;
use pyo3::exceptions::{PyKeyError, PyOSError, PyRuntimeError};
use pyo3::prelude::*;

use crate::paths;
use crate::py::errors;
use crate::py::run::detached;
use crate::py::state::{Session, State, DICT};
use crate::py::values::{self, PyValue};

/// A light by its index in file order or by its name.
#[derive(FromPyObject)]
pub enum PyLightRef {
    /// The index.
    Index(usize),
    /// The `name:`.
    Name(String),
}

impl From<PyLightRef> for LightRef {
    fn from(r: PyLightRef) -> LightRef {
        match r {
            PyLightRef::Index(i) => LightRef::Index(i),
            PyLightRef::Name(n) => LightRef::Name(n),
        }
    }
}

/// A field name and value that do not make a field: what [`MaterialField::new`] and its
/// siblings say, as a `SceneError` with no place.
fn field<T>(py: Python<'_>, made: Result<T, EditError>) -> PyResult<T> {
    made.map_err(|e| errors::edit_error(py, &e, false))
}

/// Applies `edit`; refused or invalid, the scene is left as it was and `SceneError` says why.
pub fn apply(py: Python<'_>, scene: &Session, edit: Edit) -> PyResult<()> {
    let mut guard = scene.hold(py);
    let state: &mut State = &mut guard;
    let dict = state.is_dict();
    let session = &mut state.session;
    match detached(py, None, || session.edit(&edit))? {
        Ok(_) => {
            guard.changed();
            Ok(())
        }
        Err(e) => Err(errors::edit_error(py, &e, dict)),
    }
}

/// `scene.materials[name].field = value`.
pub fn material(
    py: Python<'_>,
    scene: &Session,
    name: String,
    name_of_field: &str,
    value: PyValue,
) -> PyResult<()> {
    let field = field(py, MaterialField::new(name_of_field, value.into()))?;
    apply(py, scene, Edit::Material { name, field })
}

/// `scene.lights[i].field = value`.
pub fn light(
    py: Python<'_>,
    scene: &Session,
    light: PyLightRef,
    name_of_field: &str,
    value: PyValue,
) -> PyResult<()> {
    let field = field(py, LightField::new(name_of_field, value.into()))?;
    let light = light.into();
    apply(py, scene, Edit::Light { light, field })
}

/// `scene.camera.field = value`.
pub fn camera(
    py: Python<'_>,
    scene: &Session,
    name_of_field: &str,
    value: PyValue,
) -> PyResult<()> {
    let field = field(py, CameraField::new(name_of_field, value.into()))?;
    apply(py, scene, Edit::Camera(field))
}

/// Applies an edit in the form the page posts to `lumen serve`'s `/api/edit`, read by
/// `lumen_session::edit_json` as serve reads it; refused, `SceneError` says why.
pub fn apply_json(py: Python<'_>, scene: &Session, body: &Bound<'_, PyAny>) -> PyResult<()> {
    let refused = |e: BadEdit| errors::refused(py, e.to_string());
    let json: serde_json::Value =
        pythonize::depythonize(body).map_err(|_| refused(BadEdit::NotAnObject))?;
    let edit = edit_json::edit(&json).map_err(refused)?;
    apply(py, scene, edit)
}

/// The material names, in file order.
pub fn material_names(py: Python<'_>, scene: &Session) -> Vec<String> {
    let guard = scene.hold(py);
    let edited = guard.session.edited_values();
    edited.materials.0.into_iter().map(|(n, _)| n).collect()
}

/// Every field of material `name`, as edited.
pub fn material_values<'py>(
    py: Python<'py>,
    scene: &Session,
    name: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let values = summary::material_values(&scene.hold(py).session, name);
    match values {
        Some(m) => values::to_py(py, &m),
        None => Err(PyKeyError::new_err(format!(
            "there is no material {name:?}"
        ))),
    }
}

/// Every light's fields, as edited, with `muted` and `soloed`.
pub fn lights<'py>(py: Python<'py>, scene: &Session) -> PyResult<Bound<'py, PyAny>> {
    let lights = summary::light_values(&scene.hold(py).session);
    values::to_py(py, &lights)
}

/// The camera's fields, as edited (width and height are the file's; see `size`).
pub fn camera_values<'py>(py: Python<'py>, scene: &Session) -> PyResult<Bound<'py, PyAny>> {
    let camera = summary::camera_values(&scene.hold(py).session);
    values::to_py(py, &camera)
}

/// The scene as rendered now (edits applied, muted lights dark), mirroring the RON format;
/// mesh file paths are absolute.
pub fn to_dict<'py>(py: Python<'py>, scene: &Session) -> PyResult<Bound<'py, PyAny>> {
    let edited = scene.hold(py).session.edited_scene();
    pythonize::pythonize(py, &edited).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// Writes the scene as rendered now as RON to `path`; mesh files under its folder are named
/// relative to it, others by absolute paths.
pub fn save(py: Python<'_>, scene: &Session, path: &Path) -> PyResult<()> {
    let edited = scene.hold(py).session.edited_scene();
    let out = paths::meshes_for_file(&edited, path);
    lumen_scene::save(&out, path).map_err(|e| match e {
        lumen_scene::SaveError::Io { .. } => PyOSError::new_err(e.to_string()),
        _ => PyRuntimeError::new_err(e.to_string()),
    })
}

/// A session on a scene the loader or a dict gave (mesh paths made absolute, so that a later
/// change of working directory changes nothing).
fn start(mut loaded: Loaded, origin: &Path, base: &Path) -> lumen_session::Session {
    loaded.scene = paths::absolute_meshes(&loaded.scene, base);
    lumen_session::Session::new(loaded, origin, Default::default(), (None, None))
}

/// `lumen_rt.load(path, ...)`: the scene file at `path` by its kind.
#[pyfunction]
#[pyo3(signature = (path, defines=Vec::new(), frame=0, strict=false))]
pub fn load(
    py: Python<'_>,
    path: PathBuf,
    defines: Vec<String>,
    frame: i64,
    strict: bool,
) -> PyResult<Session> {
    let options = lumen_load::LoadOptions {
        defines,
        frame,
        strict,
        ..lumen_load::LoadOptions::default()
    };
    let loaded = detached(py, None, || lumen_load::load(&path, &options))?
        .map_err(|e| errors::load_error(py, &e))?;
    let warnings = loaded.warnings.clone();
    let base = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let session = start(loaded, &path, &base);
    Ok(Session::new(session, Some(path), warnings))
}

/// `lumen_rt.Scene.from_dict(d, base)`: a scene from a dict mirroring the RON format, checked
/// as a file is; mesh paths are relative to the folder `base`.
#[pyfunction]
pub fn from_dict(py: Python<'_>, d: &Bound<'_, PyAny>, base: PathBuf) -> PyResult<Session> {
    let mut de = pythonize::Depythonizer::from_object(d);
    let scene: Scene = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let at = e.path().to_string();
        let message = match at.as_str() {
            "." => e.inner().to_string(),
            _ => format!("{at}: {}", e.inner()),
        };
        errors::refused(py, message)
    })?;
    let scene = paths::absolute_meshes(&scene, &base);
    let origin = Path::new(DICT);
    let meshes = Arc::new(MeshCache::new());
    let desc = detached(py, None, || {
        lumen_scene::check_with(&scene, origin, &meshes)
    })?
    .map_err(|e| errors::invalid_scene(py, &e, true))?;
    let loaded = Loaded {
        files: lumen_scene::mesh_paths(&scene, origin),
        scene,
        desc,
        meshes,
        warnings: Vec::new(),
    };
    let session = start(loaded, origin, &base);
    Ok(Session::new(session, None, Vec::new()))
}
