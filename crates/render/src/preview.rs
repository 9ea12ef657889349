//! A coarse first image of a new state, for live views: one camera ray per block of
//! [`BLOCK`]x[`BLOCK`] pixels, through the block's centre pixel (so that pixel has the value
//! the full image gives it), its value filling the block. About `1 / BLOCK²` of the work.

use std::sync::Arc;

use bevy_ecs::prelude::Resource;

use crate::pass::{run_pass, RenderOptions};
use crate::single::{trace_observed, SceneView};
use crate::Frame;

/// Side of the pixel blocks of a coarse image.
pub const BLOCK: u32 = 4;

/// Where the render system hands a coarse image of the state it is about to render in full;
/// while this resource is in the world, every full f32 render is preceded by one.
#[derive(Resource, Clone)]
pub struct PreviewSink(pub Arc<dyn Fn(Frame) + Send + Sync>);

/// The pixel a block of the coarse image is traced through: its centre, within the image.
pub fn block_centre(block: u32, size: u32) -> u32 {
    (block * BLOCK + BLOCK / 2).min(size.saturating_sub(1))
}

/// The coarse image of `view`, at full size.
pub fn coarse_frame(view: &SceneView<'_>, options: &RenderOptions) -> Frame {
    let cam = &view.camera.camera;
    let (width, height) = (cam.width(), cam.height());
    let (bw, bh) = (width.div_ceil(BLOCK), height.div_ceil(BLOCK));
    let (blocks, _) = run_pass(bw, bh, options, None, |bi, bj, stats| {
        let ray = cam.pixel_ray(block_centre(bi, width), block_centre(bj, height));
        trace_observed(view, &ray, stats, |_| {}).value
    });
    let pixels = (0..height)
        .flat_map(|j| (0..width).map(move |i| (j / BLOCK, i / BLOCK)))
        .map(|(by, bx)| blocks[(by * bw + bx) as usize])
        .collect();
    Frame {
        width,
        height,
        pixels,
    }
}
