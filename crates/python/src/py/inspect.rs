//! What the notebook inspector asks of a scene besides the image and the probe: a pixel's
//! arrows, in the JSON `lumen serve`'s `/api/arrows` answers.

use lumen_render::SceneView;
use serde_json::{json, Value};

/// The arrows of pixel `x`, `y` as JSON, or the message of a pixel outside the image or a
/// length outside (0, 10000].
pub fn arrows_json(view: &SceneView<'_>, x: i64, y: i64, length: f32) -> Result<String, String> {
    if !(length.is_finite() && length > 0.0 && length <= 10_000.0) {
        return Err(format!("length={length}: use pixels in (0, 10000]"));
    }
    let (w, h) = (view.camera.camera.width(), view.camera.camera.height());
    let inside = |v: i64, n: u32| u32::try_from(v).ok().filter(|v| *v < n);
    let (Some(i), Some(j)) = (inside(x, w), inside(y, h)) else {
        return Err(format!("pixel {x},{y} is outside the {w}x{h} image"));
    };
    let segment = |s: Option<[(f32, f32); 2]>| s.map(|[a, b]| json!([[a.0, a.1], [b.0, b.1]]));
    let body: Value = match lumen_render::overlay::pixel_arrows(view, i, j, length) {
        None => json!({"x": i, "y": j, "n": null, "flipped": false, "lights": []}),
        Some(a) => json!({
            "x": i,
            "y": j,
            "n": segment(a.n),
            "flipped": a.flipped,
            "lights": a.lights.iter().map(|l| json!({
                "index": l.index,
                "ld": segment(l.ld),
                "dr": segment(l.dr),
                "occluded": l.occluded,
            })).collect::<Vec<_>>(),
        }),
    };
    Ok(body.to_string())
}
