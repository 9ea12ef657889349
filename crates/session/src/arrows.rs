//! A pixel's arrows (`n`, and per light `ld` and `dr`, as screen segments) in the JSON the
//! page draws them from, for every front end that shows the page (`/api/arrows`, the notebook).

use lumen_render::SceneView;
use serde_json::{json, Value};

/// The arrows of pixel `x`, `y` (inside the image), each `length` pixels long.
pub fn arrows_json(view: &SceneView<'_>, x: u32, y: u32, length: f32) -> Value {
    let segment = |s: Option<[(f32, f32); 2]>| s.map(|[a, b]| json!([[a.0, a.1], [b.0, b.1]]));
    match lumen_render::overlay::pixel_arrows(view, x, y, length) {
        None => json!({"x": x, "y": y, "n": null, "flipped": false, "lights": []}),
        Some(a) => json!({
            "x": x,
            "y": y,
            "n": segment(a.n),
            "flipped": a.flipped,
            "lights": a.lights.iter().map(|l| json!({
                "index": l.index,
                "ld": segment(l.ld),
                "dr": segment(l.dr),
                "occluded": l.occluded,
            })).collect::<Vec<_>>(),
        }),
    }
}
