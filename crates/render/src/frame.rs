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
    pub fn to_u8(x: f32) -> u8 {
        // NaN, which the contract's clamp leaves undefined, is written as 0.
        if x.is_nan() || x <= 0.0 {
            0
        } else if x >= 1.0 {
            255
        } else {
            (255.0 * x).round() as u8
        }
    }

    /// The frame as 8-bit RGB bytes, as the PNG output stores them.
    pub fn to_rgb8(&self) -> Vec<u8> {
        self.pixels
            .iter()
            .flat_map(|p| [Self::to_u8(p.x), Self::to_u8(p.y), Self::to_u8(p.z)])
            .collect()
    }

    /// The frame as 32-bit float RGB values, as the EXR output stores them.
    pub fn to_rgb32f(&self) -> Vec<f32> {
        self.pixels.iter().flat_map(|p| p.to_array()).collect()
    }
}
