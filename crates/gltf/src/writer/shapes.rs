//! lumen's shapes as triangle meshes: spheres tessellated, planes as a finite square,
//! triangles as one-face meshes; and node transforms as glTF's translation, rotation, scale.

use glam::{DAffine3, DMat3, DQuat, DVec3};

/// A triangle mesh in f32, as glTF stores it.
pub(crate) struct Tessellated {
    pub positions: Vec<[f32; 3]>,
    pub normals: Option<Vec<[f32; 3]>>,
    pub faces: Vec<[u32; 3]>,
}

/// A UV sphere: `SPHERE_SEGMENTS.0` slices around the axis, `SPHERE_SEGMENTS.1` stacks from
/// pole to pole, vertices on the sphere (so the mesh lies inside it), radial normals.
pub(crate) fn sphere(center: DVec3, radius: f64, (slices, stacks): (u32, u32)) -> Tessellated {
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    for j in 0..=stacks {
        let theta = std::f64::consts::PI * j as f64 / stacks as f64;
        for i in 0..=slices {
            let phi = std::f64::consts::TAU * i as f64 / slices as f64;
            let n = DVec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                -theta.sin() * phi.sin(),
            );
            positions.push((center + n * radius).as_vec3().to_array());
            normals.push(n.as_vec3().to_array());
        }
    }
    let row = slices + 1;
    let mut faces = Vec::new();
    for j in 0..stacks {
        for i in 0..slices {
            let (a, b) = (j * row + i, j * row + i + 1);
            let (c, d) = (a + row, b + row);
            // Counter-clockwise seen from outside; the poles' degenerate halves are left out.
            if j != 0 {
                faces.push([a, c, b]);
            }
            if j != stacks - 1 {
                faces.push([b, c, d]);
            }
        }
    }
    Tessellated {
        positions,
        normals: Some(normals),
        faces,
    }
}

/// A square of half side `half` on the plane through `point` with unit `normal`, centred on
/// `centre`'s projection onto the plane.
pub(crate) fn plane(point: DVec3, normal: DVec3, centre: DVec3, half: f64) -> Tessellated {
    let c = centre - normal * (centre - point).dot(normal);
    let u = normal.any_orthonormal_vector();
    let v = normal.cross(u);
    let corners = [
        c - u * half - v * half,
        c + u * half - v * half,
        c + u * half + v * half,
        c - u * half + v * half,
    ];
    let n = normal.as_vec3().to_array();
    Tessellated {
        positions: corners.iter().map(|p| p.as_vec3().to_array()).collect(),
        normals: Some(vec![n; 4]),
        faces: vec![[0, 1, 2], [0, 2, 3]],
    }
}

/// `world` as glTF's translation, rotation and scale, when it is one (orthogonal columns);
/// `None` for a shear, which the caller bakes into the vertices.
pub(crate) fn trs(world: &DAffine3) -> Option<([f64; 3], [f64; 4], [f64; 3])> {
    let m = world.matrix3;
    let cols = [m.x_axis, m.y_axis, m.z_axis];
    let mut scale = cols.map(|c| c.length());
    if scale.iter().any(|&s| s.is_nan() || s <= 0.0) {
        return None;
    }
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        if cols[i].dot(cols[j]).abs() > 1e-9 * scale[i] * scale[j] {
            return None;
        }
    }
    if m.determinant() < 0.0 {
        scale[0] = -scale[0];
    }
    let r = DMat3::from_cols(cols[0] / scale[0], cols[1] / scale[1], cols[2] / scale[2]);
    let q = DQuat::from_mat3(&r).normalize();
    Some((world.translation.to_array(), q.to_array(), scale))
}

/// The rotation taking −Z to `forward` and +Y to (the part of `up` orthogonal to it): how
/// glTF orients cameras and lights.
pub(crate) fn looking(forward: DVec3, up: DVec3) -> DQuat {
    let w = -forward.normalize();
    let mut u = up.cross(w);
    if u.length_squared() < 1e-24 {
        u = w.any_orthonormal_vector();
    }
    let u = u.normalize();
    let v = w.cross(u);
    DQuat::from_mat3(&DMat3::from_cols(u, v, w)).normalize()
}

/// `mesh` with `world` applied to its vertices (normals by the inverse transpose).
pub(crate) fn bake(mesh: Tessellated, world: &DAffine3) -> Tessellated {
    let normal_matrix = world.matrix3.inverse().transpose();
    let to = |p: &[f32; 3]| {
        world
            .transform_point3(DVec3::from(glam::Vec3::from(*p)))
            .as_vec3()
            .to_array()
    };
    let turn = |n: &[f32; 3]| {
        (normal_matrix * DVec3::from(glam::Vec3::from(*n)))
            .normalize_or_zero()
            .as_vec3()
            .to_array()
    };
    Tessellated {
        positions: mesh.positions.iter().map(to).collect(),
        normals: mesh.normals.map(|n| n.iter().map(turn).collect()),
        faces: mesh.faces,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sphere_mesh_lies_on_the_sphere_and_faces_outwards() {
        let c = DVec3::new(1.0, 2.0, 3.0);
        let s = sphere(c, 2.0, (16, 8));
        for p in &s.positions {
            let d = DVec3::from(glam::Vec3::from(*p)) - c;
            assert!((d.length() - 2.0).abs() < 1e-5);
        }
        // 16 slices x 8 stacks, less one triangle per slice at each pole.
        assert_eq!(s.faces.len(), 16 * 8 * 2 - 2 * 16);
        for f in &s.faces {
            let [a, b, d] = f.map(|i| DVec3::from(glam::Vec3::from(s.positions[i as usize])));
            let n = (b - a).cross(d - a);
            assert!(n.dot((a + b + d) / 3.0 - c) > 0.0, "inward face {f:?}");
        }
    }

    #[test]
    fn trs_recomposes_and_refuses_shear() {
        let q = DQuat::from_rotation_y(0.7) * DQuat::from_rotation_x(-0.3);
        let m = DAffine3::from_scale_rotation_translation(DVec3::new(2.0, 0.5, -3.0), q, DVec3::X);
        let (t, r, s) = trs(&m).unwrap();
        let back = DAffine3::from_scale_rotation_translation(
            DVec3::from(s),
            DQuat::from_array(r),
            DVec3::from(t),
        );
        assert!(back.abs_diff_eq(m, 1e-12), "{back:?} against {m:?}");
        let shear = DAffine3::from_cols(DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Z, DVec3::ZERO);
        assert!(trs(&shear).is_none());
    }

    #[test]
    fn looking_maps_minus_z_and_y() {
        let f = DVec3::new(1.0, -1.0, -0.5);
        let q = looking(f, DVec3::Y);
        assert!((q * DVec3::NEG_Z).abs_diff_eq(f.normalize(), 1e-12));
        let up = q * DVec3::Y;
        assert!(up.dot(f).abs() < 1e-12 && up.y > 0.0);
    }
}
