use glam::{DVec3, Vec3};

use super::Rng;
use crate::{CameraError, PinholeCamera};

#[test]
fn centre_pixel_of_odd_image_looks_along_minus_w() {
    // Axis-aligned frame: w = +Z exactly, so the centre ray must be exactly -Z.
    let cam =
        PinholeCamera::new(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Vec3::Y, 60.0, 101, 51).unwrap();
    let r = cam.pixel_ray(50, 25);
    assert_eq!(r.origin, Vec3::new(0.0, 0.0, 5.0));
    assert_eq!(r.dir, Vec3::new(0.0, 0.0, -1.0));

    // General frame: the image-plane terms are exactly zero, so the direction is normalize(-w).
    let eye = Vec3::new(1.0, 2.0, 3.0);
    let look = Vec3::new(-2.0, 0.5, 1.0);
    let cam = PinholeCamera::new(eye, look, Vec3::new(0.1, 1.0, 0.0), 45.0, 333, 77).unwrap();
    let (_, _, w) = cam.basis();
    assert_eq!(cam.pixel_ray(166, 38).dir, (-w).normalize());
    let expected = (look - eye).normalize();
    assert!((cam.pixel_ray(166, 38).dir - expected).length() < 1e-6);
}

#[test]
fn corner_pixels_match_hand_computation() {
    // fov 90° → h = tan 45° = 1; 4×2 image → aspect 2. Looking down -Z with +Y up: u = +X, v = +Y.
    let cam =
        PinholeCamera::new(Vec3::ZERO, Vec3::new(0.0, 0.0, -1.0), Vec3::Y, 90.0, 4, 2).unwrap();
    let (u, v, w) = cam.basis();
    assert_eq!((u, v, w), (Vec3::X, Vec3::Y, Vec3::Z));
    // Pixel (i, j): sx = 2(i+.5)/4 - 1, sy = 1 - 2(j+.5)/2, dir ∝ (2 sx, sy, -1).
    let cases = [
        ((0, 0), Vec3::new(-1.5, 0.5, -1.0)), // top-left: sx = -0.75, sy = 0.5
        ((3, 0), Vec3::new(1.5, 0.5, -1.0)),  // top-right
        ((0, 1), Vec3::new(-1.5, -0.5, -1.0)), // bottom-left
        ((3, 1), Vec3::new(1.5, -0.5, -1.0)), // bottom-right
    ];
    for ((i, j), d) in cases {
        let got = cam.pixel_ray(i, j).dir;
        let want = d / 3.5f32.sqrt();
        assert!(
            (got - want).length() < 1e-6,
            "pixel ({i},{j}): {got} vs {want}"
        );
    }
    // The image corner itself: sx = -1, sy = 1 → (-2, 1, -1)/√6.
    let got = cam.ray_at(0.0, 0.0).dir;
    assert!((got - Vec3::new(-2.0, 1.0, -1.0) / 6f32.sqrt()).length() < 1e-6);
    // Exactly the contract's expression, evaluated in f32.
    let (i, j) = (1u32, 0u32);
    let h = (90f32.to_radians() / 2.0).tan();
    let sx = 2.0 * (i as f32 + 0.5) / 4.0 - 1.0;
    let sy = 1.0 - 2.0 * (j as f32 + 0.5) / 2.0;
    let want = (-w + sx * h * 2.0 * u + sy * h * v).normalize();
    assert_eq!(cam.pixel_ray(i, j).dir, want);
}

#[test]
fn project_inverts_pixel_rays() {
    let mut rng = Rng::new(7);
    let cam = PinholeCamera::new(
        Vec3::new(3.0, -1.0, 2.0),
        Vec3::new(0.0, 0.5, -4.0),
        Vec3::new(0.0, 0.0, 1.0),
        70.0,
        640,
        360,
    )
    .unwrap();
    for _ in 0..1000 {
        let i = rng.int(0, 639) as u32;
        let j = rng.int(0, 359) as u32;
        let r = cam.pixel_ray(i, j);
        let p = r.at(rng.range(0.1, 100.0));
        let (x, y) = cam.project(p).expect("in front");
        assert!((x - (i as f32 + 0.5)).abs() < 2e-3, "x {x} for pixel {i}");
        assert!((y - (j as f32 + 0.5)).abs() < 2e-3, "y {y} for pixel {j}");
        // Behind the camera (mirror the point through the eye): None.
        assert_eq!(cam.project(cam.eye() - (p - cam.eye())), None);
    }
    assert_eq!(cam.project(cam.eye()), None);
}

#[test]
fn ray_directions_agree_with_f64() {
    // Second method: the same contract in f64.
    let (eye, look, up) = (
        Vec3::new(-2.0, 4.0, 1.0),
        Vec3::new(1.0, 0.0, -3.0),
        Vec3::new(0.2, 1.0, 0.1),
    );
    let (wd, ht, fov) = (200u32, 150u32, 50.0f32);
    let cam = PinholeCamera::new(eye, look, up, fov, wd, ht).unwrap();
    let w = (eye.as_dvec3() - look.as_dvec3()).normalize();
    let u = up.as_dvec3().cross(w).normalize();
    let v = w.cross(u);
    let h = ((fov as f64).to_radians() * 0.5).tan();
    let aspect = wd as f64 / ht as f64;
    for j in (0..ht).step_by(7) {
        for i in (0..wd).step_by(11) {
            let sx = 2.0 * (i as f64 + 0.5) / wd as f64 - 1.0;
            let sy = 1.0 - 2.0 * (j as f64 + 0.5) / ht as f64;
            let d: DVec3 = (-w + sx * h * aspect * u + sy * h * v).normalize();
            let got = cam.pixel_ray(i, j).dir.as_dvec3();
            assert!((got - d).length() < 1e-6);
        }
    }
}

#[test]
fn invalid_cameras_are_errors() {
    let ok = |eye, look, up, fov, w, h| PinholeCamera::new(eye, look, up, fov, w, h);
    let (e, l) = (Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO);
    assert!(ok(e, l, Vec3::Y, 60.0, 10, 10).is_ok());
    assert!(matches!(
        ok(e, l, Vec3::Z, 60.0, 10, 10),
        Err(CameraError::UpParallelToView { .. })
    ));
    assert!(matches!(
        ok(e, l, Vec3::new(0.0, 0.0, -3.0), 60.0, 10, 10),
        Err(CameraError::UpParallelToView { .. })
    ));
    assert!(matches!(
        ok(e, l, Vec3::ZERO, 60.0, 10, 10),
        Err(CameraError::UpParallelToView { .. })
    ));
    assert!(matches!(
        ok(e, e, Vec3::Y, 60.0, 10, 10),
        Err(CameraError::EyeAtTarget(_))
    ));
    for fov in [0.0, 180.0, -5.0, 200.0, f32::NAN] {
        assert!(matches!(
            ok(e, l, Vec3::Y, fov, 10, 10),
            Err(CameraError::FovOutOfRange(_))
        ));
    }
    assert!(matches!(
        ok(e, l, Vec3::Y, 60.0, 0, 10),
        Err(CameraError::ZeroSize {
            width: 0,
            height: 10
        })
    ));
    assert!(matches!(
        ok(e, l, Vec3::Y, 60.0, 10, 0),
        Err(CameraError::ZeroSize { .. })
    ));
    assert!(matches!(
        ok(Vec3::NAN, l, Vec3::Y, 60.0, 10, 10),
        Err(CameraError::NonFinite { .. })
    ));
    let cam = ok(e, l, Vec3::Y, 60.0, 12, 34).unwrap();
    assert_eq!((cam.width(), cam.height(), cam.eye()), (12, 34, e));
    assert_eq!(
        ok(e, l, Vec3::Z, 60.0, 10, 10).unwrap_err().to_string(),
        "the up vector [0, 0, 1] is zero or parallel to the view direction [0, 0, -5]"
    );
}
