//! Scenes from the course's `.ray` files rendered: every course scene, and the affine matrices
//! that `.ray` groups give objects.

use std::path::Path;

use crate::util::course_scenes;

#[test]
fn every_course_scene_renders_what_lies_inside_the_model() {
    let Some(dir) = course_scenes() else { return };
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "ray") {
            continue;
        }
        let ray = lumen_rayfile::load(&path, lumen_rayfile::Options::default())
            .unwrap_or_else(|e| panic!("{e}"));
        let desc = lumen_scene::check(&ray.scene, &path).unwrap_or_else(|e| panic!("{e}"));
        let mut world = desc.to_world();
        let mut camera = *world.resource::<lumen_scene::Camera>();
        (camera.width, camera.height) = (16, 12);
        world.insert_resource(camera);
        let frame = crate::util::render(&mut world);
        assert_eq!((frame.width, frame.height), (16, 12));
        count += 1;
    }
    assert!(count >= 20);
}

#[test]
fn a_sphere_scaled_non_uniformly_is_hit_where_the_ellipsoid_is() {
    // The unit sphere under translate (0, 0, -5) · scale (2, 1, 1): x²/4 + y² + (z + 5)² = 1.
    let text = "#version HMCCS155FALL2005
#camera 0 0 0  0 0 -1  0 1 0  30
#material -n glow -- 0 0 0  0 0 0  0 0 0  1 1 1  0 0  1
#group_begin -n stretched --
#translate 0 0 -5
#scale 2 1 1
#sphere -n egg -m glow -- 0 0 0 1
#group_end
";
    let ray = lumen_rayfile::parse(
        text,
        Path::new("egg.ray"),
        lumen_rayfile::Options::default(),
    )
    .unwrap();
    let desc = lumen_scene::check(&ray.scene, Path::new("egg.ray")).unwrap();
    let mut world = desc.to_world();
    lumen_render::run(&mut world);
    let geometry = &world.resource::<lumen_render::RenderGeometry>().geometry;
    let hit = |d: glam::Vec3| geometry.intersect(&lumen_geometry::Ray::new(glam::Vec3::ZERO, d));
    // Straight ahead: the near pole at z = -4.
    assert_eq!(hit(glam::Vec3::NEG_Z).unwrap().t, 4.0);
    // Towards (1.9, 0, -5): inside the ellipsoid's x half-width 2, outside the unit sphere's 1.
    assert!(hit(glam::Vec3::new(1.9, 0.0, -5.0)).is_some());
    assert!(hit(glam::Vec3::new(2.1, 0.0, -5.0)).is_none());
    // Only 1 tall: towards (0, 1.1, -5) misses.
    assert!(hit(glam::Vec3::new(0.0, 1.1, -5.0)).is_none());
    // Along d = (0.2, 0, -1): (0.2t)²/4 + (5 - t)² = 1, i.e. 1.01 t² - 10 t + 24 = 0,
    // t = (10 - √3.04) / 2.02 in units of |d|; the normal is the gradient (x/4, y, z + 5).
    let d = glam::Vec3::new(0.2, 0.0, -1.0);
    let h = hit(d).unwrap();
    let t = (10.0 - 3.04f32.sqrt()) / 2.02 * d.length();
    assert!((h.t - t).abs() < 1e-4, "{} vs {t}", h.t);
    let p = h.point;
    let want = glam::Vec3::new(p.x / 4.0, p.y, p.z + 5.0).normalize();
    assert!((h.normal - want).length() < 1e-4, "{} vs {want}", h.normal);
}

#[test]
fn editing_the_affine_component_moves_the_object() {
    use glam::{DAffine3, DVec3, Vec3};
    use lumen_scene::format::{Camera, Material, Scene};
    let scene = Scene::builder()
        .camera(Camera::new([0.0, 0.0, 0.0], [0.0, 0.0, -1.0], 30.0, 4, 4))
        .material("m", Material::new().emission([1.0, 1.0, 1.0]))
        .sphere([0.0, 0.0, 0.0], 1.0, "m")
        .transformed(DAffine3::from_translation(DVec3::new(0.0, 0.0, -5.0)))
        .build();
    let mut world = lumen_scene::check(&scene, Path::new("built.ron"))
        .unwrap()
        .to_world();
    lumen_render::run(&mut world);
    let t = |world: &bevy_ecs::world::World| {
        let g = &world.resource::<lumen_render::RenderGeometry>().geometry;
        g.intersect(&lumen_geometry::Ray::new(Vec3::ZERO, Vec3::NEG_Z))
            .map(|h| h.t)
    };
    assert_eq!(t(&world), Some(4.0));
    // Stretch it along z: the near pole moves from z = -4 to z = -2.
    let mut q = world.query::<&mut lumen_scene::Affine>();
    for mut a in q.iter_mut(&mut world) {
        a.0 = DAffine3::from_translation(DVec3::new(0.0, 0.0, -5.0))
            * DAffine3::from_scale(DVec3::new(1.0, 1.0, 3.0));
    }
    lumen_render::run(&mut world);
    // (1/3 is not exact in f32: within a few ulps of 2.)
    let stretched = t(&world).unwrap();
    assert!((stretched - 2.0).abs() < 1e-6, "{stretched}");
    assert_eq!(world.resource::<lumen_render::RebuildCounts>().geometry, 2);
}
