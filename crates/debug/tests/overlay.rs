//! Pixel-level checks of the overlay drawing.

use glam::Vec3;
use lumen_debug::{
    text_size, ArrowStyle, Color, Corner, MarkerShape, Overlay, OverlayError, VectorKind,
};
use std::f32::consts::FRAC_1_SQRT_2;

const W: u32 = 64;
const H: u32 = 64;
const KNOWN: Color = Color::rgb(200, 60, 10);

fn black(w: u32, h: u32) -> Overlay {
    Overlay::from_rgb8(w, h, &vec![0; (w * h * 3) as usize]).expect("valid buffer")
}

fn px(o: &Overlay, x: u32, y: u32) -> Color {
    o.pixel(x, y).expect("pixel inside the image")
}

fn is_black(c: Color) -> bool {
    c.r == 0 && c.g == 0 && c.b == 0
}

fn near(c: Color, want: Color, tol: u8) -> bool {
    c.r.abs_diff(want.r) <= tol && c.g.abs_diff(want.g) <= tol && c.b.abs_diff(want.b) <= tol
}

/// Pixels that are not black.
fn lit(o: &Overlay) -> Vec<(u32, u32)> {
    let mut v = Vec::new();
    for y in 0..o.height() {
        for x in 0..o.width() {
            if !is_black(px(o, x, y)) {
                v.push((x, y));
            }
        }
    }
    v
}

fn horizontal(style: &ArrowStyle) -> Overlay {
    let mut o = black(W, H);
    o.arrow((10.0, 32.0), (50.0, 32.0), style);
    o
}

#[test]
fn arrow_colours_its_line_and_nothing_far_away() {
    let o = horizontal(&ArrowStyle::new(KNOWN));
    for x in [12, 20, 30, 40] {
        assert!(
            near(px(&o, x, 32), KNOWN, 2),
            "({x},32) = {:?}",
            px(&o, x, 32)
        );
        assert!(
            near(px(&o, x, 31), KNOWN, 2),
            "({x},31) = {:?}",
            px(&o, x, 31)
        );
    }
    for (x, y) in [(30, 10), (5, 32), (58, 32), (30, 40), (30, 60), (0, 0)] {
        assert_eq!(px(&o, x, y), Color::BLACK, "({x},{y})");
    }
    // Nothing lit left of the tail or right of the tip (beyond antialiasing).
    assert!(lit(&o)
        .iter()
        .all(|&(x, y)| (9..=51).contains(&x) && (27..=37).contains(&y)));
}

#[test]
fn arrow_head_is_at_the_tip_not_the_tail() {
    let o = horizontal(&ArrowStyle::new(KNOWN));
    // The 8 px head, 8 px wide, spans x 42..50; rows 30 and 33 (1 to 2 px off the 2 px shaft)
    // are inside it near its base.
    for y in [30, 33] {
        assert!(
            near(px(&o, 44, y), KNOWN, 2),
            "head at (44,{y}) = {:?}",
            px(&o, 44, y)
        );
        assert!(
            is_black(px(&o, 12, y)),
            "tail at (12,{y}) = {:?}",
            px(&o, 12, y)
        );
        assert!(
            is_black(px(&o, 30, y)),
            "shaft at (30,{y}) = {:?}",
            px(&o, 30, y)
        );
    }
    // The tip pixel itself is (partly) coloured, past it nothing is.
    assert!(!is_black(px(&o, 49, 32)));
    assert!(is_black(px(&o, 52, 32)));
}

#[test]
fn arrow_without_head_is_a_plain_line() {
    let o = horizontal(&ArrowStyle {
        head: 0.0,
        ..ArrowStyle::new(KNOWN)
    });
    assert!(near(px(&o, 48, 32), KNOWN, 2));
    assert!(is_black(px(&o, 46, 29)));
}

#[test]
fn dashed_arrow_has_gaps() {
    let o = horizontal(&ArrowStyle {
        dashed: true,
        ..ArrowStyle::new(KNOWN)
    });
    let row: Vec<Color> = (10..42).map(|x| px(&o, x, 32)).collect();
    let coloured = row.iter().filter(|&&c| near(c, KNOWN, 2)).count();
    let empty = row.iter().filter(|&&c| is_black(c)).count();
    assert!(coloured >= 8, "coloured {coloured}: {row:?}");
    assert!(empty >= 4, "empty {empty}: {row:?}");
    // The head stays solid.
    assert!(near(px(&o, 46, 32), KNOWN, 2));
}

#[test]
fn faded_arrow_blends_once() {
    let mut style = VectorKind::Light.style(true);
    style.dashed = false;
    let o = horizontal(&style);
    let c = VectorKind::Light.color();
    let a = f32::from(style.color.a) / 255.0;
    let want = Color::rgb(
        (f32::from(c.r) * a).round() as u8,
        (f32::from(c.g) * a).round() as u8,
        (f32::from(c.b) * a).round() as u8,
    );
    // Shaft, and the shaft's end inside the head: same colour, no double blending.
    for x in [20, 44, 46] {
        assert!(
            near(px(&o, x, 32), want, 3),
            "({x},32) = {:?}, want {want:?}",
            px(&o, x, 32)
        );
    }
}

#[test]
fn diagonal_and_reversed_arrows() {
    let mut o = black(W, H);
    o.arrow((50.0, 50.0), (10.0, 10.0), &ArrowStyle::new(KNOWN));
    assert!(near(px(&o, 30, 30), KNOWN, 2));
    assert!(near(px(&o, 40, 40), KNOWN, 2));
    assert!(is_black(px(&o, 30, 50)));
    assert!(is_black(px(&o, 50, 10)));
}

fn ortho(p: Vec3) -> Option<(f32, f32)> {
    Some((p.x * 10.0 + 32.0, 32.0 - p.y * 10.0))
}

/// The pixel at distance `t` from `(x, y)` along unit `(dx, dy)`.
fn along(x: f32, y: f32, d: (f32, f32), t: f32) -> (u32, u32) {
    ((x + d.0 * t) as u32, (y + d.1 * t) as u32)
}

#[test]
fn vector_follows_the_projection_with_the_requested_length() {
    let len = 20.0;
    // World +x is screen +x, world +y is screen -y; origin (0,0,0) projects to (32,32).
    let cases = [
        (Vec3::X, (1.0, 0.0)),
        (Vec3::Y * 0.01, (0.0, -1.0)),
        (Vec3::new(-3.0, 0.0, 0.0), (-1.0, 0.0)),
        (Vec3::new(1.0, -1.0, 0.0), (FRAC_1_SQRT_2, FRAC_1_SQRT_2)),
        // A z component is foreshortened away by the projection.
        (Vec3::new(0.0, 1.0, 5.0), (0.0, -1.0)),
    ];
    for (dir, d) in cases {
        let mut o = black(W, H);
        assert!(
            o.vector(&ortho, Vec3::ZERO, dir, len, &ArrowStyle::new(KNOWN)),
            "{dir}"
        );
        let (x, y) = along(32.0, 32.0, d, 0.8 * len);
        assert!(!is_black(px(&o, x, y)), "{dir}: ({x},{y}) at 0.8 length");
        let (x, y) = along(32.0, 32.0, d, 0.4 * len);
        assert!(
            near(px(&o, x, y), KNOWN, 40),
            "{dir}: ({x},{y}) at 0.4 length"
        );
        let (x, y) = along(32.0, 32.0, d, 1.3 * len);
        assert!(is_black(px(&o, x, y)), "{dir}: ({x},{y}) at 1.3 length");
        let (x, y) = along(32.0, 32.0, d, -0.5 * len);
        assert!(is_black(px(&o, x, y)), "{dir}: ({x},{y}) behind the origin");
    }
}

#[test]
fn vector_from_an_offset_origin() {
    let mut o = black(W, H);
    // (1, 1, 0) projects to (42, 22).
    let origin = Vec3::new(1.0, 1.0, 0.0);
    assert!(o.vector(&ortho, origin, -Vec3::Y, 16.0, &ArrowStyle::new(KNOWN)));
    assert!(near(px(&o, 42, 28), KNOWN, 2));
    assert!(!is_black(px(&o, 42, 34)));
    assert!(is_black(px(&o, 42, 43)));
    assert!(is_black(px(&o, 42, 15)));
}

#[test]
fn vector_with_perspective_projection() {
    // A pinhole at the origin looking down -z, focal length 50 px, 64x64 image.
    let persp =
        |p: Vec3| (p.z < -1e-3).then(|| (32.0 + 50.0 * p.x / -p.z, 32.0 - 50.0 * p.y / -p.z));
    let mut o = black(W, H);
    let origin = Vec3::new(0.0, 0.0, -5.0);
    assert!(o.vector(
        &persp,
        origin,
        Vec3::new(1.0, 0.0, 1.0),
        20.0,
        &ArrowStyle::new(KNOWN)
    ));
    assert!(near(px(&o, 40, 32), KNOWN, 2));
    assert!(is_black(px(&o, 58, 32)));
    assert!(is_black(px(&o, 24, 32)));

    // Behind the camera: nothing drawn.
    let mut o = black(W, H);
    assert!(!o.vector(
        &persp,
        Vec3::new(0.0, 0.0, 5.0),
        Vec3::X,
        20.0,
        &ArrowStyle::new(KNOWN)
    ));
    assert!(lit(&o).is_empty());

    // Along the line of sight, off the optical axis: a marker at the point, no arrow.
    let mut o = black(W, H);
    let origin = Vec3::new(1.0, 0.5, -5.0);
    let (cx, cy) = persp(origin).expect("in front");
    assert!(o.vector(&persp, origin, origin, 20.0, &ArrowStyle::new(KNOWN)));
    let pts = lit(&o);
    assert!(!pts.is_empty());
    assert!(pts
        .iter()
        .all(|&(x, y)| (x as f32 + 0.5 - cx).abs() < 12.0 && (y as f32 + 0.5 - cy).abs() < 12.0));
}

#[test]
fn vector_at_the_camera_draws_a_marker() {
    let mut o = black(W, H);
    assert!(o.vector(&ortho, Vec3::ZERO, Vec3::Z, 20.0, &ArrowStyle::new(KNOWN)));
    let pts = lit(&o);
    assert!(!pts.is_empty());
    // Small, centred on (32, 32).
    assert!(pts
        .iter()
        .all(|&(x, y)| (20..44).contains(&x) && (20..44).contains(&y)));
    // A circled cross: the centre is coloured.
    assert!(!is_black(px(&o, 32, 32)));
}

#[test]
fn vector_rejects_bad_input_without_panicking() {
    let style = ArrowStyle::new(KNOWN);
    let mut o = black(W, H);
    assert!(!o.vector(&ortho, Vec3::ZERO, Vec3::ZERO, 20.0, &style));
    assert!(!o.vector(&ortho, Vec3::NAN, Vec3::X, 20.0, &style));
    assert!(!o.vector(
        &ortho,
        Vec3::ZERO,
        Vec3::new(f32::NAN, 0.0, 0.0),
        20.0,
        &style
    ));
    assert!(!o.vector(&ortho, Vec3::ZERO, Vec3::X, f32::NAN, &style));
    assert!(!o.vector(&ortho, Vec3::ZERO, Vec3::X, -3.0, &style));
    assert!(!o.vector(&|_| None, Vec3::ZERO, Vec3::X, 20.0, &style));
    assert!(!o.vector(
        &|_| Some((f32::NAN, 1.0)),
        Vec3::ZERO,
        Vec3::X,
        20.0,
        &style
    ));
    // Only the origin projects: no direction to draw.
    let only_origin = |p: Vec3| (p == Vec3::ZERO).then_some((32.0, 32.0));
    assert!(!o.vector(&only_origin, Vec3::ZERO, Vec3::X, 20.0, &style));
    // Far off screen.
    assert!(!o.vector(&ortho, Vec3::new(1e6, 0.0, 0.0), Vec3::X, 20.0, &style));
    assert!(lit(&o).is_empty());
}

#[test]
fn bad_coordinates_do_not_panic() {
    let mut o = black(W, H);
    let style = ArrowStyle::new(KNOWN);
    let weird = [
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        1e30,
        -1e30,
        1e9,
        f32::MAX,
    ];
    for &a in &weird {
        for &b in &weird {
            o.arrow((a, 32.0), (b, 32.0), &style);
            o.arrow((10.0, a), (50.0, b), &style);
            o.marker((a, b), MarkerShape::Circle, &style);
            o.text((a, b), "Hi", KNOWN, 2);
        }
    }
    for bad in [f32::NAN, -1.0, 0.0, f32::INFINITY, 1e9] {
        let s = ArrowStyle {
            width: bad,
            head: bad,
            ..style
        };
        o.arrow((10.0, 5.0), (50.0, 5.0), &s);
        o.marker((5.0, 5.0), MarkerShape::Diamond, &s);
    }
    o.arrow((20.0, 20.0), (20.0, 20.0), &style); // zero length
    o.text((0.0, 0.0), "x", KNOWN, u32::MAX);
}

#[test]
fn far_arrow_crossing_the_image_is_clipped_and_drawn() {
    let mut o = black(W, H);
    o.arrow((-1e7, 32.0), (1e7, 32.0), &ArrowStyle::new(KNOWN));
    assert!(near(px(&o, 0, 32), KNOWN, 2));
    assert!(near(px(&o, 63, 32), KNOWN, 2));
    assert!(is_black(px(&o, 32, 20)));

    let mut o = black(W, H);
    o.arrow(
        (-1e6, 32.0),
        (1e6, 32.0),
        &ArrowStyle {
            dashed: true,
            ..ArrowStyle::new(KNOWN)
        },
    );
    let row: Vec<Color> = (0..W).map(|x| px(&o, x, 32)).collect();
    assert!(row.iter().any(|&c| near(c, KNOWN, 2)));
    assert!(row.iter().any(|&c| is_black(c)));

    // An arrow entirely outside leaves the image alone.
    let mut o = black(W, H);
    o.arrow((-500.0, -10.0), (500.0, -10.0), &ArrowStyle::new(KNOWN));
    assert!(lit(&o).is_empty());
}

#[test]
fn markers_are_centred() {
    for shape in [
        MarkerShape::Circle,
        MarkerShape::Cross,
        MarkerShape::Diamond,
        MarkerShape::Dot,
    ] {
        let mut o = black(W, H);
        o.marker((32.0, 32.0), shape, &ArrowStyle::new(KNOWN));
        let pts = lit(&o);
        assert!(!pts.is_empty(), "{shape:?}");
        assert!(
            pts.iter()
                .all(|&(x, y)| (24..40).contains(&x) && (24..40).contains(&y)),
            "{shape:?}"
        );
        let centre = !is_black(px(&o, 32, 32)) || !is_black(px(&o, 31, 31));
        let filled_centre = matches!(shape, MarkerShape::Cross | MarkerShape::Dot);
        assert_eq!(centre, filled_centre, "{shape:?}");
    }
}

/// Whether some pixel in `[x0,x1) x [y0,y1)` is exactly `c`.
fn has(o: &Overlay, c: Color, x0: u32, x1: u32, y0: u32, y1: u32) -> bool {
    (y0..y1).any(|y| (x0..x1).any(|x| px(o, x, y) == c))
}

#[test]
fn legend_swatches_are_in_the_chosen_corner() {
    let a = Color::rgb(0, 200, 255);
    let b = Color::rgb(255, 220, 0);
    let entries = [("n normal", a), ("ld light", b)];
    let (w, h) = (160, 120);
    let quadrants = |o: &Overlay, c: Color| {
        [
            has(o, c, 0, w / 2, 0, h / 2),
            has(o, c, w / 2, w, 0, h / 2),
            has(o, c, 0, w / 2, h / 2, h),
            has(o, c, w / 2, w, h / 2, h),
        ]
    };
    for (corner, q) in [
        (Corner::TopLeft, 0),
        (Corner::TopRight, 1),
        (Corner::BottomLeft, 2),
        (Corner::BottomRight, 3),
    ] {
        let mut o = black(w, h);
        o.legend_at(corner, &entries);
        for c in [a, b, Color::WHITE] {
            let found = quadrants(&o, c);
            let want: Vec<bool> = (0..4).map(|i| i == q).collect();
            assert_eq!(found.to_vec(), want, "{corner:?} {c:?}");
        }
    }
    // `legend` is the top-left one.
    let mut o = black(w, h);
    o.legend(&entries);
    assert_eq!(quadrants(&o, a), [true, false, false, false]);

    // Every vector kind's swatch shows.
    let mut o = black(w, h);
    o.legend(&VectorKind::legend_entries());
    for k in VectorKind::ALL {
        assert!(has(&o, k.color(), 0, w, 0, h), "{k:?}");
    }

    // Empty legend: nothing; tiny image: no panic.
    let mut o = black(w, h);
    o.legend(&[]);
    assert!(lit(&o).is_empty());
    let mut o = black(3, 2);
    o.legend_at(Corner::BottomRight, &entries);
}

#[test]
fn text_stays_in_its_box() {
    for scale in [1u32, 2, 3] {
        let mut o = black(W, H);
        let text = "Hi ld/dr 42";
        let (tw, th) = text_size(text, scale);
        o.text((3.0, 7.0), &text[..4], KNOWN, scale); // "Hi l" fits in 64 px at scale 2
        let (tw4, _) = text_size(&text[..4], scale);
        assert!(tw4 < tw);
        let pts = lit(&o);
        assert!(!pts.is_empty(), "scale {scale}");
        for &(x, y) in &pts {
            assert!(
                (3..3 + tw4).contains(&x) && (7..7 + th).contains(&y),
                "scale {scale}: ({x},{y}) outside the box"
            );
            assert_eq!(px(&o, x, y), KNOWN, "crisp text pixels");
        }
    }
}

#[test]
fn text_glyphs_have_the_expected_shape() {
    let mut o = black(16, 16);
    o.text((1.0, 1.0), "L", Color::WHITE, 1);
    // "L": a left column of 7 pixels and a bottom row of 5.
    let mut want = Vec::new();
    for y in 1..8 {
        want.push((1, y));
    }
    for x in 2..6 {
        want.push((x, 7));
    }
    want.sort_by_key(|&(x, y)| (y, x));
    assert_eq!(lit(&o), want);

    // Two lines.
    let mut o = black(16, 20);
    o.text((0.0, 0.0), "i\ni", Color::WHITE, 1);
    assert!(lit(&o).iter().any(|&(_, y)| y >= 8));
    assert!(lit(&o).iter().all(|&(_, y)| y < 15));
}

#[test]
fn construction_errors() {
    assert!(matches!(
        Overlay::from_rgb8(4, 4, &[0; 47]),
        Err(OverlayError::BufferSize {
            expected: 48,
            actual: 47,
            ..
        })
    ));
    assert!(matches!(
        Overlay::from_rgb8(4, 4, &[0; 64]),
        Err(OverlayError::BufferSize { .. })
    ));
    assert!(matches!(
        Overlay::from_rgba8(4, 4, &[0; 48]),
        Err(OverlayError::BufferSize { .. })
    ));
    assert!(matches!(
        Overlay::from_rgb8(0, 4, &[]),
        Err(OverlayError::ZeroSize { .. })
    ));
    assert!(matches!(
        Overlay::from_rgba8(4, 0, &[]),
        Err(OverlayError::ZeroSize { .. })
    ));
    assert!(matches!(
        Overlay::from_rgb8(u32::MAX, u32::MAX, &[]),
        Err(OverlayError::TooLarge { .. } | OverlayError::BufferSize { .. })
    ));
    let err = Overlay::from_rgb8(4, 4, &[0; 47]).unwrap_err().to_string();
    assert!(err.contains("48") && err.contains("47"), "{err}");
}

#[test]
fn buffers_round_trip() {
    let rgb: Vec<u8> = (0..4 * 3 * 3).map(|i| (i * 7) as u8).collect();
    let o = Overlay::from_rgb8(4, 3, &rgb).expect("valid");
    assert_eq!((o.width(), o.height()), (4, 3));
    assert_eq!(o.to_rgb8(), rgb);
    assert!(o.to_rgba8().chunks(4).all(|p| p[3] == 255));

    let rgba = [
        10, 20, 30, 255, 200, 100, 50, 0, 255, 255, 255, 128, 0, 0, 0, 255,
    ];
    let o = Overlay::from_rgba8(2, 2, &rgba).expect("valid");
    let back = o.to_rgba8();
    assert_eq!(&back[..4], &rgba[..4]);
    assert_eq!(back[7], 0);
    assert_eq!(&back[8..12], &[255, 255, 255, 128]);
    assert_eq!(&back[12..], &rgba[12..]);
}

#[test]
fn drawing_over_an_image_keeps_the_rest() {
    let (w, h) = (32u32, 32u32);
    let rgb: Vec<u8> = (0..w * h * 3).map(|i| (i % 251) as u8).collect();
    let mut o = Overlay::from_rgb8(w, h, &rgb).expect("valid");
    o.arrow((2.0, 4.0), (30.0, 4.0), &ArrowStyle::new(KNOWN));
    let out = o.to_rgb8();
    // Rows far from the arrow are untouched.
    let row = (w * 3) as usize;
    assert_eq!(&out[20 * row..], &rgb[20 * row..]);
    assert_ne!(&out[..10 * row], &rgb[..10 * row]);
}

#[test]
fn vector_kinds_are_distinct() {
    let colours: Vec<Color> = VectorKind::ALL.iter().map(|k| k.color()).collect();
    for i in 0..4 {
        for j in 0..i {
            assert_ne!(colours[i], colours[j]);
        }
    }
    for k in VectorKind::ALL {
        let visible = k.style(false);
        let occluded = k.style(true);
        assert!(!visible.dashed && occluded.dashed);
        assert_eq!(visible.color.a, 255);
        assert!(occluded.color.a < 255);
        assert!(!k.label().is_empty() && k.label().is_ascii());
    }
}
