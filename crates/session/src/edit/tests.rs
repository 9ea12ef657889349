use super::*;

fn scene() -> Scene {
    lumen_scene::format::from_str(
        r#"Scene(
            camera: (eye: (0, 0, 5), look_at: (0, 0, 0), fov_y: 40, width: 8, height: 8),
            materials: { "a": (diffuse: (0.5, 0.5, 0.5)), "b": (k_spec: 0.2) },
            lights: [
                Point(name: "lamp", position: (0, 2, 0), color: (1, 2, 3)),
                Directional(direction: (0, -1, 0), color: (0.5, 0.5, 0.5)),
                Spot(position: (0, 3, 0), direction: (0, -1, 0), color: (1, 1, 1), cutoff: 30),
            ],
            objects: [Sphere(center: (0, 0, 0), radius: 1, material: "a")],
        )"#,
    )
    .unwrap()
}

fn color(s: &Scene, i: usize) -> Triple {
    let mut l = s.lights[i].clone();
    *color_mut(&mut l)
}

fn add(edits: &mut Edits, edit: Edit, base: &Scene) {
    edits
        .add(&edit, base)
        .unwrap_or_else(|e| panic!("{edit:?}: {e}"));
}

#[test]
fn edits_set_fields_and_darken_lights_by_index() {
    let base = scene();
    let mut edits = Edits::default();
    let diffuse = MaterialField::new("diffuse", Value::Triple((1.0, 0.0, 0.25))).unwrap();
    add(
        &mut edits,
        Edit::Material {
            name: "a".into(),
            field: diffuse,
        },
        &base,
    );
    let k_spec = MaterialField::new("k_spec", Value::Number(0.75)).unwrap();
    add(
        &mut edits,
        Edit::Material {
            name: "b".into(),
            field: k_spec,
        },
        &base,
    );
    let s = edits.apply(&base);
    assert_eq!(s.materials.0[0].1.diffuse, (1.0, 0.0, 0.25));
    assert_eq!(s.materials.0[1].1.k_spec, 0.75);
    assert_eq!(color(&s, 0), (1.0, 2.0, 3.0));

    add(
        &mut edits,
        Edit::Mute {
            light: 1.into(),
            muted: true,
        },
        &base,
    );
    let s = edits.apply(&base);
    assert_eq!(
        (color(&s, 0), color(&s, 1)),
        ((1.0, 2.0, 3.0), (0.0, 0.0, 0.0))
    );
    // Solo darkens every other light; unsoloing gives back the unmuted ones.
    add(
        &mut edits,
        Edit::Mute {
            light: 1.into(),
            muted: false,
        },
        &base,
    );
    add(&mut edits, Edit::Solo(Some(1.into())), &base);
    let s = edits.apply(&base);
    assert_eq!(
        (color(&s, 0), color(&s, 1)),
        ((0.0, 0.0, 0.0), (0.5, 0.5, 0.5))
    );
    add(&mut edits, Edit::Solo(None), &base);
    assert_eq!(edits.apply(&base).lights, base.lights);
    add(&mut edits, Edit::Reset, &base);
    assert!(edits.is_empty());
    assert_eq!(edits.apply(&base), base);
}

#[test]
fn light_and_camera_fields_by_index_and_by_name() {
    let base = scene();
    let mut edits = Edits::default();
    let position = LightField::new("position", Value::Triple((1.0, 1.5, -2.0))).unwrap();
    add(
        &mut edits,
        Edit::Light {
            light: "lamp".into(),
            field: position,
        },
        &base,
    );
    let cutoff = LightField::new("cutoff", Value::Number(12.5)).unwrap();
    add(
        &mut edits,
        Edit::Light {
            light: 2.into(),
            field: cutoff,
        },
        &base,
    );
    let eye = CameraField::new("eye", Value::Triple((0.0, 2.0, 8.0))).unwrap();
    add(&mut edits, Edit::Camera(eye), &base);
    // A later value of the same field wins.
    let fov = |v| Edit::Camera(CameraField::new("fov_y", Value::Number(v)).unwrap());
    add(&mut edits, fov(30.0), &base);
    add(&mut edits, fov(55.0), &base);
    let s = edits.apply(&base);
    let Light::Point { position, .. } = &s.lights[0] else {
        panic!()
    };
    assert_eq!(*position, (1.0, 1.5, -2.0));
    let Light::Spot { cutoff, .. } = &s.lights[2] else {
        panic!()
    };
    assert_eq!(*cutoff, 12.5);
    assert_eq!((s.camera.eye, s.camera.fov_y), ((0.0, 2.0, 8.0), 55.0));
    assert_eq!(s.lights[1], base.lights[1]);
}

#[test]
fn bad_edits_are_refused_with_a_reason() {
    let base = scene();
    assert!(MaterialField::new("shine", Value::Number(1.0))
        .unwrap_err()
        .to_string()
        .contains("unknown material field"));
    assert!(MaterialField::new("diffuse", Value::Number(1.0))
        .unwrap_err()
        .to_string()
        .contains("three numbers"));
    assert!(LightField::new("cutoff", Value::Triple((1.0, 2.0, 3.0)))
        .unwrap_err()
        .to_string()
        .contains("one number"));
    assert!(CameraField::new("width", Value::Number(3.0))
        .unwrap_err()
        .to_string()
        .contains("unknown camera field"));
    let mut edits = Edits::default();
    let k = MaterialField::KSpec(0.1);
    let e = edits
        .add(
            &Edit::Material {
                name: "zz".into(),
                field: k,
            },
            &base,
        )
        .unwrap_err()
        .to_string();
    assert_eq!(e, "there is no material \"zz\"");
    let e = edits
        .add(&Edit::Solo(Some(3.into())), &base)
        .unwrap_err()
        .to_string();
    assert_eq!(e, "there is no light 3 (the scene has 3)");
    let e = edits
        .add(
            &Edit::Mute {
                light: "sun".into(),
                muted: true,
            },
            &base,
        )
        .unwrap_err()
        .to_string();
    assert_eq!(e, "there is no light named \"sun\"");
    // A point light has no cutoff, a directional light no position.
    let cutoff = Edit::Light {
        light: 0.into(),
        field: LightField::Cutoff(10.0),
    };
    assert_eq!(
        edits.add(&cutoff, &base).unwrap_err().to_string(),
        "lights[0] is a Point light, which has no cutoff"
    );
    let position = Edit::Light {
        light: 1.into(),
        field: LightField::Position((0.0, 0.0, 0.0)),
    };
    assert!(edits
        .add(&position, &base)
        .unwrap_err()
        .to_string()
        .contains("Directional light, which has no position"));
    assert!(edits.is_empty());
}

#[test]
fn added_objects_follow_the_scene_own() {
    let base = scene();
    let mut edits = Edits::default();
    let ball = Object::Sphere {
        name: Some("extra".into()),
        center: (2.0, 0.0, 0.0),
        radius: 0.5,
        material: "b".into(),
        matrix: None,
    };
    add(&mut edits, Edit::Add(ball.clone()), &base);
    let s = edits.apply(&base);
    assert_eq!(s.objects.len(), 2);
    assert_eq!(s.objects[1], ball);
    assert_eq!(edits.added(), 1);
}
