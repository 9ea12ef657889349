//! The overlay: a pixmap holding the caller's image, and the drawing operations.

use glam::Vec3;
use tiny_skia::{
    FillRule, IntSize, LineCap, LineJoin, Paint, Path, PathBuilder, Pixmap, PixmapPaint, Rect,
    Stroke, StrokeDash, Transform,
};

use crate::color::{ArrowStyle, Color, Corner, MarkerShape};
use crate::font::{self, ADVANCE, GLYPH_H, LINE};

/// Why an [`Overlay`] could not be made from a buffer.
#[derive(thiserror::Error, Debug, Clone, PartialEq, Eq)]
pub enum OverlayError {
    /// The width or the height is zero.
    #[error("image size {width}x{height} has a zero dimension")]
    ZeroSize {
        /// The width asked for.
        width: u32,
        /// The height asked for.
        height: u32,
    },
    /// The buffer's length is not `width * height * channels`.
    #[error("a {width}x{height} image with {channels} channels needs {expected} bytes, the buffer has {actual}")]
    BufferSize {
        /// The width asked for.
        width: u32,
        /// The height asked for.
        height: u32,
        /// Bytes per pixel (3 for RGB, 4 for RGBA).
        channels: usize,
        /// The length the buffer should have.
        expected: usize,
        /// The length it has.
        actual: usize,
    },
    /// The image is too large for the drawing backend.
    #[error("image size {width}x{height} is too large")]
    TooLarge {
        /// The width asked for.
        width: u32,
        /// The height asked for.
        height: u32,
    },
}

/// A caller's image that arrows, markers, text and a legend are drawn onto.
#[derive(Clone, Debug)]
pub struct Overlay {
    pixmap: Pixmap,
}

/// Widths, head lengths and marker sizes are clamped to this many pixels.
const MAX_PX: f64 = 4096.0;
/// Below this ratio of on-screen to full-scale length a vector counts as pointing at the camera.
const AT_CAMERA_RATIO: f32 = 0.01;
/// Scale at which the local screen scale counts as measurable, in pixels per step.
const MIN_STEP_PX: f32 = 16.0;

/// Something to paint in one layer.
enum Shape {
    Fill(Path),
    Stroke(Path, Stroke),
}

/// An axis-aligned box in image coordinates.
#[derive(Clone, Copy, Debug)]
struct Bounds {
    l: f64,
    t: f64,
    r: f64,
    b: f64,
}

impl Bounds {
    fn around(x: f64, y: f64, radius: f64) -> Bounds {
        Bounds {
            l: x - radius,
            t: y - radius,
            r: x + radius,
            b: y + radius,
        }
    }

    fn include(&mut self, x: f64, y: f64) {
        self.l = self.l.min(x);
        self.t = self.t.min(y);
        self.r = self.r.max(x);
        self.b = self.b.max(y);
    }

    fn grow(self, by: f64) -> Bounds {
        Bounds {
            l: self.l - by,
            t: self.t - by,
            r: self.r + by,
            b: self.b + by,
        }
    }

    fn contains(&self, x: f64, y: f64) -> bool {
        x >= self.l && x <= self.r && y >= self.t && y <= self.b
    }

    fn clamp(&self, x: f64, y: f64) -> (f64, f64) {
        (x.clamp(self.l, self.r), y.clamp(self.t, self.b))
    }
}

/// A finite, positive value clamped to [`MAX_PX`], or `default`.
fn sane_len(v: f32, default: f64) -> f64 {
    if v.is_finite() && v > 0.0 {
        f64::from(v).min(MAX_PX)
    } else {
        default
    }
}

fn finite2(p: (f32, f32)) -> bool {
    p.0.is_finite() && p.1.is_finite()
}

/// An antialiased opaque paint of `color`'s RGB.
fn opaque_paint(color: Color) -> Paint<'static> {
    let mut paint = Paint::default();
    paint.set_color_rgba8(color.r, color.g, color.b, 255);
    paint.anti_alias = true;
    paint
}

/// A stroke of `width`, dashed from `offset` into the dash pattern if asked.
fn make_stroke(width: f64, cap: LineCap, dashed: bool, offset: f64) -> Stroke {
    let dash = if dashed {
        let on = (3.0 * width).max(4.0);
        let off = (2.0 * width).max(3.0);
        let phase = offset.rem_euclid(on + off);
        StrokeDash::new(vec![on as f32, off as f32], phase as f32)
    } else {
        None
    };
    Stroke {
        width: width as f32,
        miter_limit: 4.0,
        line_cap: cap,
        line_join: LineJoin::Miter,
        dash,
    }
}

/// The part `[t0, t1]` of the segment `from + u*t`, `t` in `[0, len]`, that lies in `rect`.
fn clip_segment(from: (f64, f64), u: (f64, f64), len: f64, rect: Bounds) -> Option<(f64, f64)> {
    let mut t0 = 0.0f64;
    let mut t1 = len;
    for (p, q) in [
        (-u.0, from.0 - rect.l),
        (u.0, rect.r - from.0),
        (-u.1, from.1 - rect.t),
        (u.1, rect.b - from.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
            continue;
        }
        let r = q / p;
        if p < 0.0 {
            t0 = t0.max(r);
        } else {
            t1 = t1.min(r);
        }
        if t0 > t1 {
            return None;
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

/// The arrow head triangle: `tip`, and a base `hl` behind it with half-width `hw`.
fn head_path(tip: (f64, f64), u: (f64, f64), hl: f64, hw: f64) -> Option<Path> {
    let base = (tip.0 - u.0 * hl, tip.1 - u.1 * hl);
    let perp = (-u.1 * hw, u.0 * hw);
    let mut pb = PathBuilder::new();
    pb.move_to(tip.0 as f32, tip.1 as f32);
    pb.line_to((base.0 + perp.0) as f32, (base.1 + perp.1) as f32);
    pb.line_to((base.0 - perp.0) as f32, (base.1 - perp.1) as f32);
    pb.close();
    pb.finish()
}

fn line_path(a: (f64, f64), b: (f64, f64)) -> Option<Path> {
    let mut pb = PathBuilder::new();
    pb.move_to(a.0 as f32, a.1 as f32);
    pb.line_to(b.0 as f32, b.1 as f32);
    pb.finish()
}

impl Overlay {
    /// An overlay on a copy of a packed 8-bit RGB buffer (`width * height * 3` bytes, rows top first).
    pub fn from_rgb8(width: u32, height: u32, rgb: &[u8]) -> Result<Overlay, OverlayError> {
        let pixels = Self::check_len(width, height, 3, rgb.len())?;
        let mut data = Vec::new();
        data.try_reserve_exact(pixels.saturating_mul(4))
            .map_err(|_| OverlayError::TooLarge { width, height })?;
        for px in rgb.chunks_exact(3) {
            data.extend_from_slice(&[px[0], px[1], px[2], 255]);
        }
        Self::from_premultiplied(width, height, data)
    }

    /// An overlay on a copy of a packed 8-bit RGBA buffer with straight (not premultiplied) alpha.
    pub fn from_rgba8(width: u32, height: u32, rgba: &[u8]) -> Result<Overlay, OverlayError> {
        let pixels = Self::check_len(width, height, 4, rgba.len())?;
        let mut data = Vec::new();
        data.try_reserve_exact(pixels.saturating_mul(4))
            .map_err(|_| OverlayError::TooLarge { width, height })?;
        for px in rgba.chunks_exact(4) {
            let c = tiny_skia::ColorU8::from_rgba(px[0], px[1], px[2], px[3]).premultiply();
            data.extend_from_slice(&[c.red(), c.green(), c.blue(), c.alpha()]);
        }
        Self::from_premultiplied(width, height, data)
    }

    /// Checks the size and the buffer length; returns the pixel count.
    fn check_len(
        width: u32,
        height: u32,
        channels: usize,
        actual: usize,
    ) -> Result<usize, OverlayError> {
        if width == 0 || height == 0 {
            return Err(OverlayError::ZeroSize { width, height });
        }
        let too_large = OverlayError::TooLarge { width, height };
        let pixels =
            usize::try_from(u64::from(width) * u64::from(height)).map_err(|_| too_large.clone())?;
        let expected = pixels.checked_mul(channels).ok_or(too_large.clone())?;
        pixels.checked_mul(4).ok_or(too_large)?;
        if actual != expected {
            return Err(OverlayError::BufferSize {
                width,
                height,
                channels,
                expected,
                actual,
            });
        }
        Ok(pixels)
    }

    fn from_premultiplied(width: u32, height: u32, data: Vec<u8>) -> Result<Overlay, OverlayError> {
        let size =
            IntSize::from_wh(width, height).ok_or(OverlayError::ZeroSize { width, height })?;
        let pixmap =
            Pixmap::from_vec(data, size).ok_or(OverlayError::TooLarge { width, height })?;
        Ok(Overlay { pixmap })
    }

    /// The image width in pixels.
    pub fn width(&self) -> u32 {
        self.pixmap.width()
    }

    /// The image height in pixels.
    pub fn height(&self) -> u32 {
        self.pixmap.height()
    }

    /// The (un-premultiplied) colour of pixel `(x, y)`, `None` outside the image.
    pub fn pixel(&self, x: u32, y: u32) -> Option<Color> {
        let c = self.pixmap.pixel(x, y)?.demultiply();
        Some(Color::rgba(c.red(), c.green(), c.blue(), c.alpha()))
    }

    /// The underlying tiny-skia pixmap (premultiplied RGBA), for drawing anything else.
    pub fn pixmap(&self) -> &Pixmap {
        &self.pixmap
    }

    /// The underlying tiny-skia pixmap, mutably.
    pub fn pixmap_mut(&mut self) -> &mut Pixmap {
        &mut self.pixmap
    }

    /// The image as packed RGB, un-premultiplied, alpha dropped (opaque input stays exact).
    pub fn to_rgb8(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.pixmap.pixels().len() * 3);
        for p in self.pixmap.pixels() {
            let c = p.demultiply();
            out.extend_from_slice(&[c.red(), c.green(), c.blue()]);
        }
        out
    }

    /// The image as packed RGBA with straight (un-premultiplied) alpha.
    pub fn to_rgba8(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.pixmap.pixels().len() * 4);
        for p in self.pixmap.pixels() {
            let c = p.demultiply();
            out.extend_from_slice(&[c.red(), c.green(), c.blue(), c.alpha()]);
        }
        out
    }

    /// The image rectangle grown by `margin` pixels on every side.
    fn image_bounds(&self, margin: f64) -> Bounds {
        Bounds {
            l: 0.0,
            t: 0.0,
            r: f64::from(self.width()),
            b: f64::from(self.height()),
        }
        .grow(margin)
    }

    /// Paints `shapes` in `color`; with `color.a < 255` they are painted opaque on a layer
    /// covering `bounds`, then the layer is blended once, so overlapping shapes do not double up.
    /// Returns whether `bounds` meets the image.
    fn paint(&mut self, shapes: &[Shape], color: Color, bounds: Bounds) -> bool {
        let x0 = bounds.l.floor().max(0.0);
        let y0 = bounds.t.floor().max(0.0);
        let x1 = bounds.r.ceil().min(f64::from(self.width()));
        let y1 = bounds.b.ceil().min(f64::from(self.height()));
        // NaN bounds fail these comparisons too.
        if !(x0 < x1 && y0 < y1) || color.a == 0 || shapes.is_empty() {
            return false;
        }
        let paint = opaque_paint(color);
        if color.a == 255 {
            for shape in shapes {
                draw_shape(&mut self.pixmap, shape, &paint, Transform::identity());
            }
            return true;
        }
        let Some(mut layer) = Pixmap::new((x1 - x0) as u32, (y1 - y0) as u32) else {
            return false;
        };
        let ts = Transform::from_translate(-(x0 as f32), -(y0 as f32));
        for shape in shapes {
            draw_shape(&mut layer, shape, &paint, ts);
        }
        let layer_paint = PixmapPaint {
            opacity: f32::from(color.a) / 255.0,
            ..PixmapPaint::default()
        };
        self.pixmap.draw_pixmap(
            x0 as i32,
            y0 as i32,
            layer.as_ref(),
            &layer_paint,
            Transform::identity(),
            None,
        );
        true
    }

    /// An antialiased arrow in image coordinates (x right, y down, pixel (i,j) centre at (i+0.5, j+0.5)).
    ///
    /// The head is a filled triangle `style.head` long (shortened to the arrow's length)
    /// and `style.head` wide (at least twice the shaft width). Non-finite points draw nothing;
    /// arrows reaching far outside the image are clipped.
    pub fn arrow(&mut self, from: (f32, f32), to: (f32, f32), style: &ArrowStyle) {
        self.draw_arrow(from, to, style);
    }

    /// [`Overlay::arrow`], returning whether any of it can be on the image.
    fn draw_arrow(&mut self, from: (f32, f32), to: (f32, f32), style: &ArrowStyle) -> bool {
        if !finite2(from) || !finite2(to) {
            return false;
        }
        let from = (f64::from(from.0), f64::from(from.1));
        let to = (f64::from(to.0), f64::from(to.1));
        let (dx, dy) = (to.0 - from.0, to.1 - from.1);
        let len = dx.hypot(dy);
        if !(len.is_finite() && len > 1e-6) {
            return false;
        }
        let u = (dx / len, dy / len);
        let width = sane_len(style.width, 1.0);
        let head = sane_len(style.head, 0.0);
        let hl = head.min(len);
        let hw = (0.5 * hl).max(width);

        // Everything outside this rectangle is invisible; the tip is in it whenever the head shows.
        let rect = self.image_bounds(width + hl + hw + 2.0);
        let Some((t0, t1)) = clip_segment(from, u, len, rect) else {
            return false;
        };
        let at = |t: f64| rect.clamp(from.0 + u.0 * t, from.1 + u.1 * t);

        let mut shapes = Vec::with_capacity(2);
        let mut bounds: Option<Bounds> = None;
        let add = |b: &mut Option<Bounds>, x: f64, y: f64| match b {
            Some(b) => b.include(x, y),
            None => *b = Some(Bounds::around(x, y, 0.0)),
        };

        // The shaft runs halfway into the head, which covers its end there.
        let shaft_end = if hl > 0.0 { len - 0.5 * hl } else { len };
        let s1 = t1.min(shaft_end);
        if s1 > t0 {
            let (a, b) = (at(t0), at(s1));
            if let Some(path) = line_path(a, b) {
                shapes.push(Shape::Stroke(
                    path,
                    make_stroke(width, LineCap::Butt, style.dashed, t0),
                ));
                add(&mut bounds, a.0, a.1);
                add(&mut bounds, b.0, b.1);
            }
        }
        if hl > 0.0 && rect.contains(to.0, to.1) {
            if let Some(path) = head_path(to, u, hl, hw) {
                shapes.push(Shape::Fill(path));
                add(&mut bounds, to.0, to.1);
                add(&mut bounds, to.0 - u.0 * hl, to.1 - u.1 * hl);
            }
        }
        match bounds {
            Some(b) => self.paint(&shapes, style.color, b.grow(hw + 1.0)),
            None => false,
        }
    }

    /// A world-space vector drawn from `origin` along `dir`: both ends projected by `project` (world point -> image (x,y), None if behind the camera); the arrow is rescaled on screen to `length_px` pixels.
    ///
    /// The screen direction is that of `project(origin + s*dir) - project(origin)` for a step
    /// `s` small against the scene (chosen from `|origin|` and the local screen scale; a
    /// projection maps lines to lines, so the step's size does not bias the direction).
    /// A vector pointing (within about half a degree) straight at or away from the camera
    /// has no screen direction and is drawn as a circled cross at `project(origin)`.
    /// Returns whether something was drawn: `false` if `origin` does not project, `dir` is
    /// zero or not finite, `length_px` is not positive, or the drawing misses the image.
    pub fn vector(
        &mut self,
        project: &dyn Fn(Vec3) -> Option<(f32, f32)>,
        origin: Vec3,
        dir: Vec3,
        length_px: f32,
        style: &ArrowStyle,
    ) -> bool {
        let Some((p0, along)) = vector_direction(project, origin, dir, length_px) else {
            return false;
        };
        match along {
            ScreenDir::Along(d) => {
                let to = (p0.0 + d.0 * length_px, p0.1 + d.1 * length_px);
                self.draw_arrow(p0, to, style)
            }
            ScreenDir::AtCamera => {
                let r = (0.15 * f64::from(length_px))
                    .clamp(3.0, sane_len(style.head, 0.0).max(3.0))
                    .min(MAX_PX);
                let solid = ArrowStyle {
                    dashed: false,
                    ..*style
                };
                let circle = self.marker_shapes(p0, MarkerShape::Circle, &solid, r);
                let cross = self.marker_shapes(p0, MarkerShape::Cross, &solid, 0.6 * r);
                match (circle, cross) {
                    (Some((mut shapes, bounds)), Some((more, _))) => {
                        shapes.extend(more);
                        self.paint(&shapes, style.color, bounds)
                    }
                    _ => false,
                }
            }
            ScreenDir::Unknown => false,
        }
    }

    /// The screen segment `[from, to]` that [`Overlay::vector`] draws as an arrow for these
    /// arguments; `None` where it draws none (or only the circled cross of a vector pointing
    /// at the camera).
    pub fn vector_segment(
        project: &dyn Fn(Vec3) -> Option<(f32, f32)>,
        origin: Vec3,
        dir: Vec3,
        length_px: f32,
    ) -> Option<[(f32, f32); 2]> {
        match vector_direction(project, origin, dir, length_px)? {
            (p0, ScreenDir::Along(d)) => {
                Some([p0, (p0.0 + d.0 * length_px, p0.1 + d.1 * length_px)])
            }
            _ => None,
        }
    }

    /// A marker centred on `at` in image coordinates, of radius `max(head/2 + width/2, 2)` px.
    ///
    /// Circle and diamond outlines are dashed if the style is; the cross never is.
    pub fn marker(&mut self, at: (f32, f32), shape: MarkerShape, style: &ArrowStyle) {
        let width = sane_len(style.width, 1.0);
        let r = (0.5 * sane_len(style.head, 0.0) + 0.5 * width).max(2.0);
        if let Some((shapes, bounds)) = self.marker_shapes(at, shape, style, r) {
            self.paint(&shapes, style.color, bounds);
        }
    }

    /// The shapes of a marker of radius `r`, and their bounds; `None` if off the image.
    fn marker_shapes(
        &self,
        at: (f32, f32),
        shape: MarkerShape,
        style: &ArrowStyle,
        r: f64,
    ) -> Option<(Vec<Shape>, Bounds)> {
        if !finite2(at) {
            return None;
        }
        let (x, y) = (f64::from(at.0), f64::from(at.1));
        let width = sane_len(style.width, 1.0);
        let bounds = Bounds::around(x, y, r + width + 1.0);
        // Far away: nothing to draw (and no huge coordinates for the rasteriser).
        if !self.image_bounds(0.0).grow(r + width + 1.0).contains(x, y) {
            return None;
        }
        let (xf, yf, rf) = (x as f32, y as f32, r as f32);
        let shape = match shape {
            MarkerShape::Circle => Shape::Stroke(
                PathBuilder::from_circle(xf, yf, rf)?,
                make_stroke(width, LineCap::Butt, style.dashed, 0.0),
            ),
            MarkerShape::Dot => Shape::Fill(PathBuilder::from_circle(xf, yf, rf)?),
            MarkerShape::Cross => {
                let mut pb = PathBuilder::new();
                pb.move_to(xf - rf, yf - rf);
                pb.line_to(xf + rf, yf + rf);
                pb.move_to(xf - rf, yf + rf);
                pb.line_to(xf + rf, yf - rf);
                Shape::Stroke(
                    pb.finish()?,
                    make_stroke(width, LineCap::Square, false, 0.0),
                )
            }
            MarkerShape::Diamond => {
                let mut pb = PathBuilder::new();
                pb.move_to(xf, yf - rf);
                pb.line_to(xf + rf, yf);
                pb.line_to(xf, yf + rf);
                pb.line_to(xf - rf, yf);
                pb.close();
                Shape::Stroke(
                    pb.finish()?,
                    make_stroke(width, LineCap::Butt, style.dashed, 0.0),
                )
            }
        };
        Some((vec![shape], bounds))
    }

    /// Text in the built-in 5x7 font, each font pixel `scale` image pixels (0 counts as 1).
    ///
    /// `at` is the top-left corner of the text box (rounded to whole pixels); `'\n'` starts a
    /// new line; characters outside printable ASCII show as `?`. The box is [`text_size`](crate::text_size).
    pub fn text(&mut self, at: (f32, f32), text: &str, color: Color, scale: u32) {
        if !finite2(at) || color.a == 0 {
            return;
        }
        let s = i64::from(scale.max(1));
        let (w, h) = (i64::from(self.width()), i64::from(self.height()));
        let x0 = at.0.round() as i64;
        let y0 = at.1.round() as i64;
        let mut paint = Paint::default();
        paint.set_color_rgba8(color.r, color.g, color.b, color.a);
        paint.anti_alias = false;
        for (line_no, line) in text.split('\n').enumerate() {
            let ly = y0.saturating_add((line_no as i64).saturating_mul(LINE * s));
            if ly >= h {
                break;
            }
            if ly.saturating_add(GLYPH_H * s) <= 0 {
                continue;
            }
            for (col, c) in line.chars().enumerate() {
                let gx = x0.saturating_add((col as i64).saturating_mul(ADVANCE * s));
                if gx >= w {
                    break;
                }
                if gx.saturating_add(ADVANCE * s) <= 0 {
                    continue;
                }
                for (row, bits) in font::glyph(c).iter().enumerate() {
                    let py = ly + row as i64 * s;
                    if py >= h || py + s <= 0 {
                        continue;
                    }
                    for bit in 0..5i64 {
                        if bits & (0b10000 >> bit) == 0 {
                            continue;
                        }
                        let px = gx + bit * s;
                        if px >= w || px + s <= 0 {
                            continue;
                        }
                        // Clip to the image so the rectangle's coordinates stay small.
                        let (l, t) = (px.max(0), py.max(0));
                        let (r, b) = ((px + s).min(w), (py + s).min(h));
                        if let Some(rect) = Rect::from_ltrb(l as f32, t as f32, r as f32, b as f32)
                        {
                            self.pixmap
                                .fill_rect(rect, &paint, Transform::identity(), None);
                        }
                    }
                }
            }
        }
    }

    /// A legend box in the top-left corner: a colour swatch and a label per entry.
    pub fn legend(&mut self, entries: &[(&str, Color)]) {
        self.legend_at(Corner::TopLeft, entries);
    }

    /// A legend box in `corner`: a dark translucent box, a colour swatch and a white label per entry.
    ///
    /// The text scale is 1, or 2 on images at least 600 pixels in both directions.
    pub fn legend_at(&mut self, corner: Corner, entries: &[(&str, Color)]) {
        if entries.is_empty() {
            return;
        }
        let scale: u32 = if self.width().min(self.height()) >= 600 {
            2
        } else {
            1
        };
        let s = i64::from(scale);
        let (pad, swatch, gap, row_gap, margin) = (4 * s, GLYPH_H * s, 4 * s, 3 * s, 4 * s);
        let label_w = entries
            .iter()
            .map(|(label, _)| i64::from(font::text_size(label, scale).0))
            .max()
            .unwrap_or(0);
        let n = entries.len() as i64;
        let box_w = pad + swatch + gap + label_w + pad;
        let box_h = (2 * pad + n * swatch + (n - 1) * row_gap).min(i64::from(u32::MAX));
        let (w, h) = (i64::from(self.width()), i64::from(self.height()));
        let x = match corner {
            Corner::TopLeft | Corner::BottomLeft => margin,
            Corner::TopRight | Corner::BottomRight => w - margin - box_w,
        };
        let y = match corner {
            Corner::TopLeft | Corner::TopRight => margin,
            Corner::BottomLeft | Corner::BottomRight => h - margin - box_h,
        };
        self.fill_int_rect(x, y, box_w, box_h, Color::rgba(0, 0, 0, 170));
        for (i, (label, color)) in entries.iter().enumerate() {
            let ry = y + pad + i as i64 * (swatch + row_gap);
            if ry >= h {
                break;
            }
            self.fill_int_rect(x + pad, ry, swatch, swatch, *color);
            let tx = (x + pad + swatch + gap) as f32;
            self.text((tx, ry as f32), label, Color::WHITE, scale);
        }
    }

    /// Fills whole pixels `[x, x+w) x [y, y+h)` (clipped to the image) with `color`, blended.
    fn fill_int_rect(&mut self, x: i64, y: i64, w: i64, h: i64, color: Color) {
        let l = x.max(0);
        let t = y.max(0);
        let r = x.saturating_add(w).min(i64::from(self.width()));
        let b = y.saturating_add(h).min(i64::from(self.height()));
        if l >= r || t >= b || color.a == 0 {
            return;
        }
        let mut paint = Paint::default();
        paint.set_color_rgba8(color.r, color.g, color.b, color.a);
        paint.anti_alias = false;
        if let Some(rect) = Rect::from_ltrb(l as f32, t as f32, r as f32, b as f32) {
            self.pixmap
                .fill_rect(rect, &paint, Transform::identity(), None);
        }
    }
}

fn draw_shape(pixmap: &mut Pixmap, shape: &Shape, paint: &Paint, ts: Transform) {
    match shape {
        Shape::Fill(path) => pixmap.fill_path(path, paint, FillRule::Winding, ts, None),
        Shape::Stroke(path, stroke) => pixmap.stroke_path(path, paint, stroke, ts, None),
    }
}

/// Where a world vector points on screen.
enum ScreenDir {
    /// A unit screen direction.
    Along((f32, f32)),
    /// Straight at (or away from) the camera: no screen direction.
    AtCamera,
    /// Nothing near the origin projects.
    Unknown,
}

/// Where `origin` projects and the screen direction of `dir` there, for a drawable vector.
fn vector_direction(
    project: &dyn Fn(Vec3) -> Option<(f32, f32)>,
    origin: Vec3,
    dir: Vec3,
    length_px: f32,
) -> Option<((f32, f32), ScreenDir)> {
    if !(origin.is_finite() && dir.is_finite() && length_px.is_finite() && length_px > 0.0) {
        return None;
    }
    let dir = dir.normalize_or_zero();
    if dir == Vec3::ZERO {
        return None;
    }
    let p0 = project(origin).filter(|&p| finite2(p))?;
    Some((p0, screen_direction(project, origin, dir, p0)))
}

/// The unit screen direction of `dir` at `origin` (projected to `p0`).
///
/// The step starts at a thousandth of `max(|origin|, 1)` and grows until the projection's
/// local scale (the longest screen image of a step along a world axis) is measurable,
/// or shrinks while nothing projects.
fn screen_direction(
    project: &dyn Fn(Vec3) -> Option<(f32, f32)>,
    origin: Vec3,
    dir: Vec3,
    p0: (f32, f32),
) -> ScreenDir {
    let delta = |p: Vec3| -> Option<(f32, f32)> {
        let q = project(p).filter(|&q| finite2(q))?;
        let d = (q.0 - p0.0, q.1 - p0.1);
        finite2(d).then_some(d)
    };
    let norm = |d: (f32, f32)| d.0.hypot(d.1);
    let base = origin.abs().max_element().max(1.0);
    let mut step = base * 1e-3;
    let mut best: Option<(f32, f32)> = None; // (step, scale)
    for _ in 0..12 {
        let scale = [Vec3::X, Vec3::Y, Vec3::Z]
            .iter()
            .filter_map(|&e| delta(origin + e * step).or_else(|| delta(origin - e * step)))
            .map(norm)
            .fold(None, |m: Option<f32>, v| Some(m.map_or(v, |m| m.max(v))));
        match scale {
            None => {
                if best.is_some() {
                    break;
                }
                step *= 0.1;
            }
            Some(scale) => {
                if scale.is_finite() {
                    best = Some((step, scale));
                }
                if scale >= MIN_STEP_PX || step >= base * 10.0 {
                    break;
                }
                step *= 10.0;
            }
        }
        if !step.is_finite() || step == 0.0 {
            break;
        }
    }
    let Some((step, scale)) = best else {
        return ScreenDir::Unknown;
    };
    let d = delta(origin + dir * step).or_else(|| delta(origin - dir * step).map(|d| (-d.0, -d.1)));
    let Some(d) = d else {
        return ScreenDir::Unknown;
    };
    let len = norm(d);
    if len <= 0.0 || len < AT_CAMERA_RATIO * scale {
        return ScreenDir::AtCamera;
    }
    ScreenDir::Along((d.0 / len, d.1 / len))
}
