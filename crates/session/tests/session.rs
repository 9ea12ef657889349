//! A `Session`'s render abandoned through its `Progress` keeps no frame and leaves the state
//! to render; the next render gives the image an uninterrupted one gives.

use std::path::Path;
use std::sync::atomic::Ordering;

use lumen_render::{Progress, RebuildCounts, RenderOptions};
use lumen_scene::Loaded;
use lumen_session::RenderFailure;
use lumen_session::Session;

const SCENE: &str = r#"Scene(
    camera: (eye: (0.0, 1.0, 5.0), look_at: (0.0, 0.5, 0.0), fov_y: 40.0, width: 96, height: 64),
    ambient: (0.1, 0.1, 0.1),
    materials: { "m": (ambient: (1.0, 1.0, 1.0), diffuse: (0.7, 0.5, 0.3), specular: (0.4, 0.4, 0.4), k_spec: 0.3) },
    lights: [ Point(position: (2.0, 3.0, 2.0), color: (1.0, 1.0, 1.0)) ],
    objects: [
        Sphere(center: (0.0, 0.5, 0.0), radius: 0.5, material: "m"),
        Plane(point: (0.0, 0.0, 0.0), normal: (0.0, 1.0, 0.0), material: "m"),
    ],
)"#;

fn loaded(text: &str) -> Loaded {
    let origin = Path::new("scene.ron");
    Loaded {
        scene: lumen_scene::format::from_str(text).unwrap(),
        desc: lumen_scene::parse(text, origin).unwrap(),
        files: vec![origin.to_path_buf()],
        meshes: Default::default(),
        warnings: Vec::new(),
    }
}

fn session(text: &str) -> Session {
    let options = RenderOptions::default();
    Session::new(loaded(text), Path::new("scene.ron"), options, (None, None))
}

fn frames(s: &Session) -> u32 {
    s.world().resource::<RebuildCounts>().frames
}

#[test]
fn an_abandoned_render_keeps_no_frame_and_the_next_one_renders_the_state() {
    let mut s = session(SCENE);
    let first = s.render(&Progress::default()).unwrap().frame;
    let edited = SCENE.replace("diffuse: (0.7, 0.5, 0.3)", "diffuse: (0.2, 0.6, 0.9)");
    s.reload(loaded(&edited), 0.0).unwrap();
    assert!(s.is_stale());
    // A newer state arrived before this render began: every band is skipped.
    let cancelled = Progress::default();
    cancelled.cancel.store(true, Ordering::Relaxed);
    let before = frames(&s);
    assert_eq!(s.render(&cancelled).unwrap_err(), RenderFailure::Cancelled);
    assert_eq!(frames(&s), before, "an abandoned render counted as a frame");
    assert!(s.is_stale(), "the abandoned state is not rendered yet");
    let second = s.render(&Progress::default()).unwrap();
    assert_eq!(frames(&s), before + 1);
    assert!(second.frame != first);
    // The timings of the abandoned attempt are reported with the render that finished.
    let steps: Vec<&str> = second.timings.iter().map(|(step, _)| *step).collect();
    assert!(
        steps.contains(&"load") && steps.contains(&"render"),
        "{steps:?}"
    );
    let fresh = session(&edited).render(&Progress::default()).unwrap().frame;
    assert!(second.frame == fresh, "not the image of the edited scene");
}

fn counts(s: &Session) -> (u32, u32, u32, u32) {
    let c = *s.world().resource::<RebuildCounts>();
    (c.geometry, c.materials, c.lights, c.camera)
}

#[test]
fn size_and_options_rebuild_only_the_camera_or_nothing() {
    let mut s = session(SCENE);
    s.render(&Progress::default()).unwrap();
    assert_eq!(counts(&s), (1, 1, 1, 1));
    s.set_size((Some(40), None));
    assert_eq!(s.desc().camera.width, 40);
    let small = s.render(&Progress::default()).unwrap().frame;
    assert_eq!((small.width, small.height), (40, 64));
    assert_eq!(counts(&s), (1, 1, 1, 2));
    // The same size and options again: nothing is stale, nothing rebuilt.
    s.set_size((Some(40), None));
    s.set_options(RenderOptions::default());
    assert!(!s.is_stale());
    s.set_options(RenderOptions {
        sampling: lumen_render::sampling::Sampling::Stratified(4),
        ..RenderOptions::default()
    });
    assert!(s.is_stale());
    s.render(&Progress::default()).unwrap();
    assert_eq!(counts(&s), (1, 1, 1, 2));
    s.set_size((None, None));
    assert_eq!(s.desc().camera.width, 96);
}

#[test]
fn edit_types_its_refusals_and_values_keep_a_muted_lights_colour() {
    use lumen_session::edit::{Edit, MaterialField};
    use lumen_session::EditError;
    let mut s = session(SCENE);
    let bad = Edit::Material {
        name: "m".into(),
        field: MaterialField::KTrans(2.0),
    };
    match s.edit(&bad) {
        Err(EditError::Invalid(e)) => {
            assert_eq!(e.file, Path::new("scene.ron"));
            assert_eq!(
                e.message,
                "materials[\"m\"]: k_trans must be in 0..=1, got 2"
            );
        }
        other => panic!("{other:?}"),
    }
    let unknown = Edit::Material {
        name: "nope".into(),
        field: MaterialField::KTrans(0.5),
    };
    let refused = s.edit(&unknown).unwrap_err();
    assert_eq!(refused, EditError::NoMaterial("nope".into()));
    assert_eq!(refused.to_string(), "there is no material \"nope\"");
    assert!(s.edits().is_empty(), "a refused edit was kept");
    s.edit(&Edit::Mute {
        light: 0.into(),
        muted: true,
    })
    .unwrap();
    let colour = |scene: &lumen_scene::format::Scene| match &scene.lights[0] {
        lumen_scene::format::Light::Point { color, .. } => *color,
        _ => unreachable!(),
    };
    assert_eq!(colour(&s.edited_scene()), (0.0, 0.0, 0.0));
    assert_eq!(colour(&s.edited_values()), (1.0, 1.0, 1.0));
}
