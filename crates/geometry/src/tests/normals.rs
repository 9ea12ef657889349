//! Vertex normals after the builder shares them per vertex: meshes with and without normals in
//! any order, stand-alone triangles with normals, and spheres beside them.

use glam::{Affine3A, Vec3};

use crate::{GeometryBuilder, Ray, Sphere, Triangle, TriangleMesh};

/// A unit quad in z = 0 (two faces), with all vertex normals `n` if given.
fn quad(x: f32, n: Option<Vec3>) -> TriangleMesh {
    TriangleMesh {
        positions: vec![
            Vec3::new(x, 0.0, 0.0),
            Vec3::new(x + 1.0, 0.0, 0.0),
            Vec3::new(x + 1.0, 1.0, 0.0),
            Vec3::new(x, 1.0, 0.0),
        ],
        normals: n.map(|n| vec![n; 4]),
        indices: vec![[0, 1, 2], [0, 2, 3]],
    }
}

/// The shading normal seen straight down at `(x, y)`.
fn normal_at(g: &crate::Geometry, x: f32, y: f32) -> Vec3 {
    let hit = g
        .intersect(&Ray::new(Vec3::new(x, y, 5.0), Vec3::NEG_Z))
        .expect("hit");
    hit.normal
}

#[test]
fn meshes_with_and_without_normals_in_any_order() {
    let tilted = Vec3::new(1.0, 0.0, 1.0).normalize();
    let other = Vec3::new(0.0, 1.0, 1.0).normalize();
    for order in [[0, 1, 2], [1, 0, 2], [2, 1, 0], [1, 2, 0]] {
        let meshes = [
            quad(0.0, None),
            quad(2.0, Some(tilted)),
            quad(4.0, Some(other)),
        ];
        let mut b = GeometryBuilder::new();
        for k in order {
            b.mesh(&meshes[k], Affine3A::IDENTITY);
        }
        // A stand-alone triangle with its own normals, and a sphere, after the meshes.
        let own = Vec3::new(-1.0, 0.0, 1.0).normalize();
        b.triangle(Triangle::with_normals(
            [
                Vec3::new(6.0, 0.0, 0.0),
                Vec3::new(7.0, 0.0, 0.0),
                Vec3::new(6.0, 1.0, 0.0),
            ],
            [own; 3],
        ));
        b.sphere(Sphere {
            center: Vec3::new(9.0, 0.5, 0.0),
            radius: 0.5,
        });
        let g = b.build();
        // No normals: the face normal, +z for these counter-clockwise faces.
        assert_eq!(normal_at(&g, 0.25, 0.75), Vec3::Z, "order {order:?}");
        assert!(
            (normal_at(&g, 2.75, 0.25) - tilted).length() < 1e-6,
            "order {order:?}"
        );
        assert!(
            (normal_at(&g, 4.5, 0.5) - other).length() < 1e-6,
            "order {order:?}"
        );
        assert!(
            (normal_at(&g, 6.2, 0.2) - own).length() < 1e-6,
            "order {order:?}"
        );
        // The sphere's top: its own normal, untouched by the normal table.
        assert!(
            (normal_at(&g, 9.0, 0.5) - Vec3::Z).length() < 1e-6,
            "order {order:?}"
        );
    }
}

/// Placing a mesh twice shares nothing between the copies: each gets its own vertices and
/// normals, transformed by its own map.
#[test]
fn the_same_mesh_placed_twice() {
    let n = Vec3::new(1.0, 0.0, 1.0).normalize();
    let m = quad(0.0, Some(n));
    let mut b = GeometryBuilder::new();
    let first = b.mesh(&m, Affine3A::IDENTITY);
    // Mirrored in x and moved: the normal mirrors too, and the winding is swapped so that
    // the face normal still agrees with it.
    let second = b.mesh(
        &m,
        Affine3A::from_translation(Vec3::new(5.0, 0.0, 0.0))
            * Affine3A::from_scale(Vec3::new(-1.0, 1.0, 1.0)),
    );
    assert_eq!((first, second), (0..2, 2..4));
    let g = b.build();
    assert!((normal_at(&g, 0.5, 0.5) - n).length() < 1e-6);
    let mirrored = Vec3::new(-n.x, n.y, n.z);
    assert!((normal_at(&g, 4.5, 0.5) - mirrored).length() < 1e-6);
}
