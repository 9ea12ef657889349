//! Draws every vector kind, markers and the legend over a gradient and writes a PNG.
//!
//! ```sh
//! cargo run -p lumen-debug --example overlay -- /tmp/overlay.png
//! ```
//!
//! The points are on an imaginary unit sphere seen by the pinhole camera of the scene
//! contract, lit by one point light; no renderer is involved: the overlay only needs a
//! projection closure.

use glam::Vec3;
use lumen_debug::{ArrowStyle, Color, Corner, MarkerShape, Overlay, VectorKind};

const WIDTH: u32 = 640;
const HEIGHT: u32 = 400;

/// The contract's pinhole camera as a projection: world point -> image (x, y).
fn camera(
    eye: Vec3,
    look_at: Vec3,
    fov_y_deg: f32,
    width: u32,
    height: u32,
) -> impl Fn(Vec3) -> Option<(f32, f32)> {
    let w = (eye - look_at).normalize();
    let u = Vec3::Y.cross(w).normalize();
    let v = w.cross(u);
    let h = (fov_y_deg.to_radians() / 2.0).tan();
    let aspect = width as f32 / height as f32;
    let (wf, hf) = (width as f32, height as f32);
    move |p: Vec3| {
        let d = p - eye;
        let depth = -d.dot(w);
        if depth <= 1e-4 {
            return None;
        }
        let x = d.dot(u) / (depth * h * aspect);
        let y = d.dot(v) / (depth * h);
        Some(((x + 1.0) / 2.0 * wf, (1.0 - y) / 2.0 * hf))
    }
}

fn gradient(width: u32, height: u32) -> Vec<u8> {
    let mut rgb = Vec::with_capacity((width * height * 3) as usize);
    for j in 0..height {
        for i in 0..width {
            let s = i as f32 / (width - 1) as f32;
            let t = j as f32 / (height - 1) as f32;
            rgb.push((30.0 + 60.0 * s) as u8);
            rgb.push((30.0 + 40.0 * t) as u8);
            rgb.push((90.0 - 50.0 * t) as u8);
        }
    }
    rgb
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "overlay.png".to_string());

    let eye = Vec3::new(0.0, 1.5, 6.0);
    let project = camera(eye, Vec3::new(0.0, 0.5, 0.0), 40.0, WIDTH, HEIGHT);
    let mut overlay = Overlay::from_rgb8(WIDTH, HEIGHT, &gradient(WIDTH, HEIGHT))?;

    let center = Vec3::new(0.0, 0.5, 0.0);
    let light = Vec3::new(2.5, 3.0, 2.0);
    let len = 60.0;

    // The sphere's equator in the z = 0 plane, for orientation.
    for k in 0..48 {
        let a = k as f32 / 48.0 * std::f32::consts::TAU;
        let b = (k + 1) as f32 / 48.0 * std::f32::consts::TAU;
        let ring = |t: f32| project(center + Vec3::new(t.cos(), t.sin(), 0.0));
        if let (Some(p), Some(q)) = (ring(a), ring(b)) {
            let style = ArrowStyle::new(Color::rgba(255, 255, 255, 90))
                .with_head(0.0)
                .with_width(1.0);
            overlay.arrow(p, q, &style);
        }
    }

    // Lit points on the front of the sphere: n, ld (drawn as -ld, towards the light) and dr.
    for (k, dir) in [
        Vec3::new(0.3, 0.6, 0.75),
        Vec3::new(0.8, 0.1, 0.6),
        Vec3::new(-0.2, 0.3, 0.93),
    ]
    .into_iter()
    .enumerate()
    {
        let n = dir.normalize();
        let p = center + n;
        let ld = (p - light).normalize();
        let dr = ld + 2.0 * (-ld).dot(n) * n;
        // The third point pretends its light is occluded: dashed and faded.
        let occluded = k == 2;
        overlay.vector(&project, p, n, len, &VectorKind::Normal.style(false));
        overlay.vector(&project, p, -ld, len, &VectorKind::Light.style(occluded));
        overlay.vector(
            &project,
            p,
            dr,
            len,
            &VectorKind::Reflection.style(occluded),
        );
        if let Some(at) = project(p) {
            overlay.marker(
                at,
                MarkerShape::Dot,
                &ArrowStyle::new(Color::WHITE).with_head(4.0),
            );
        }
    }

    // A back-facing point seen from inside a thin surface: the flipped normal, with a diamond.
    let p = Vec3::new(-1.6, 0.2, 0.5);
    let geometric = Vec3::new(-0.3, 0.2, -1.0).normalize();
    let view = (p - eye).normalize();
    let n = if geometric.dot(view) > 0.0 {
        -geometric
    } else {
        geometric
    };
    overlay.vector(&project, p, n, len, &VectorKind::FlippedNormal.style(false));
    if let Some(at) = project(p) {
        overlay.marker(
            at,
            MarkerShape::Diamond,
            &VectorKind::FlippedNormal.style(false),
        );
    }

    // A normal pointing straight at the camera: drawn as a circled cross.
    let p = Vec3::new(1.6, 1.4, 0.3);
    overlay.vector(&project, p, eye - p, len, &VectorKind::Normal.style(false));

    // The light's position.
    if let Some(at) = project(light) {
        overlay.marker(at, MarkerShape::Circle, &VectorKind::Light.style(false));
        overlay.text((at.0 + 12.0, at.1 - 4.0), "light", Color::WHITE, 1);
    }

    overlay.legend_at(Corner::TopLeft, &VectorKind::legend_entries());
    overlay.legend_at(
        Corner::BottomRight,
        &[
            ("solid: visible", Color::WHITE),
            ("dashed: occluded", Color::WHITE.with_alpha(120)),
        ],
    );
    overlay.text(
        (8.0, HEIGHT as f32 - 24.0),
        "lumen-debug overlay",
        Color::WHITE,
        2,
    );

    image::RgbImage::from_raw(WIDTH, HEIGHT, overlay.to_rgb8())
        .ok_or("buffer size mismatch")?
        .save(&out)?;
    println!("wrote {out}");
    Ok(())
}
