//! A frame's pixels as the flat `f32` buffer numpy takes over, without copying them.

use glam::Vec3;
use lumen_render::Frame;

/// An image as numpy will hold it: `height × width × 3` floats, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Flat {
    /// Rows.
    pub height: usize,
    /// Columns.
    pub width: usize,
    /// `height · width · 3` values, RGB per pixel, row-major.
    pub values: Vec<f32>,
}

/// The frame's own allocation reinterpreted as floats: `Vec3` is three `f32`s with the
/// alignment of one (bytemuck checks both), so this moves the buffer and copies nothing.
pub fn flatten(frame: Frame) -> Flat {
    let (width, height) = (frame.width as usize, frame.height as usize);
    let values = match bytemuck::allocation::try_cast_vec::<Vec3, f32>(frame.pixels) {
        Ok(values) => values,
        // Unreachable for glam's `Vec3` (size 12, align 4); a copy keeps it correct anyway.
        Err((_, pixels)) => pixels.iter().flat_map(|p| p.to_array()).collect(),
    };
    Flat {
        height,
        width,
        values,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_buffer_is_moved_not_copied() {
        let pixels: Vec<Vec3> = (0..6)
            .map(|i| Vec3::new(i as f32, i as f32 + 0.25, -(i as f32)))
            .collect();
        let address = pixels.as_ptr() as usize;
        let frame = Frame {
            width: 3,
            height: 2,
            pixels,
        };
        let expected = frame.to_rgb32f();
        let flat = flatten(frame);
        assert_eq!(flat.values.as_ptr() as usize, address);
        assert_eq!(flat.values, expected);
        assert_eq!((flat.height, flat.width), (2, 3));
    }
}
