//! A render of some rows (`RenderRows`, what `--shard` renders) gives those rows of the whole
//! frame bit for bit.

use crate::util::scene;

/// Renders rows alone through the library (no files, no shards) and compares them with the
/// rows of the whole frame, for every sampling mode and both precisions.
#[test]
fn render_rows_gives_the_rows_of_the_whole_frame() {
    use lumen_render::sampling::Sampling;
    use lumen_render::{Frame, Precision, RenderRows, RenderSettings, RowFrame};
    let desc = lumen_scene::load(&scene("showcase.ron")).unwrap();
    for sampling in [
        Sampling::Center,
        Sampling::Stratified(4),
        Sampling::Adaptive {
            max_spp: 9,
            threshold: 0.02,
        },
    ] {
        for precision in [Precision::F32, Precision::F64] {
            let world = || {
                let mut world = desc.to_world();
                let mut camera = *world.resource::<lumen_scene::Camera>();
                (camera.width, camera.height) = (37, 29);
                world.insert_resource(camera);
                let mut settings = RenderSettings::default();
                settings.options.sampling = sampling;
                settings.options.precision = precision;
                world.insert_resource(settings);
                world
            };
            let mut whole = world();
            lumen_render::run(&mut whole);
            let frame = whole.resource::<Frame>().clone();
            for rows in [
                vec![0, 1, 2],
                vec![28],
                vec![5, 9, 10, 11, 27],
                (0..29).rev().collect(),
            ] {
                let mut part = world();
                part.insert_resource(RenderRows(rows.clone()));
                lumen_render::run(&mut part);
                assert!(part.get_resource::<Frame>().is_none());
                let got = part.resource::<RowFrame>();
                assert_eq!(got.rows, rows);
                for (r, &j) in rows.iter().enumerate() {
                    for i in 0..37 {
                        let a = got.pixels[r * 37 + i as usize];
                        let b = frame.pixel(i, j);
                        assert_eq!(
                            a.to_array().map(f32::to_bits),
                            b.to_array().map(f32::to_bits),
                            "{sampling:?} {precision:?} ({i}, {j})"
                        );
                    }
                }
            }
        }
    }
}
