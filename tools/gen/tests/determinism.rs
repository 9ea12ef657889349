//! Generators are deterministic: same parameters and seed, same bytes.

use std::path::Path;

use lumen_tools::{light_grid, sphere_field, to_ron, LightGrid, SphereField};

#[test]
fn sphere_fields_repeat_byte_for_byte_and_depend_on_the_seed() {
    let p = SphereField {
        count: 200,
        seed: 42,
        ..SphereField::default()
    };
    let a = to_ron(&sphere_field(&p));
    let b = to_ron(&sphere_field(&p));
    assert_eq!(a, b);
    let other = to_ron(&sphere_field(&SphereField {
        seed: 43,
        ..p.clone()
    }));
    assert_ne!(a, other);
    let desc = lumen_scene::parse(&a, Path::new("field.ron")).unwrap();
    // The floor plus at most `count` spheres (a crowded floor may refuse some).
    assert!(
        desc.objects.len() > 100 && desc.objects.len() <= 201,
        "{}",
        desc.objects.len()
    );
    assert_eq!(desc.materials.len(), 1 + 8);
}

#[test]
fn light_grids_have_every_light_and_repeat() {
    let p = LightGrid {
        nx: 3,
        nz: 5,
        seed: 9,
        ..LightGrid::default()
    };
    let a = to_ron(&light_grid(&p));
    assert_eq!(a, to_ron(&light_grid(&p)));
    assert_ne!(
        a,
        to_ron(&light_grid(&LightGrid {
            seed: 10,
            ..p.clone()
        }))
    );
    let desc = lumen_scene::parse(&a, Path::new("grid.ron")).unwrap();
    assert_eq!(desc.lights.len(), 15);
    assert_eq!(desc.lights[14].name.as_deref(), Some("light_2_4"));
    // Grid corners: x = ±2 (3 lights, spacing 2), z = ±4 (5 lights).
    let lumen_shading::double::Light::Point(first) = desc.lights[0].light else {
        panic!()
    };
    assert_eq!(first.position, glam::DVec3::new(-2.0, 3.0, -4.0));
}
