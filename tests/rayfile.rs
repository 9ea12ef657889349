//! The course's `.ray` scenes through the real binary: render, convert, warnings, --strict.

use std::path::{Path, PathBuf};

use crate::util::{lumen, render_cli, tmp};

const SCENE: &str = "#version HMCCS155FALL2005
// one emissive sphere straight ahead, and a box lumen cannot draw
#background 0 0 1
#camera 0 0 5  0 0 -1  0 1 0  20
#material -n glow -- 0 0 0  0 0 0  0 0 0  1 1 0  0 0  1
#sphere -n ball -m glow -- 0 0 0 1
#box -n crate -m glow -- 0 0 0 1 1 1
#rayfile_end
";

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn write_scene(dir: &Path) -> String {
    let path = dir.join("glow.ray");
    std::fs::write(&path, SCENE).unwrap();
    path.to_str().unwrap().to_string()
}

#[test]
fn a_ray_file_renders_at_640x480_unless_told_and_reports_what_it_skips() {
    let dir = tmp();
    let s = write_scene(dir.path());
    let png = dir.path().join("glow.png");
    let out = lumen(&["render", &s, "-o", png.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains(&format!(
            "lumen: warning: {s}:7:1: #box \"crate\": boxes are outside lumen's model (skipped)"
        )),
        "{}",
        stderr(&out)
    );
    let image = image::open(&png).unwrap().to_rgb8();
    assert_eq!(image.dimensions(), (640, 480));
    // The centre sees the emissive sphere (1, 1, 0); the corner the background (0, 0, 1).
    assert_eq!(image.get_pixel(320, 240).0, [255, 255, 0]);
    assert_eq!(image.get_pixel(0, 0).0, [0, 0, 255]);

    // --quiet: no warnings either.
    let out = render_cli(
        std::path::Path::new(&s),
        &png,
        &["--quiet", "--width", "4", "--height", "4"],
    );
    assert!(
        out.status.success() && out.stderr.is_empty(),
        "{}",
        stderr(&out)
    );
    let small = dir.path().join("small.png");

    let out = render_cli(
        std::path::Path::new(&s),
        &small,
        &["--width", "8", "--height", "6", "--quiet"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(image::open(&small).unwrap().to_rgb8().dimensions(), (8, 6));
}

#[test]
fn strict_refuses_unsupported_features() {
    let dir = tmp();
    let s = write_scene(dir.path());
    let out = render_cli(
        std::path::Path::new(&s),
        &dir.path().join("x.png"),
        &["--strict"],
    );
    assert!(!out.status.success());
    assert!(
        stderr(&out).starts_with(&format!("lumen: error: {s}:7:1: #box \"crate\": boxes")),
        "{}",
        stderr(&out)
    );
}

#[test]
fn convert_writes_a_ron_scene_that_loads_to_the_same_scene() {
    let dir = tmp();
    let s = write_scene(dir.path());
    let ron = dir.path().join("glow.ron");
    let out = lumen(&["convert", &s, "-o", ron.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let from_ron = lumen_scene::load(&ron).unwrap();
    let ray = lumen_rayfile::load(Path::new(&s), lumen_rayfile::Options::default()).unwrap();
    assert_eq!(
        from_ron,
        lumen_scene::check(&ray.scene, Path::new(&s)).unwrap()
    );
    assert_eq!(from_ron.camera.fov_y, 40.0, "twice the half angle");
    assert_eq!(from_ron.objects.len(), 1);
    // A syntax error carries file:line:column.
    let bad = dir.path().join("bad.ray");
    std::fs::write(
        &bad,
        "#version HMCCS155FALL2005\n#sphere -m m -- 0 0 zero 1\n",
    )
    .unwrap();
    let out = lumen(&[
        "convert",
        bad.to_str().unwrap(),
        "-o",
        ron.to_str().unwrap(),
    ]);
    assert!(
        stderr(&out).contains("bad.ray:2:21: #sphere: expected a number, got \"zero\""),
        "{}",
        stderr(&out)
    );
}

fn course_scenes() -> Option<PathBuf> {
    let dir = crate::util::root().join("../shared/course-scenes");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("skipped: {} is absent", dir.display());
        None
    }
}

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
