//! The native scene's Python methods: the render, AOV, probe and image calls here; edits,
//! getters and the dict form in `py::edits`; the inspectors' worker in `py::shown`. What the
//! scene holds (a [`lumen_session::Session`] behind a lock) is in `py::state`.

use std::path::{Path, PathBuf};

use lumen_render::aov::{render_aovs, Aov};
use lumen_render::output::{self, OutputFormat};
use lumen_render::request::{RenderPlan, RenderRequest};
use lumen_render::{Frame, LayerName, Precision, RenderOptions};
use lumen_session::edit::Edit;
use lumen_session::Rendered;
use numpy::{PyArray3, PyReadonlyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use crate::py::edits::{self, PyLightRef};
use crate::py::run::{interruptible, Report};
use crate::py::shown::{self, Feed};
use crate::py::state::{Held, Session, State};
use crate::py::values::{self, to_numpy, PyValue};
use crate::py::{errors, inspect};

impl Session {
    /// The state held off from the inspectors' worker, its render data brought up to date for
    /// `checked`'s size (rendered first if stale): what probes, AOVs and arrows read.
    fn viewed(&self, py: Python<'_>, checked: &Checked) -> PyResult<Held<'_>> {
        let mut held = self.hold(py);
        update_view(py, &mut held, checked)?;
        Ok(held)
    }
}

/// A checked request, its threads taken out of the options: the pass runs on the pool of
/// the call (`crate::pool`), which has that many threads.
struct Checked {
    /// Sampling and precision (`threads` is `None`).
    options: RenderOptions,
    /// The pool's thread count (`None`: all cores).
    threads: Option<usize>,
    /// Width and height overrides.
    size: (Option<u32>, Option<u32>),
}

/// Checks `request` as every front end's are.
fn check(request: &RenderRequest) -> PyResult<Checked> {
    let RenderPlan {
        mut options, size, ..
    } = request
        .check()
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let threads = options.threads.take();
    Ok(Checked {
        options,
        threads,
        size,
    })
}

/// Renders `state` with `checked`'s options and size, interruptibly.
fn render_state(
    py: Python<'_>,
    state: &mut State,
    checked: &Checked,
    report: Option<&Report<'_>>,
) -> PyResult<Rendered> {
    let size = state.size_for(checked.size);
    let rendered = interruptible(py, checked.threads, report, |progress| {
        state.session.set_size(size);
        state.session.set_options(checked.options);
        state.session.render(progress)
    })?;
    match rendered {
        Ok(r) => {
            state.timings = r.timings.clone();
            Ok(r)
        }
        // (Only an interrupt cancels, and that returned above.)
        Err(e) => Err(errors::render_failure(py, &e, state.origin.as_deref())),
    }
}

/// Brings the f32 render data of the world up to date for a probe or AOVs (rendering the
/// image if anything changed, as the command line does before them).
fn update_view(py: Python<'_>, state: &mut State, checked: &Checked) -> PyResult<()> {
    let size = state.size_for(checked.size);
    state.session.set_size(size);
    state.session.set_options(RenderOptions::default());
    if state.session.is_stale() || lumen_render::view(state.session.world()).is_none() {
        render_state(py, state, checked, None)?;
    }
    Ok(())
}

/// The size arguments of a call that only sizes the image.
fn sized(width: Option<i64>, height: Option<i64>, threads: Option<i64>) -> PyResult<Checked> {
    check(&RenderRequest {
        width,
        height,
        threads,
        ..RenderRequest::default()
    })
}

#[pymethods]
impl Session {
    /// The beauty image as float32 (H, W, 3), linear, row 0 at the top: the EXR `lumen
    /// render` writes with the same options, bit for bit.
    /// `progress`, when given, is called with `(rows done, rows)` while it renders.
    #[pyo3(signature = (*, spp=None, adaptive=None, precision=None, width=None, height=None, threads=None, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn render<'py>(
        &self,
        py: Python<'py>,
        spp: Option<i64>,
        adaptive: Option<f64>,
        precision: Option<String>,
        width: Option<i64>,
        height: Option<i64>,
        threads: Option<i64>,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray3<f32>>> {
        let precision = precision
            .as_deref()
            .map(str::parse::<Precision>)
            .transpose();
        let checked = check(&RenderRequest {
            spp,
            adaptive,
            precision: precision.clone().unwrap_or_default(),
            width,
            height,
            threads,
            ..RenderRequest::default()
        })?;
        // The precision is refused after the other arguments, as it always was.
        precision.map_err(|e| PyValueError::new_err(format!("precision: {e}")))?;
        let mut guard = self.hold(py);
        let report = progress.map(|call| Report {
            call,
            total: u64::from(
                guard
                    .size_for(checked.size)
                    .1
                    .unwrap_or(guard.image_size().1),
            ),
        });
        let rendered = render_state(py, &mut guard, &checked, report.as_ref())?;
        drop(guard);
        to_numpy(py, rendered.frame)
    }

    /// Term images: name (as the `--aov` files: `diffuse`, `diffuse.L0`, ...) to float32
    /// (H, W, 3) values, those of the EXR files.
    #[pyo3(signature = (names, per_light=false, *, width=None, height=None, threads=None))]
    fn render_aovs<'py>(
        &self,
        py: Python<'py>,
        names: Vec<String>,
        per_light: bool,
        width: Option<i64>,
        height: Option<i64>,
        threads: Option<i64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let aovs = names
            .iter()
            .map(|n| n.parse::<Aov>())
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let checked = sized(width, height, threads)?;
        let guard = self.viewed(py, &checked)?;
        let session = &guard.session;
        let images = interruptible(py, checked.threads, None, |_| {
            let view = lumen_render::view(session.world())?;
            let set = render_aovs(&view, &RenderOptions::default(), per_light);
            let names = LayerName::requested(&aovs, per_light, set.light_count);
            let images: Vec<(String, Frame)> = names
                .into_iter()
                .filter_map(|name| Some((name.to_string(), set.layer(name)?)))
                .collect();
            Some(images)
        })?
        .ok_or_else(|| PyRuntimeError::new_err("lumen: internal error: no render data"))?;
        drop(guard);
        let out = PyDict::new(py);
        for (name, frame) in images {
            out.set_item(name, to_numpy(py, frame)?)?;
        }
        Ok(out)
    }

    /// Layer `name` (`diffuse`, `diffuse.L0`, `clip`, ...) as `lumen serve`'s page shows it:
    /// its values, the clip layer as its marking; float32 (H, W, 3).
    fn shown_layer<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray3<f32>>> {
        let no_layer = || PyValueError::new_err(format!("no layer {name:?}"));
        let layer: LayerName = name.parse().map_err(|_| no_layer())?;
        let checked = sized(None, None, None)?;
        let guard = self.viewed(py, &checked)?;
        let session = &guard.session;
        let frame = interruptible(py, checked.threads, None, |_| {
            let view = lumen_render::view(session.world())?;
            let per_light = matches!(layer, LayerName::Light { .. });
            render_aovs(&view, &RenderOptions::default(), per_light).shown_layer(layer)
        })?
        .ok_or_else(no_layer)?;
        drop(guard);
        to_numpy(py, frame)
    }

    /// The JSON `lumen probe SCENE --pixel X,Y --json` prints for this pixel.
    #[pyo3(signature = (x, y, *, width=None, height=None))]
    fn probe_json(
        &self,
        py: Python<'_>,
        x: i64,
        y: i64,
        width: Option<i64>,
        height: Option<i64>,
    ) -> PyResult<String> {
        let checked = sized(width, height, None)?;
        let guard = self.viewed(py, &checked)?;
        let world = guard.session.world();
        let view = lumen_render::view(world)
            .ok_or_else(|| PyRuntimeError::new_err("lumen: internal error: no render data"))?;
        let (w, h) = (view.camera.camera.width(), view.camera.camera.height());
        let inside = |v: i64, n: u32| u32::try_from(v).ok().filter(|v| *v < n);
        let (Some(i), Some(j)) = (inside(x, w), inside(y, h)) else {
            let message = format!("pixel {x},{y} is outside the {w}x{h} image");
            return Err(PyValueError::new_err(message));
        };
        let probe = lumen_render::probe(&view, i, j);
        Ok(lumen_render::probe::json::probe_json(
            world,
            view.lights,
            &probe,
        ))
    }

    /// The `n`, `ld` and `dr` arrows of a pixel in screen space, as `lumen serve`'s
    /// `/api/arrows` gives them (JSON), for arrows `length` pixels long.
    #[pyo3(signature = (x, y, length=40.0))]
    fn arrows_json(&self, py: Python<'_>, x: i64, y: i64, length: f32) -> PyResult<String> {
        let checked = sized(None, None, None)?;
        let guard = self.viewed(py, &checked)?;
        let view = lumen_render::view(guard.session.world())
            .ok_or_else(|| PyRuntimeError::new_err("lumen: internal error: no render data"))?;
        inspect::arrows_json(&view, x, y, length)
    }

    /// A feed of what the inspectors' render worker publishes (started if none runs; it
    /// stops when the last feed closes).
    fn subscribe(slf: &Bound<'_, Self>) -> Feed {
        shown::subscribe(slf)
    }

    /// What the inspectors' worker published: the state (`lumen serve`'s `/api/state`) and
    /// the image, if its generation is not `known`.
    #[pyo3(signature = (known=None))]
    #[allow(clippy::type_complexity)]
    fn shown<'py>(
        &self,
        py: Python<'py>,
        known: Option<u64>,
    ) -> PyResult<(Bound<'py, PyAny>, Option<Bound<'py, PyAny>>)> {
        shown::shown(self, py, known)
    }

    /// Waits up to `timeout` seconds until the inspectors' worker has nothing to render.
    fn wait_idle(&self, py: Python<'_>, timeout: f64) -> PyResult<bool> {
        shown::wait_idle(self, py, timeout)
    }

    /// Publishes why an inspector's edit was refused, until the next applied edit.
    fn refuse(&self, message: &str) -> PyResult<()> {
        shown::refuse(self, message)
    }

    /// The layers an inspector lists: `beauty`, the AOVs and each light's terms.
    fn layer_names(&self, py: Python<'_>) -> Vec<String> {
        let lights = self.hold(py).session.desc().lights.len();
        lumen_session::summary::layer_names(lights)
    }

    /// The scene with its edits as glTF binary: the bytes `lumen serve`'s `/api/scene.glb`
    /// gives (what the inspector's 3D view loads).
    fn scene_glb<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let guard = self.hold(py);
        let bytes = lumen_gltf::write(guard.session.desc(), lumen_gltf::WriteFormat::Glb)
            .map_err(|e| PyRuntimeError::new_err(format!("cannot write glTF: {e}")))?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// The PNG (or, with `format="exr"`, EXR) bytes `lumen render` writes.
    #[pyo3(signature = (format="png", *, width=None, height=None, threads=None))]
    fn encode<'py>(
        &self,
        py: Python<'py>,
        format: &str,
        width: Option<i64>,
        height: Option<i64>,
        threads: Option<i64>,
    ) -> PyResult<Bound<'py, PyBytes>> {
        let format = match format {
            "png" => OutputFormat::Png,
            "exr" => OutputFormat::Exr,
            other => {
                let message = format!("{other:?} is not an image format: use \"png\" or \"exr\"");
                return Err(PyValueError::new_err(message));
            }
        };
        let checked = sized(width, height, threads)?;
        let mut guard = self.hold(py);
        let frame = render_state(py, &mut guard, &checked, None)?.frame;
        drop(guard);
        let bytes =
            crate::py::run::detached(py, checked.threads, || output::encode(&frame, format))?
                .map_err(|e| PyRuntimeError::new_err(format!("cannot encode the image: {e}")))?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// Sets one field of a material (`emission`, `ambient`, `diffuse`, `specular`, `k_spec`,
    /// `k_trans`); checked as a file is.
    fn edit_material(
        &self,
        py: Python<'_>,
        name: String,
        field: &str,
        value: PyValue,
    ) -> PyResult<()> {
        edits::material(py, self, name, field, value)
    }

    /// Sets one field of a light (`color`, `position`, `direction`, `attenuation`, `cutoff`,
    /// `drop_off`), by index or name.
    fn edit_light(
        &self,
        py: Python<'_>,
        light: PyLightRef,
        field: &str,
        value: PyValue,
    ) -> PyResult<()> {
        edits::light(py, self, light, field, value)
    }

    /// Sets one field of the camera (`eye`, `look_at`, `up`, `fov_y`).
    fn edit_camera(&self, py: Python<'_>, field: &str, value: PyValue) -> PyResult<()> {
        edits::camera(py, self, field, value)
    }

    /// Mutes (colour zero) or unmutes a light.
    fn mute(&self, py: Python<'_>, light: PyLightRef, muted: bool) -> PyResult<()> {
        let light = light.into();
        edits::apply(py, self, Edit::Mute { light, muted })
    }

    /// Lights only this light, or (None) every unmuted light again.
    #[pyo3(signature = (light=None))]
    fn solo(&self, py: Python<'_>, light: Option<PyLightRef>) -> PyResult<()> {
        edits::apply(py, self, Edit::Solo(light.map(Into::into)))
    }

    /// Applies an edit in the form the page posts to `lumen serve`'s `/api/edit` (a dict:
    /// `{"light": 1, "field": "position", "value": [1, 2, 3]}`, ...), as serve reads it.
    fn edit_json(&self, py: Python<'_>, body: &Bound<'_, PyAny>) -> PyResult<()> {
        edits::apply_json(py, self, body)
    }

    /// Drops every edit: the scene as loaded.
    fn reset(&self, py: Python<'_>) -> PyResult<()> {
        edits::apply(py, self, Edit::Reset)
    }

    /// Adds a mesh held in memory: vertices (N, 3) float64, faces (M, 3) int64, normals
    /// (N, 3) or None.
    #[pyo3(signature = (vertices, faces, material, normals=None, name=None))]
    fn add_mesh(
        &self,
        py: Python<'_>,
        vertices: PyReadonlyArray2<'_, f64>,
        faces: PyReadonlyArray2<'_, i64>,
        material: String,
        normals: Option<PyReadonlyArray2<'_, f64>>,
        name: Option<String>,
    ) -> PyResult<()> {
        let object = values::mesh(&vertices, &faces, normals.as_ref(), material, name)?;
        edits::apply(py, self, Edit::Add(object))
    }

    /// The material names, in file order.
    fn material_names(&self, py: Python<'_>) -> Vec<String> {
        edits::material_names(py, self)
    }

    /// Every field of a material, as edited.
    fn material<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        edits::material_values(py, self, name)
    }

    /// Every light's fields, as edited, with `kind`, `name`, `muted` and `soloed`.
    fn lights<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        edits::lights(py, self)
    }

    /// The camera's fields, as edited.
    fn camera<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        edits::camera_values(py, self)
    }

    /// The scene as rendered now, as a dict mirroring the RON format.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        edits::to_dict(py, self)
    }

    /// Writes the scene as rendered now as a RON file.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        edits::save(py, self, &path)
    }

    /// The size of a render without size arguments: (width, height).
    #[getter]
    fn size(&self, py: Python<'_>) -> (u32, u32) {
        self.hold(py).image_size()
    }

    /// The size set by `set_size`: (width or None, height or None).
    #[getter]
    fn size_override(&self, py: Python<'_>) -> (Option<u32>, Option<u32>) {
        self.hold(py).size
    }

    /// Sets the image size of later renders (`None`: the camera's); only the camera is rebuilt.
    #[pyo3(signature = (width=None, height=None))]
    fn set_size(&self, py: Python<'_>, width: Option<i64>, height: Option<i64>) -> PyResult<()> {
        let checked = sized(width, height, None)?;
        let mut guard = self.hold(py);
        guard.size = checked.size;
        guard.session.set_size(checked.size);
        guard.changed();
        Ok(())
    }

    /// How many times each piece of render data was built: geometry (the BVH), materials,
    /// lights, camera.
    #[getter]
    fn rebuilds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let counts = self
            .hold(py)
            .session
            .world()
            .get_resource::<lumen_render::RebuildCounts>()
            .copied()
            .unwrap_or_default();
        values::to_py(py, &lumen_session::summary::Rebuilds::from(counts))
    }

    /// The steps of the last render and their milliseconds (`sync`, `geometry`, ..., `render`).
    #[getter]
    fn timings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (step, ms) in &self.hold(py).timings {
            d.set_item(*step, *ms)?;
        }
        Ok(d)
    }

    /// What the reader approximated or skipped.
    #[getter]
    fn warnings(&self, py: Python<'_>) -> Vec<String> {
        self.hold(py).warnings.clone()
    }

    /// The scene file, or None for a scene made from a dict.
    #[getter]
    fn path(&self, py: Python<'_>) -> Option<PathBuf> {
        self.hold(py).origin.clone()
    }
}

/// Writes a float32 (H, W, 3) array as `lumen render` writes a frame: PNG or EXR by the
/// extension, atomically.
#[pyfunction]
pub fn write_image(
    py: Python<'_>,
    path: PathBuf,
    image: numpy::PyReadonlyArray3<'_, f32>,
) -> PyResult<()> {
    let view = image.as_array();
    let (h, w, c) = view.dim();
    if c != 3 || w == 0 || h == 0 {
        let message =
            format!("the image must have shape (H, W, 3) with H, W >= 1, got ({h}, {w}, {c})");
        return Err(PyValueError::new_err(message));
    }
    let (Ok(width), Ok(height)) = (u32::try_from(w), u32::try_from(h)) else {
        return Err(PyValueError::new_err("the image is too large"));
    };
    let pixels = view
        .rows()
        .into_iter()
        .map(|p| glam::Vec3::new(p[0], p[1], p[2]))
        .collect();
    let frame = Frame {
        width,
        height,
        pixels,
    };
    write_frame(py, &frame, &path)
}

fn write_frame(py: Python<'_>, frame: &Frame, path: &Path) -> PyResult<()> {
    crate::py::run::detached(py, None, || output::write(frame, path))?.map_err(|e| match e {
        output::OutputError::UnknownFormat(_) => PyValueError::new_err(e.to_string()),
        _ => pyo3::exceptions::PyOSError::new_err(e.to_string()),
    })
}
