//! The point the render data are relative to, so that f32 holds the visible scene finely.

use glam::DVec3;
use lumen_scene::Camera;

/// The world point the render data of a scene seen by `camera` are relative to: the camera's
/// eye rounded to a grid whose spacing is the power of two at or above four times the distance
/// from the eye to `look_at`. Every position is then at most a few view distances from it, so
/// f32 holds the visible scene as finely wherever it sits, and a scene near the origin keeps
/// the origin (its f32 values are then the file's own).
pub fn anchor(camera: &Camera) -> DVec3 {
    let view = (camera.look_at - camera.eye).length();
    let grid = (4.0 * view).log2().ceil().exp2();
    let anchor = (camera.eye / grid).round() * grid;
    if anchor.is_finite() {
        anchor
    } else {
        camera.eye
    }
}
