//! A fuzzed scene rendered end to end at a few pixels: parse, spawn, run the schedule.
//! Nothing may panic, and a valid scene renders an image without NaN.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lumen_render::{Frame, RenderError};
use lumen_scene::Camera;

mod common;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(desc) = common::parse(text) else {
        return;
    };
    let mut world = desc.to_world();
    {
        let mut camera = world.resource_mut::<Camera>();
        camera.width = camera.width.clamp(1, 4);
        camera.height = camera.height.clamp(1, 3);
    }
    lumen_render::run(&mut world);
    if world.get_resource::<RenderError>().is_some() {
        return;
    }
    let frame = world.resource::<Frame>();
    assert_eq!(frame.pixels.len(), (frame.width * frame.height) as usize);
    for (i, p) in frame.pixels.iter().enumerate() {
        assert!(!p.is_nan(), "pixel {i} is {p} in a valid scene");
    }
});
