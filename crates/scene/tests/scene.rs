//! Valid scenes: defaults, the contract's example, names, meshes, placement, spawning
//! and saving.

use crate::common;

use std::path::Path;
use std::sync::Arc;

use bevy_ecs::world::World;
use glam::{DVec3, Vec3};
use lumen_geometry::double::{Plane, Sphere, Triangle};
use lumen_geometry::TriangleMesh;
use lumen_scene::{
    format, load, parse, Ambient, Background, Camera, DirectionalLight, Label, Placement,
    PointLight, SceneDesc, Shape, SpotLight, SurfaceMaterial,
};
use lumen_shading::double::{Attenuation, Light, Material};

/// The contract's example scene, verbatim.
const CONTRACT: &str = r#"Scene(
    camera: (
        eye: (0.0, 1.5, 6.0),
        look_at: (0.0, 0.5, 0.0),
        up: (0.0, 1.0, 0.0),        // default (0, 1, 0)
        fov_y: 40.0,                // vertical field of view, degrees, 0 < fov_y < 180
        width: 640,                 // pixels, 1..=16384
        height: 360,                // pixels, 1..=16384
    ),
    background: (0.0, 0.0, 0.0),    // colour of rays that hit nothing; default black
    ambient: (0.1, 0.1, 0.1),       // ar, ag, ab: ambient light intensity; default (0, 0, 0)
    materials: {                    // default: empty
        "red": (
            emission: (0.0, 0.0, 0.0),  // mer, meg, meb      default (0, 0, 0)
            ambient:  (0.2, 0.0, 0.0),  // mar, mag, mab      default (0, 0, 0)
            diffuse:  (0.8, 0.1, 0.1),  // mdr, mdg, mdb      default (0, 0, 0)
            specular: (1.0, 1.0, 1.0),  // msr, msg, msb      default (0, 0, 0)
            k_spec: 0.25,               // shininess; specular exponent is 128 * k_spec; >= 0, default 0
            k_trans: 0.0,               // transmission coefficient, 0..=1, default 0
        ),
    },
    lights: [                       // default: empty; any number of each kind
        Directional(
            direction: (-1.0, -1.0, -0.5),  // direction the light falls (need not be unit; not zero)
            color: (1.0, 1.0, 1.0),         // lr, lg, lb >= 0
        ),
        Point(
            position: (2.0, 4.0, 2.0),
            color: (1.0, 1.0, 1.0),
            attenuation: (1.0, 0.0, 0.05),  // (ca, la, ga), each >= 0, not all 0; default (1, 0, 0)
        ),
        Spot(
            position: (0.0, 4.0, 0.0),
            direction: (0.0, -1.0, 0.0),    // lo: the spot's axis (not zero)
            color: (1.0, 1.0, 1.0),
            attenuation: (1.0, 0.0, 0.0),   // default (1, 0, 0)
            cutoff: 30.0,                   // CO, degrees, 0..=90 (as in OpenGL; use a Point light for all directions)
            drop_off: 0.1,                  // DO >= 0; spot exponent is 128 * DO; default 0
        ),
    ],
    objects: [
        Sphere(center: (0.0, 0.5, 0.0), radius: 0.5, material: "red"),     // radius > 0
        Plane(point: (0.0, 0.0, 0.0), normal: (0.0, 1.0, 0.0), material: "red"),
        Triangle(a: (0.0, 0.0, 0.0), b: (1.0, 0.0, 0.0), c: (0.0, 1.0, 0.0), material: "red"),
        Mesh(path: "meshes/blob.obj", material: "red"),  // Wavefront OBJ, path relative to the scene file
    ],
)
"#;

/// The mesh the contract scene loads: one quad, split into two triangles.
const BLOB: &str = "# a unit quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";

/// Writes `text` as `scene.ron` with `meshes/blob.obj` beside it and loads it.
fn load_with_blob(text: &str) -> SceneDesc {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("meshes")).unwrap();
    std::fs::write(dir.path().join("meshes/blob.obj"), BLOB).unwrap();
    let path = dir.path().join("scene.ron");
    std::fs::write(&path, text).unwrap();
    load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn blob() -> TriangleMesh {
    TriangleMesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
        normals: None,
        indices: vec![[0, 1, 2], [0, 2, 3]],
    }
}

fn assert_close(a: DVec3, b: DVec3) {
    assert!((a - b).abs().max_element() < 1e-6, "{a} is not {b}");
}

const MINIMAL: &str =
    "Scene(camera: (eye: (0, 0, 5), look_at: (0, 0, 0), fov_y: 60, width: 4, height: 2), objects: [])";

#[test]
fn defaults_are_applied() {
    let scene = parse(MINIMAL, Path::new("m.ron")).unwrap();
    assert_eq!(scene.camera.up, DVec3::new(0.0, 1.0, 0.0));
    assert_eq!(scene.background, DVec3::ZERO);
    assert_eq!(scene.ambient, DVec3::ZERO);
    assert!(scene.materials.is_empty());
    assert!(scene.lights.is_empty());
    assert!(scene.objects.is_empty());
}

#[test]
fn material_light_and_transform_defaults() {
    let text = MINIMAL.replace(
        "objects: []",
        r#"materials: {"m": ()},
        lights: [
            Point(position: (0, 1, 0), color: (1, 1, 1)),
            Spot(position: (0, 1, 0), direction: (0, -1, 0), color: (1, 1, 1), cutoff: 90),
        ],
        objects: [Mesh(path: "meshes/blob.obj", material: "m")]"#,
    );
    let scene = load_with_blob(&text);
    assert_eq!(
        scene.materials,
        vec![("m".to_string(), Material::default())]
    );
    let Light::Point(point) = scene.lights[0].light else {
        panic!("not a point light")
    };
    assert_eq!(point.attenuation, Attenuation::new(1.0, 0.0, 0.0));
    let Light::Spot(spot) = scene.lights[1].light else {
        panic!("not a spot light")
    };
    assert_eq!(spot.attenuation, Attenuation::new(1.0, 0.0, 0.0));
    assert_eq!(spot.exponent, 0.0); // drop_off 0
    assert!(spot.cos_cutoff.abs() < 1e-7); // cos 90°
    let placement = scene.objects[0].placement.unwrap();
    assert_eq!(placement.translate, DVec3::ZERO);
    assert_eq!(placement.rotate_degrees, DVec3::ZERO);
    assert_eq!(placement.scale, 1.0);
}

#[test]
fn the_contract_example_parses_into_the_expected_description() {
    let scene = load_with_blob(CONTRACT);
    assert_eq!(
        scene.camera,
        Camera {
            eye: DVec3::new(0.0, 1.5, 6.0),
            look_at: DVec3::new(0.0, 0.5, 0.0),
            up: DVec3::Y,
            fov_y: 40.0,
            width: 640,
            height: 360,
        }
    );
    assert_eq!(scene.background, DVec3::ZERO);
    assert_eq!(scene.ambient, DVec3::splat(0.1));
    let red = Material {
        emission: DVec3::ZERO,
        ambient: DVec3::new(0.2, 0.0, 0.0),
        diffuse: DVec3::new(0.8, 0.1, 0.1),
        specular: DVec3::ONE,
        k_spec: 0.25,
        k_trans: 0.0,
    };
    assert_eq!(scene.materials, vec![("red".to_string(), red)]);

    assert_eq!(scene.lights.len(), 3);
    let Light::Directional(sun) = scene.lights[0].light else {
        panic!("not directional")
    };
    // (-1, -1, -0.5) has length 1.5.
    assert_close(
        sun.direction,
        DVec3::new(-2.0 / 3.0, -2.0 / 3.0, -1.0 / 3.0),
    );
    assert_eq!(sun.color, DVec3::ONE);
    assert_eq!(
        scene.lights[1].light,
        Light::Point(lumen_shading::double::PointLight {
            position: DVec3::new(2.0, 4.0, 2.0),
            color: DVec3::ONE,
            attenuation: Attenuation::new(1.0, 0.0, 0.05),
        })
    );
    let Light::Spot(spot) = scene.lights[2].light else {
        panic!("not a spot")
    };
    assert_eq!(spot.position, DVec3::new(0.0, 4.0, 0.0));
    assert_eq!(spot.direction, DVec3::NEG_Y);
    assert_eq!(spot.attenuation, Attenuation::new(1.0, 0.0, 0.0));
    assert!((spot.cos_cutoff - 0.866_025_4).abs() < 1e-6); // cos 30° = √3/2
    assert!((spot.exponent - 12.8).abs() < 1e-5); // 128 · 0.1
    assert!(scene.lights.iter().all(|l| l.name.is_none()));

    let material = SurfaceMaterial {
        name: "red".to_string(),
        material: red,
    };
    let expected_shapes = [
        Shape::Sphere(Sphere {
            center: DVec3::new(0.0, 0.5, 0.0),
            radius: 0.5,
        }),
        Shape::Plane(Plane {
            point: DVec3::ZERO,
            normal: DVec3::Y,
        }),
        Shape::Triangle(Triangle {
            v: [DVec3::ZERO, DVec3::X, DVec3::Y],
            normals: None,
        }),
        Shape::Mesh(Arc::new(blob())),
    ];
    assert_eq!(scene.objects.len(), 4);
    for (object, shape) in scene.objects.iter().zip(expected_shapes) {
        assert_eq!(object.shape, shape);
        assert_eq!(object.material, material);
        assert_eq!(object.name, None);
    }
    let placements: Vec<_> = scene.objects.iter().map(|o| o.placement).collect();
    assert_eq!(placements, [None, None, None, Some(Placement::default())]);
}

#[test]
fn names_are_carried() {
    let scene = common::parse_text(common::GOOD).unwrap();
    assert_eq!(scene.lights[0].name.as_deref(), Some("sun"));
    assert_eq!(scene.lights[1].name, None);
    assert_eq!(scene.objects[0].name.as_deref(), Some("ball"));
    assert_eq!(scene.objects[1].name, None);
}

#[test]
fn directions_are_normalized() {
    let text = common::GOOD.replace("normal: (0.0, 1.0, 0.0)", "normal: (0.0, 0.0, -4.0)");
    let scene = common::parse_text(&text).unwrap();
    let Shape::Plane(plane) = &scene.objects[1].shape else {
        panic!("not a plane")
    };
    assert_eq!(plane.normal, DVec3::NEG_Z);
    let Light::Directional(sun) = scene.lights[0].light else {
        panic!("not directional")
    };
    assert_eq!(sun.direction, DVec3::NEG_Y); // written (0, -2, 0)
}

#[test]
fn mesh_transform_is_read_into_the_placement() {
    let text = MINIMAL.replace(
        "objects: []",
        r#"materials: {"m": ()},
        objects: [Mesh(name: "quad", path: "meshes/blob.obj", material: "m",
                       transform: (translate: (1, 2, 3), rotate: (90, 0, 90), scale: 2))]"#,
    );
    let scene = load_with_blob(&text);
    let object = &scene.objects[0];
    assert_eq!(object.name.as_deref(), Some("quad"));
    let placement = object.placement.unwrap();
    assert_eq!(
        placement,
        Placement {
            translate: DVec3::new(1.0, 2.0, 3.0),
            rotate_degrees: DVec3::new(90.0, 0.0, 90.0),
            scale: 2.0,
            origin: DVec3::ZERO,
        }
    );
    // Vertex (0, 0, 1): scaled (0, 0, 2); Rx(90°) takes z to -y: (0, -2, 0);
    // Rz(90°) takes -y to x: (2, 0, 0); plus (1, 2, 3): (3, 2, 3).
    assert_close(
        placement.to_affine().transform_point3(DVec3::Z),
        DVec3::new(3.0, 2.0, 3.0),
    );
}

fn rotated(degrees: DVec3, p: DVec3) -> DVec3 {
    let placement = Placement {
        rotate_degrees: degrees,
        ..Placement::default()
    };
    placement.to_affine().transform_point3(p)
}

#[test]
fn rotation_about_x_takes_y_to_z() {
    assert_close(rotated(DVec3::new(90.0, 0.0, 0.0), DVec3::Y), DVec3::Z);
}

#[test]
fn rotation_about_y_takes_z_to_x() {
    assert_close(rotated(DVec3::new(0.0, 90.0, 0.0), DVec3::Z), DVec3::X);
    assert_close(rotated(DVec3::new(0.0, 90.0, 0.0), DVec3::X), DVec3::NEG_Z);
}

#[test]
fn rotation_about_z_takes_x_to_y() {
    assert_close(rotated(DVec3::new(0.0, 0.0, 90.0), DVec3::X), DVec3::Y);
}

#[test]
fn rotations_apply_x_first() {
    // x first: Rx(90°)·(0, 0, 1) = (0, -1, 0), then Rz(90°) gives (1, 0, 0).
    // (z first would give Rx(90°)·Rz(90°)·(0, 0, 1) = (0, -1, 0).)
    assert_close(rotated(DVec3::new(90.0, 0.0, 90.0), DVec3::Z), DVec3::X);
    // All three: Rx(90°)·(1, 1, 0) = (1, 0, 1); Ry(90°): (x, z) -> (z, -x) gives (1, 0, -1);
    // Rz(90°): (x, y) -> (-y, x) gives (0, 1, -1).
    assert_close(
        rotated(DVec3::new(90.0, 90.0, 90.0), DVec3::new(1.0, 1.0, 0.0)),
        DVec3::new(0.0, 1.0, -1.0),
    );
}

#[test]
fn scale_applies_before_rotation_and_translation() {
    let placement = Placement {
        translate: DVec3::new(0.0, 0.0, 10.0),
        rotate_degrees: DVec3::new(0.0, 0.0, 90.0),
        scale: 3.0,
        origin: DVec3::ZERO,
    };
    // (1, 0, 0) -> scaled (3, 0, 0) -> rotated (0, 3, 0) -> moved (0, 3, 10).
    assert_close(
        placement.to_affine().transform_point3(DVec3::X),
        DVec3::new(0.0, 3.0, 10.0),
    );
}

#[test]
fn a_mesh_used_twice_is_loaded_once() {
    let text = MINIMAL.replace(
        "objects: []",
        r#"materials: {"m": ()},
        objects: [Mesh(path: "meshes/blob.obj", material: "m"), Mesh(path: "meshes/blob.obj", material: "m")]"#,
    );
    let scene = load_with_blob(&text);
    let (Shape::Mesh(a), Shape::Mesh(b)) = (&scene.objects[0].shape, &scene.objects[1].shape)
    else {
        panic!("not meshes")
    };
    assert!(Arc::ptr_eq(a, b));
}

#[test]
fn meshes_resolve_relative_to_the_origin_given_to_parse() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("meshes")).unwrap();
    std::fs::write(dir.path().join("meshes/blob.obj"), BLOB).unwrap();
    let text = MINIMAL.replace(
        "objects: []",
        r#"materials: {"m": ()}, objects: [Mesh(path: "meshes/blob.obj", material: "m")]"#,
    );
    let scene = parse(&text, &dir.path().join("not-written.ron")).unwrap();
    assert_eq!(scene.objects[0].shape, Shape::Mesh(Arc::new(blob())));
}

#[test]
fn spawn_makes_one_entity_per_object_and_light() {
    let scene = load_with_blob(&CONTRACT.replace("Sphere(center", "Sphere(name: \"ball\", center"));
    let mut world = World::new();
    scene.spawn(&mut world);

    assert_eq!(*world.resource::<Camera>(), scene.camera);
    assert_eq!(world.resource::<Ambient>().0, DVec3::splat(0.1));
    assert_eq!(world.resource::<Background>().0, DVec3::ZERO);

    let objects: Vec<(Shape, SurfaceMaterial)> = world
        .query::<(&Shape, &SurfaceMaterial)>()
        .iter(&world)
        .map(|(s, m)| (s.clone(), m.clone()))
        .collect();
    assert_eq!(objects.len(), 4);
    assert!(objects.iter().all(|(_, m)| m.name == "red"));
    let placed: Vec<&Shape> = world
        .query::<(&Shape, &Placement)>()
        .iter(&world)
        .map(|(s, _)| s)
        .collect();
    assert_eq!(placed.len(), 1);
    assert!(matches!(placed[0], Shape::Mesh(_)));
    let labels: Vec<(Label, bool)> = world
        .query::<(&Label, Option<&Shape>)>()
        .iter(&world)
        .map(|(l, s)| (l.clone(), s.is_some()))
        .collect();
    assert_eq!(labels, vec![(Label("ball".to_string()), true)]);

    assert_eq!(world.query::<&DirectionalLight>().iter(&world).count(), 1);
    assert_eq!(world.query::<&PointLight>().iter(&world).count(), 1);
    assert_eq!(world.query::<&SpotLight>().iter(&world).count(), 1);
    // Objects and lights are separate entities.
    assert_eq!(
        world
            .query::<(&Shape, &DirectionalLight)>()
            .iter(&world)
            .count(),
        0
    );
    assert_eq!(
        world.query::<(&Shape, &PointLight)>().iter(&world).count(),
        0
    );
    assert_eq!(
        world.query::<(&Shape, &SpotLight)>().iter(&world).count(),
        0
    );
}

#[test]
fn light_entities_carry_labels() {
    let world = common::parse_text(common::GOOD).unwrap().to_world();
    let mut world = world;
    let named: Vec<(DirectionalLight, Label)> = world
        .query::<(&DirectionalLight, &Label)>()
        .iter(&world)
        .map(|(l, n)| (*l, n.clone()))
        .collect();
    assert_eq!(named.len(), 1);
    assert_eq!(named[0].1, Label("sun".to_string()));
    assert_eq!(named[0].0 .0.direction, DVec3::NEG_Y);
}

#[test]
fn to_world_equals_spawn_into_a_new_world() {
    let scene = common::parse_text(common::GOOD).unwrap();
    let mut a = scene.to_world();
    let mut b = World::new();
    scene.spawn(&mut b);
    let count = |w: &mut World| w.query::<&Shape>().iter(w).count();
    assert_eq!(count(&mut a), 3);
    assert_eq!(count(&mut a), count(&mut b));
}

#[test]
fn saved_scenes_read_back_the_same() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("meshes")).unwrap();
    std::fs::write(dir.path().join("meshes/blob.obj"), BLOB).unwrap();
    let text = CONTRACT.replace(
        r#"Mesh(path: "meshes/blob.obj", material: "red")"#,
        r#"Mesh(name: "m", path: "meshes/blob.obj", material: "red", transform: (rotate: (10, 20, 30), scale: 0.5))"#,
    );
    let file = format::from_str(&text).unwrap();
    let saved = format::to_string(&file).unwrap();
    assert!(saved.starts_with("Scene("), "{saved}");
    assert_eq!(format::from_str(&saved).unwrap(), file);
    let origin = dir.path().join("scene.ron");
    assert_eq!(
        parse(&saved, &origin).unwrap(),
        parse(&text, &origin).unwrap()
    );
}

#[test]
fn saving_leaves_defaults_out() {
    let file = format::from_str(MINIMAL).unwrap();
    let saved = format::to_string(&file).unwrap();
    for absent in ["up", "background", "ambient", "materials", "lights"] {
        assert!(!saved.contains(absent), "{absent} in {saved}");
    }
}

#[test]
fn scenes_built_in_memory_are_checked_too() {
    let mut file = format::from_str(MINIMAL).unwrap();
    file.objects.push(format::Object::Sphere {
        name: Some("s".to_string()),
        center: (0.0, 0.0, 0.0),
        radius: 1.0,
        material: "nothing".to_string(),
        matrix: None,
    });
    let e = lumen_scene::check(&file, Path::new("memory.ron")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "memory.ron: objects[0] (Sphere \"s\"): material \"nothing\" is not defined in materials (the scene defines none)"
    );
}
