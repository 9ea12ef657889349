//! The rendered image: linear RGB luminance, unclamped.

use bevy_ecs::prelude::Resource;
use glam::Vec3;

/// A rendered image: one linear RGB luminance per pixel, row by row from the top.
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height` pixels, row-major, row 0 at the top.
    pub pixels: Vec<Vec3>,
}

impl Frame {
    /// A frame of the given size filled with `value`.
    pub fn filled(width: u32, height: u32, value: Vec3) -> Frame {
        Frame {
            width,
            height,
            pixels: vec![value; width as usize * height as usize],
        }
    }

    /// The pixel in column `i`, row `j`.
    ///
    /// # Panics
    /// If `(i, j)` is outside the image.
    pub fn pixel(&self, i: u32, j: u32) -> Vec3 {
        assert!(
            i < self.width && j < self.height,
            "pixel ({i}, {j}) outside the frame"
        );
        self.pixels[j as usize * self.width as usize + i as usize]
    }

    /// The 8-bit value of one channel: `round(255 · clamp(x, 0, 1))`, NaN as 0.
    #[inline]
    pub fn to_u8(x: f32) -> u8 {
        // NaN, which the contract's clamp leaves undefined, is written as 0.
        if x.is_nan() || x <= 0.0 {
            0
        } else if x >= 1.0 {
            255
        } else {
            // `f32::round` (halves away from zero) without its libm call, which baseline
            // x86-64 cannot inline: y - trunc(y) is exact for 0 < y < 255.
            let y = 255.0 * x;
            let whole = y as u8;
            whole + u8::from(y - f32::from(whole) >= 0.5)
        }
    }

    /// The frame as 8-bit RGB bytes, as the PNG output stores them (rows in parallel).
    pub fn to_rgb8(&self) -> Vec<u8> {
        use rayon::prelude::*;
        let width = (self.width as usize).max(1);
        let mut rgb = vec![0u8; 3 * self.pixels.len()];
        rgb.par_chunks_mut(3 * width)
            .zip(self.pixels.par_chunks(width))
            .for_each(|(out, row)| {
                for (o, p) in out.chunks_exact_mut(3).zip(row) {
                    o.copy_from_slice(&[Self::to_u8(p.x), Self::to_u8(p.y), Self::to_u8(p.z)]);
                }
            });
        rgb
    }

    /// The frame as 32-bit float RGB values, as the EXR output stores them.
    pub fn to_rgb32f(&self) -> Vec<f32> {
        self.pixels.iter().flat_map(|p| p.to_array()).collect()
    }
}

/// The pixels of some rows of an image (a part of it rendered alone): see
/// [`crate::RenderRows`].
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct RowFrame {
    /// Width of the image in pixels.
    pub width: u32,
    /// Height of the whole image in pixels.
    pub height: u32,
    /// The image rows held, in the order of `pixels`.
    pub rows: Vec<u32>,
    /// `width * rows.len()` pixels, row `rows[r]` of the image at `r * width`.
    pub pixels: Vec<Vec3>,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `to_u8` by `f32::round`, the formula as the contract writes it.
    fn reference(x: f32) -> u8 {
        if x.is_nan() {
            0
        } else {
            (255.0 * x.clamp(0.0, 1.0)).round() as u8
        }
    }

    #[test]
    fn to_u8_rounds_as_f32_round() {
        // Every 97th float of [0, 1], and every float within 256 ulps of each half-way point
        // k + 0.5 of 255 x (where the rounding turns), both ends and the special values.
        let one = 1.0f32.to_bits();
        let mut checked = 0;
        for bits in (0..=one).step_by(97) {
            let x = f32::from_bits(bits);
            assert_eq!(Frame::to_u8(x), reference(x), "{x:e}");
            checked += 1;
        }
        for k in 0..255 {
            let centre = ((k as f32 + 0.5) / 255.0).to_bits();
            for bits in centre - 256..=centre + 256 {
                let x = f32::from_bits(bits);
                assert_eq!(Frame::to_u8(x), reference(x), "{x:e} near {k}.5");
                checked += 1;
            }
        }
        for x in [
            -1.0,
            -0.0,
            0.0,
            1.0,
            1.5,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
        ] {
            assert_eq!(Frame::to_u8(x), reference(x), "{x}");
        }
        assert_eq!(Frame::to_u8(0.5), 128);
        assert_eq!(Frame::to_u8(1.0 / 255.0), 1);
        assert!(checked > 10_000_000, "{checked}");
    }

    #[test]
    fn to_rgb8_is_every_pixel_in_order() {
        let (width, height) = (7u32, 5u32);
        let pixels: Vec<Vec3> = (0..width * height)
            .map(|i| Vec3::new(i as f32 / 40.0, 1.0 - i as f32 / 40.0, (i % 3) as f32 - 0.5))
            .collect();
        let frame = Frame {
            width,
            height,
            pixels: pixels.clone(),
        };
        let expected: Vec<u8> = pixels
            .iter()
            .flat_map(|p| [reference(p.x), reference(p.y), reference(p.z)])
            .collect();
        assert_eq!(frame.to_rgb8(), expected);
        assert!(Frame::filled(0, 3, Vec3::ONE).to_rgb8().is_empty());
    }
}
