//! The render's error type.

use bevy_ecs::prelude::Resource;
use lumen_geometry::CameraError;

/// Why the world could not be rendered.
#[derive(Resource, Clone, Debug, PartialEq, thiserror::Error)]
pub enum RenderError {
    /// The world has no `Camera` resource.
    #[error("the scene has no camera")]
    NoCamera,
    /// The camera is unusable.
    #[error("camera: {0}")]
    Camera(#[from] CameraError),
    /// The camera is unusable in double precision.
    #[error("camera: {0}")]
    CameraF64(#[from] lumen_geometry::double::CameraError),
}
