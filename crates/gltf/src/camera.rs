//! The camera: the first in node order or the one asked for, placed by its node (eye at the
//! node's origin, looking along its −Z with its +Y up); or, without one, a camera framing the
//! scene.

use glam::{DAffine3, DVec3};
use lumen_scene::format::Camera;

use crate::{extras, CameraChoice, ErrorKind, GltfError};

/// The image height glTF cameras get (the format gives only an aspect ratio).
pub const HEIGHT: u32 = 480;

/// Field of view of the camera made for a file without one, degrees.
pub const FRAMING_FOV: f64 = 40.0;

/// A camera placed by a node, in node order.
pub(crate) struct Placed<'a> {
    pub camera: gltf::Camera<'a>,
    pub node: gltf::Node<'a>,
    pub world: DAffine3,
}

fn describe(c: &gltf::Camera) -> String {
    crate::item("cameras", c.index(), c.name())
}

/// The camera `choice` names (default: the first placed), as lumen's camera.
pub(crate) fn choose(
    placed: &[Placed],
    choice: Option<&CameraChoice>,
    lumen_file: bool,
    file: &std::path::Path,
) -> Result<Option<Camera>, GltfError> {
    let found = match choice {
        None => placed.first(),
        Some(c) => {
            let hit = placed.iter().find(|p| match c {
                CameraChoice::Index(i) => p.camera.index() == *i,
                CameraChoice::Name(n) => {
                    p.camera.name() == Some(n.as_str()) || p.node.name() == Some(n.as_str())
                }
            });
            if hit.is_none() {
                let names: Vec<String> = placed.iter().map(|p| describe(&p.camera)).collect();
                let wanted = match c {
                    CameraChoice::Index(i) => format!("cameras[{i}] in the default scene"),
                    CameraChoice::Name(n) => format!("camera named {n:?}"),
                };
                let have = if names.is_empty() {
                    "it places no camera".to_string()
                } else {
                    format!("it places {}", names.join(", "))
                };
                let message = format!("--camera: no {wanted} ({have})");
                return Err(GltfError::new(ErrorKind::Unsupported, file, message));
            }
            hit
        }
    };
    let Some(p) = found else { return Ok(None) };
    if lumen_file {
        if let Some(exact) = extras::get::<Camera>(p.node.extras(), "camera") {
            return Ok(Some(exact));
        }
    }
    let persp = match p.camera.projection() {
        gltf::camera::Projection::Perspective(persp) => persp,
        gltf::camera::Projection::Orthographic(_) => {
            let message = format!(
                "{}: orthographic cameras are outside lumen's model (a pinhole camera); choose another with --camera",
                describe(&p.camera)
            );
            return Err(GltfError::new(ErrorKind::Unsupported, file, message));
        }
    };
    let eye = p.world.translation;
    let forward = p.world.transform_vector3(DVec3::NEG_Z).normalize_or_zero();
    let up = p.world.transform_vector3(DVec3::Y).normalize_or_zero();
    if forward == DVec3::ZERO || up == DVec3::ZERO || forward.cross(up).length() < 1e-9 {
        let message = format!(
            "{}: its node's transform has no direction to look along",
            describe(&p.camera)
        );
        return Err(GltfError::new(ErrorKind::Data, file, message));
    }
    let width = match persp.aspect_ratio() {
        Some(a) => ((HEIGHT as f64 * a as f64).round())
            .clamp(1.0, lumen_scene::MAX_IMAGE_SIZE as f64) as u32,
        None => 640,
    };
    Ok(Some(Camera {
        eye: eye.into(),
        look_at: (eye + forward).into(),
        up: up.into(),
        fov_y: (persp.yfov() as f64).to_degrees(),
        width,
        height: HEIGHT,
    }))
}

/// A camera looking at the centre of `bounds` from 30° above the +Z side (glTF viewers look
/// along −Z), far enough away to see all of it (its bounding sphere fits the vertical field
/// of view), 640x480.
pub(crate) fn framing(bounds: Option<(DVec3, DVec3)>) -> Camera {
    let (lo, hi) = bounds.unwrap_or((DVec3::splat(-1.0), DVec3::splat(1.0)));
    let centre = (lo + hi) * 0.5;
    let radius = ((hi - lo).length() * 0.5)
        .max(1e-3 * centre.abs().max_element())
        .max(1e-6);
    let distance = radius / (FRAMING_FOV.to_radians() * 0.5).sin() * 1.05;
    Camera {
        eye: (centre + DVec3::new(0.0, 0.5, 0.75_f64.sqrt()) * distance).into(),
        look_at: centre.into(),
        up: (0.0, 1.0, 0.0),
        fov_y: FRAMING_FOV,
        width: 640,
        height: HEIGHT,
    }
}
