//! The pinhole camera.

use super::{Real, Vec3};

use super::Ray;

/// Why a [`PinholeCamera`] cannot be made.
#[derive(thiserror::Error, Debug, Clone, PartialEq)]
pub enum CameraError {
    /// Width or height is zero.
    #[error("the image size {width}x{height} has a zero side")]
    ZeroSize {
        /// Width in pixels.
        width: u32,
        /// Height in pixels.
        height: u32,
    },
    /// The vertical field of view is not in (0, 180) degrees.
    #[error("the vertical field of view {0}° is not in (0°, 180°)")]
    FovOutOfRange(Real),
    /// The eye is where it looks at, so there is no view direction.
    #[error("the eye {0} is the point it looks at")]
    EyeAtTarget(Vec3),
    /// `up` is zero or parallel to the view direction, so it does not fix the camera's roll.
    #[error("the up vector {up} is zero or parallel to the view direction {view}")]
    UpParallelToView {
        /// The given up vector.
        up: Vec3,
        /// The view direction `look_at - eye`.
        view: Vec3,
    },
    /// An input has a NaN or infinite coordinate.
    #[error("the camera has a non-finite input (eye {eye}, look_at {look_at}, up {up})")]
    NonFinite {
        /// Eye.
        eye: Vec3,
        /// Target.
        look_at: Vec3,
        /// Up.
        up: Vec3,
    },
}

/// A pinhole camera producing one primary ray per image position.
///
/// Frame: `w = normalize(eye - look_at)` (backwards), `u = normalize(up × w)` (right),
/// `v = w × u` (up in the image); `h = tan(fov_y / 2)`, `aspect = width / height`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PinholeCamera {
    eye: Vec3,
    u: Vec3,
    v: Vec3,
    w: Vec3,
    h: Real,
    aspect: Real,
    width: u32,
    height: u32,
}

impl PinholeCamera {
    /// Errors if up is parallel to the view direction, eye == look_at, fov outside (0,180), width/height 0.
    pub fn new(
        eye: Vec3,
        look_at: Vec3,
        up: Vec3,
        fov_y_degrees: Real,
        width: u32,
        height: u32,
    ) -> Result<PinholeCamera, CameraError> {
        if width == 0 || height == 0 {
            return Err(CameraError::ZeroSize { width, height });
        }
        if !(fov_y_degrees > 0.0 && fov_y_degrees < 180.0) {
            return Err(CameraError::FovOutOfRange(fov_y_degrees));
        }
        if !(eye.is_finite() && look_at.is_finite() && up.is_finite()) {
            return Err(CameraError::NonFinite { eye, look_at, up });
        }
        let w = (eye - look_at)
            .try_normalize()
            .ok_or(CameraError::EyeAtTarget(eye))?;
        let side = up.cross(w);
        // Relative test: sin(angle(up, w)) below 1e-6 leaves the roll to rounding noise.
        if !(side.length() > 1e-6 * up.length()) {
            return Err(CameraError::UpParallelToView {
                up,
                view: look_at - eye,
            });
        }
        let u = side.normalize();
        let v = w.cross(u);
        Ok(PinholeCamera {
            eye,
            u,
            v,
            w,
            h: (fov_y_degrees.to_radians() / 2.0).tan(),
            aspect: width as Real / height as Real,
            width,
            height,
        })
    }

    /// Ray through image position (x, y) in pixel units: x in [0, width], y in [0, height], (0,0) the top-left corner; the pixel (i, j) centre is (i + 0.5, j + 0.5).
    ///
    /// Direction: `normalize(-w + (2x/width - 1)·h·aspect·u + (1 - 2y/height)·h·v)`, evaluated in
    /// exactly this order in f32 so that other implementations of the contract agree bit for bit.
    #[inline]
    pub fn ray_at(&self, x: Real, y: Real) -> Ray {
        let sx = 2.0 * x / self.width as Real - 1.0;
        let sy = 1.0 - 2.0 * y / self.height as Real;
        let dir = -self.w + sx * self.h * self.aspect * self.u + sy * self.h * self.v;
        Ray {
            origin: self.eye,
            dir: dir.normalize(),
        }
    }

    /// Ray through the centre of pixel column i, row j.
    #[inline]
    pub fn pixel_ray(&self, i: u32, j: u32) -> Ray {
        self.ray_at(i as Real + 0.5, j as Real + 0.5)
    }

    /// Projects a world point to image coordinates (x, y) as ray_at uses them, or None if it is behind the camera. (Used by debug overlays.)
    ///
    /// Points in the eye's plane (depth 0) count as behind. The result may lie outside the image.
    pub fn project(&self, p: Vec3) -> Option<(Real, Real)> {
        let d = p - self.eye;
        let depth = -d.dot(self.w);
        if !(depth > 0.0) {
            return None;
        }
        let sx = d.dot(self.u) / (depth * self.h * self.aspect);
        let sy = d.dot(self.v) / (depth * self.h);
        Some((
            (sx + 1.0) * 0.5 * self.width as Real,
            (1.0 - sy) * 0.5 * self.height as Real,
        ))
    }

    /// Image width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Image height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Eye position (origin of every ray).
    pub fn eye(&self) -> Vec3 {
        self.eye
    }

    /// The camera frame `(u, v, w)`: right, up, backwards (unit, orthogonal).
    pub fn basis(&self) -> (Vec3, Vec3, Vec3) {
        (self.u, self.v, self.w)
    }

    /// `h` and `aspect`: the image spans `h · aspect` to either side and `h` up and down on
    /// the plane at distance 1 along `-w`, as [`ray_at`](Self::ray_at) scales them (for
    /// screen binning).
    pub(crate) fn half_extents(&self) -> (Real, Real) {
        (self.h, self.aspect)
    }
}
