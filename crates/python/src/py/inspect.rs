//! What the notebook inspector asks of a scene besides the image and the probe: a pixel's
//! arrows, in the JSON `lumen serve`'s `/api/arrows` answers.

use lumen_render::SceneView;
use pyo3::exceptions::PyValueError;
use pyo3::PyResult;

/// The arrows of pixel `x`, `y` as JSON; a `ValueError` for a pixel outside the image or a
/// length outside (0, 10000].
pub fn arrows_json(view: &SceneView<'_>, x: i64, y: i64, length: f32) -> PyResult<String> {
    if !(length.is_finite() && length > 0.0 && length <= 10_000.0) {
        return Err(PyValueError::new_err(format!(
            "length={length}: use pixels in (0, 10000]"
        )));
    }
    let (w, h) = (view.camera.camera.width(), view.camera.camera.height());
    let inside = |v: i64, n: u32| u32::try_from(v).ok().filter(|v| *v < n);
    let (Some(i), Some(j)) = (inside(x, w), inside(y, h)) else {
        return Err(PyValueError::new_err(format!(
            "pixel {x},{y} is outside the {w}x{h} image"
        )));
    };
    Ok(lumen_session::arrows::arrows_json(view, i, j, length).to_string())
}
