//! Every shipped scene renders, and its pixels agree with hand computations.
//!
//! Expected values are worked out in the comments, or recomputed here in f64 from the
//! contract's formulas at the actual hit point (a second implementation, not the renderer's).

use glam::{DVec3, Vec3};
use lumen_render::trace;

use crate::util::{assert_close, pixel_of, render, scene, with_view, world_from_text, world_of};

/// Every `.ron` file in `scenes/` loads and renders to an image of the camera's size with
/// finite values, and some of it is not background.
#[test]
fn every_shipped_scene_renders() {
    let mut count = 0;
    let mut names = Vec::new();
    for entry in std::fs::read_dir(crate::util::root().join("scenes")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("ron") {
            continue;
        }
        names.push(path.file_name().unwrap().to_string_lossy().into_owned());
        let mut world = world_of(&path);
        let camera = *world.resource::<lumen_scene::Camera>();
        let frame = render(&mut world);
        assert_eq!((frame.width, frame.height), (camera.width, camera.height));
        assert!(
            frame.pixels.iter().all(|p| p.is_finite()),
            "{}",
            path.display()
        );
        let background = world.resource::<lumen_scene::Background>().0.as_vec3();
        let covered = frame.pixels.iter().filter(|p| **p != background).count();
        assert!(
            covered > frame.pixels.len() / 4,
            "{}: only {covered} pixels hit",
            path.display()
        );
        count += 1;
    }
    assert!(count >= 6, "found only {count} scenes");
    // The other tests walk `util::SHIPPED_RON`: it must name every shipped scene.
    names.sort();
    let mut listed: Vec<String> = crate::util::SHIPPED_RON
        .iter()
        .map(|s| s.to_string())
        .collect();
    listed.sort();
    assert_eq!(names, listed);
}

/// directional.ron: ambient 0.1 · 1.0 plus diffuse 0.8 · 1 · cos 60° = 0.1 + 0.4 = 0.5 on
/// any lit floor point; in the ball's shadow only the ambient 0.1 remains, darker by
/// exactly R_D = 0.4.
#[test]
fn directional_floor_lit_and_shadowed() {
    let mut world = world_of(&scene("directional.ron"));
    render(&mut world);
    // Lit: well to the left of the ball (the light travels towards +x).
    let (i, j) = pixel_of(&world, Vec3::new(-2.0, 0.0, 1.0));
    // Shadow centre: from the ball's centre (0, 0.6, 0) along ld = (cos 30°, -0.5, 0) down
    // to y = 0: t = 0.6 / 0.5 = 1.2, at x = 1.2 · 0.8660254 = 1.0392.
    let (si, sj) = pixel_of(&world, Vec3::new(1.0392305, 0.0, 0.0));
    with_view(&world, |view| {
        let cam = &view.camera.camera;
        let lit = trace(view, &cam.pixel_ray(i, j));
        let dark = trace(view, &cam.pixel_ray(si, sj));
        assert_close(lit.value, Vec3::splat(0.5), 2e-6);
        assert_close(dark.value, Vec3::splat(0.1), 1e-7);
        assert_close(lit.value - dark.value, Vec3::splat(0.4), 2e-6);
        assert_eq!(dark.terms.diffuse, Vec3::ZERO);
        assert_eq!(lit.terms.diffuse, lit.value - dark.value);
    });
}

/// point.ron: bulb at (0, 2, 0), colour 2, attenuation (0.5, 0.25, 0.125), floor md = 0.9,
/// ma = 1, ambient 0.05. Straight below the bulb d = 2: A = 1 / (0.5 + 0.5 + 0.5) = 2/3,
/// diffuse = 2/3 · 0.9 · 2 · 1 = 1.2, total 1.25 (above 1: kept in EXR).
#[test]
fn point_light_attenuation_on_the_floor() {
    let mut world = world_of(&scene("point.ron"));
    render(&mut world);
    let light = DVec3::new(0.0, 2.0, 0.0);
    let expected = |p: DVec3| {
        let d = (p - light).length();
        let a = 1.0 / (0.5 + 0.25 * d + 0.125 * d * d);
        let cos = (light - p).normalize().y;
        0.05 + a * 0.9 * 2.0 * cos
    };
    assert!((expected(DVec3::ZERO) - 1.25).abs() < 1e-12);
    for p in [
        Vec3::ZERO,
        Vec3::new(-1.5, 0.0, 0.5),
        Vec3::new(-0.7, 0.0, -2.0),
    ] {
        let (i, j) = pixel_of(&world, p);
        with_view(&world, |view| {
            let t = trace(view, &view.camera.camera.pixel_ray(i, j));
            let hit = t.hit.expect("the floor is hit");
            let want = expected(view.camera.anchor + hit.point.as_dvec3()) as f32;
            assert_close(t.value, Vec3::splat(want), 1e-5);
        });
    }
}

/// spot.ron: spot at (0, 3, 0) pointing down, cutoff 30°, DO = 0.05 (exponent 6.4),
/// colour 1, no attenuation. Inside the cone the floor gets 0.05 + 0.9 · SP · cos with
/// SP = (ld · lo)^6.4 and cos = ld · lo here; outside it only the ambient 0.05.
#[test]
fn spot_cone_and_drop_off() {
    let mut world = world_of(&scene("spot.ron"));
    render(&mut world);
    let light = DVec3::new(0.0, 3.0, 0.0);
    let expected = |p: DVec3| {
        let ld = (p - light).normalize();
        let c = ld.dot(DVec3::NEG_Y);
        if c < 30f64.to_radians().cos() {
            0.05
        } else {
            0.05 + 0.9 * c.powf(6.4) * c
        }
    };
    // Centre: SP = 1 and cos = 1 exactly at (0, 0, 0): 0.95.
    assert!((expected(DVec3::ZERO) - 0.95).abs() < 1e-12);
    // (2.5, 0, 0) is at atan(2.5 / 3) = 39.8° from the axis: outside.
    assert_eq!(expected(DVec3::new(2.5, 0.0, 0.0)), 0.05);
    for p in [
        Vec3::ZERO,
        Vec3::new(-1.2, 0.0, 0.4),
        Vec3::new(2.5, 0.0, 0.0),
        Vec3::new(-1.0, 0.0, -1.5),
    ] {
        let (i, j) = pixel_of(&world, p);
        with_view(&world, |view| {
            let t = trace(view, &view.camera.camera.pixel_ray(i, j));
            let at = view.camera.anchor + t.hit.expect("floor").point.as_dvec3();
            let want = expected(at) as f32;
            assert_close(t.value, Vec3::splat(want), 1e-5);
        });
    }
}

/// transmission.ron: the pane (md = (0.9, 0.8, 0.6), ma = 0.5, k_trans = 0.5) seen from
/// the front, lit only from behind by a point light at (0, 1, -1) of colour 1:
/// diffuse 0 (the light is behind), R_T = 0.5 · md · cos with cos = ld · (0, 0, 1),
/// plus the ambient 0.05 · 0.5 = 0.025. In front of the pane the floor at (0, 0, 1) is
/// occluded by the pane (transmissive surfaces shadow too): ambient 0.05 only.
#[test]
fn thin_pane_lit_from_behind() {
    let mut world = world_of(&scene("transmission.ron"));
    render(&mut world);
    let light = DVec3::new(0.0, 1.0, -1.0);
    let (i, j) = pixel_of(&world, Vec3::new(0.1, 1.1, 0.0));
    let (fi, fj) = pixel_of(&world, Vec3::new(0.0, 0.0, 1.0));
    with_view(&world, |view| {
        let cam = &view.camera.camera;
        let t = trace(view, &cam.pixel_ray(i, j));
        let p = view.camera.anchor + t.hit.expect("pane").point.as_dvec3();
        let cos = (p - light).normalize().z;
        let md = DVec3::new(0.9, 0.8, 0.6);
        let want = (DVec3::splat(0.025) + 0.5 * md * cos).as_vec3();
        assert_close(t.value, want, 1e-6);
        assert_eq!(t.terms.diffuse, Vec3::ZERO);
        assert!(t.terms.transmission.x > 0.4);
        let floor = trace(view, &cam.pixel_ray(fi, fj));
        assert_close(floor.value, Vec3::splat(0.05), 1e-7);
    });
}

/// mesh.ron: the centre of the image sees the mesh, smooth-shaded (neighbouring pixels
/// differ only a little), and the mesh shadows the floor under it (directional key light).
#[test]
fn mesh_scene_hits_the_mesh_and_shadows_the_floor() {
    let mut world = world_of(&scene("mesh.ron"));
    let frame = render(&mut world);
    with_view(&world, |view| {
        let cam = &view.camera.camera;
        let centre = trace(view, &cam.pixel_ray(frame.width / 2, frame.height / 2));
        let object = centre.object.expect("the mesh is hit");
        let mesh_prims = view.geometry.prims_of(object);
        assert_eq!(mesh_prims.len(), 5808);
        assert!(mesh_prims
            .clone()
            .all(|p| view.geometry.object_of(p) == object));
        // Smooth shading: along a row through the mesh, no jump larger than a few percent.
        let j = frame.height / 2;
        let row: Vec<Vec3> = (frame.width / 2 - 20..frame.width / 2 + 20)
            .map(|i| frame.pixel(i, j))
            .collect();
        let jump = row
            .windows(2)
            .map(|w| (w[1] - w[0]).abs().max_element())
            .fold(0.0, f32::max);
        assert!(jump < 0.05, "jump {jump}");
    });
    // The key light falls along (-0.8, -1, 0.35): the mesh's centre (0, 0.9, 0) casts onto
    // the floor at (0, 0.9, 0) + 0.9 · (-0.8, -1, 0.35) = (-0.72, 0, 0.315). Without the mesh
    // that floor point is brighter by exactly the key light's diffuse term there:
    // md · l · cos = 0.7 · 0.8 · (n · -ld), n = +y (the fill light reaches it either way).
    let p = Vec3::new(-0.72, 0.0, 0.315);
    let (i, j) = pixel_of(&world, p);
    let shadowed = frame.pixel(i, j);
    let mesh = world
        .query::<(bevy_ecs::entity::Entity, &lumen_scene::Shape)>()
        .iter(&world)
        .find(|(_, s)| matches!(s, lumen_scene::Shape::Mesh(_)))
        .map(|(e, _)| e)
        .unwrap();
    world.despawn(mesh);
    let open = render(&mut world).pixel(i, j);
    let cos = DVec3::new(-0.8, -1.0, 0.35).normalize().dot(DVec3::NEG_Y);
    let key = (0.7 * 0.8 * cos) as f32;
    assert_close(open - shadowed, Vec3::splat(key), 1e-5);
}

/// A camera inside a sphere sees its far side with the normal turned inwards: a point
/// light at the centre (distance 2 to the wall, no attenuation) gives diffuse md · 1 and,
/// the viewer being on the mirror direction, specular ms · 1: 0.5 + 0.25.
#[test]
fn ray_from_inside_a_sphere() {
    let mut world = world_from_text(
        r#"Scene(
            camera: (eye: (0.0, 0.0, 0.5), look_at: (0.0, 0.0, -1.0), fov_y: 30.0, width: 5, height: 5),
            materials: { "m": (diffuse: (0.5, 0.5, 0.5), specular: (0.25, 0.25, 0.25), k_spec: 0.5) },
            lights: [ Point(position: (0.0, 0.0, 0.0), color: (1.0, 1.0, 1.0)) ],
            objects: [ Sphere(center: (0.0, 0.0, 0.0), radius: 2.0, material: "m") ],
        )"#,
    );
    let frame = render(&mut world);
    with_view(&world, |view| {
        let t = trace(view, &view.camera.camera.pixel_ray(2, 2));
        let hit = t.hit.unwrap();
        let at = (view.camera.anchor + hit.point.as_dvec3()).as_vec3();
        assert_close(at, Vec3::new(0.0, 0.0, -2.0), 1e-6);
        assert!((hit.t - 2.5).abs() < 1e-6);
    });
    assert_close(frame.pixel(2, 2), Vec3::splat(0.75), 1e-6);
}

/// An occluded point light contributes nothing. The camera looks straight down at the
/// origin; the light is at (1, 1, 0), so d = √2, A = 1, cos = 1/√2 and the lit floor there is
/// ambient 0.2 · 0.5 + diffuse 0.5 · 1 · (1/√2) = 0.1 + 0.353553. A small triangle across the
/// middle of the light's segment, away from the view ray, takes the diffuse term away: 0.1.
#[test]
fn occluded_light_adds_nothing() {
    let text = |extra: &str| {
        format!(
            r#"Scene(
            camera: (eye: (0.0, 5.0, 0.001), look_at: (0.0, 0.0, 0.0), fov_y: 10.0, width: 3, height: 3),
            ambient: (0.2, 0.2, 0.2),
            materials: {{ "m": (ambient: (0.5, 0.5, 0.5), diffuse: (0.5, 0.5, 0.5)) }},
            lights: [ Point(position: (1.0, 1.0, 0.0), color: (1.0, 1.0, 1.0)) ],
            objects: [ Plane(point: (0.0, 0.0, 0.0), normal: (0.0, 1.0, 0.0), material: "m") {extra} ],
        )"#
        )
    };
    let blocker = r#", Triangle(a: (0.4, 0.5, -0.1), b: (0.6, 0.5, -0.1), c: (0.5, 0.5, 0.1), material: "m")"#;
    let lit = render(&mut world_from_text(&text(""))).pixel(1, 1);
    let dark = render(&mut world_from_text(&text(blocker))).pixel(1, 1);
    assert_close(
        lit,
        Vec3::splat(0.1 + 0.5 * std::f32::consts::FRAC_1_SQRT_2),
        1e-5,
    );
    assert_close(dark, Vec3::splat(0.1), 1e-7);
}

/// showcase.ron shows all five terms, and each of its three lights visibly changes the image.
#[test]
fn showcase_shows_every_term_and_light() {
    let mut world = world_of(&scene("showcase.ron"));
    let frame = render(&mut world);
    let (w, h) = (frame.width, frame.height);
    let mut seen = [0usize; 5];
    with_view(&world, |view| {
        for j in (0..h).step_by(2) {
            for i in (0..w).step_by(2) {
                let t = trace(view, &view.camera.camera.pixel_ray(i, j)).terms;
                let terms = [t.emission, t.ambient, t.diffuse, t.specular, t.transmission];
                for (k, term) in terms.iter().enumerate() {
                    if term.max_element() > 0.02 {
                        seen[k] += 1;
                    }
                }
            }
        }
    });
    assert!(
        seen.iter().all(|&n| n > 50),
        "pixels per term (e, a, d, s, t): {seen:?}"
    );
    // Remove each light in turn: a good part of the image must change.
    let lights: Vec<bevy_ecs::entity::Entity> = world
        .resource::<lumen_render::RenderLights>()
        .entities
        .clone();
    assert_eq!(lights.len(), 3);
    for e in lights {
        let mut copy = world_of(&scene("showcase.ron"));
        render(&mut copy);
        copy.despawn(e);
        let without = render(&mut copy);
        let changed = frame
            .pixels
            .iter()
            .zip(&without.pixels)
            .filter(|(a, b)| (**a - **b).max_element() > 2.0 / 255.0)
            .count();
        assert!(changed > 2000, "light {e:?} changes only {changed} pixels");
    }
}

/// The beauty pass in packets (a tile's camera rays, then one shadow packet per light for its
/// hits) gives the image of the pixel-by-pixel pass bit for bit: every scene of `scenes/` and
/// `scenes/hard/`, in f32 and f64.
#[test]
fn packet_tiles_give_the_pixel_by_pixel_image() {
    use lumen_render::{Precision, RenderOptions, RenderSettings};
    let paths = crate::util::ron_scenes();
    let mut compared = 0;
    for path in &paths {
        let Ok(desc) = lumen_scene::load(path) else {
            continue;
        };
        for precision in [Precision::F32, Precision::F64] {
            let mut frames = Vec::new();
            for packets in [false, true] {
                let mut world = desc.to_world();
                world.insert_resource(RenderSettings {
                    options: RenderOptions {
                        precision,
                        ..Default::default()
                    },
                });
                lumen_render::set_packet_tiles(packets);
                frames.push(render(&mut world));
                lumen_render::set_packet_tiles(true);
            }
            let bits = |f: &lumen_render::Frame| -> Vec<u32> {
                f.pixels
                    .iter()
                    .flat_map(|p| p.to_array().map(f32::to_bits))
                    .collect()
            };
            assert!(
                bits(&frames[0]) == bits(&frames[1]),
                "{} in {precision:?}: packets change the image",
                path.display()
            );
            compared += 1;
        }
    }
    assert!(compared >= 40, "{compared} images compared");
}
