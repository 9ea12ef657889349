//! Meshes whose own coordinates are large: their vertices are read again in f64 and stored
//! relative to an origin near the mesh, so that f32 keeps their shape.
//!
//! The OBJ reader stores vertices in f32, which is exact enough for a mesh modelled around
//! its own origin. A mesh written in large coordinates (a survey, a CAD part placed in a
//! building's frame) loses its shape in f32: at 1e6 the spacing of f32 is 0.06. Such a mesh
//! is detected after the ordinary read, from its f32 box, and only then its `v` lines are read
//! again in f64, so ordinary meshes cost nothing and keep their exact f32 values.

use std::path::Path;

use glam::DVec3;
use lumen_geometry::TriangleMesh;

use crate::obj::{self, ObjError};

/// A mesh is recentred when its distance from its own origin exceeds this many times its size.
const FAR: f32 = 4.0;

/// Reads the OBJ file at `path` like [`obj::load`]; a mesh written in large coordinates
/// then has its vertices read again in f64 and stored relative to an origin near it, which is
/// returned with the mesh (zero for every other mesh).
pub(crate) fn load(path: &Path, max_triangles: usize) -> Result<(TriangleMesh, DVec3), ObjError> {
    let mut mesh = obj::load(path, max_triangles)?;
    if !is_far(&mesh) {
        return Ok((mesh, DVec3::ZERO));
    }
    // The file was just read whole within the limit; if it cannot be read again the mesh
    // stays as it was read.
    let origin = match crate::files::read_limited(path, obj::MAX_MESH_BYTES) {
        Ok(text) => recentre(&text, &mut mesh),
        Err(_) => DVec3::ZERO,
    };
    Ok((mesh, origin))
}

/// The mesh a scene holds as `data`, in f32 like an OBJ file's: far from its own origin (by
/// the same rule), its vertices are stored relative to the centre of its box, which is
/// returned (zero otherwise, and the values are then the f64 ones rounded once).
pub(crate) fn inline(data: &crate::format::MeshData) -> (TriangleMesh, DVec3) {
    // No f64 copy of the positions: a large one freed here would leave glibc's heap grown
    // (its mmap threshold rises to that size) for the rest of the run.
    let exact = || data.positions.iter().map(|&p| DVec3::from(p));
    let origin = match bounds_f64(exact()) {
        Some((lo, hi))
            if lo.abs().max(hi.abs()).max_element() > FAR as f64 * (hi - lo).max_element() =>
        {
            (lo + hi) * 0.5
        }
        _ => DVec3::ZERO,
    };
    let positions = exact().map(|p| (p - origin).as_vec3()).collect();
    let normals = (!data.normals.is_empty()).then(|| {
        data.normals
            .iter()
            .map(|&n| DVec3::from(n).as_vec3())
            .collect()
    });
    let indices = data.faces.iter().map(|&(a, b, c)| [a, b, c]).collect();
    let mesh = TriangleMesh {
        positions,
        normals,
        indices,
    };
    (mesh, origin)
}

fn bounds_f64(mut positions: impl Iterator<Item = DVec3>) -> Option<(DVec3, DVec3)> {
    let first = positions.next()?;
    Some(positions.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p))))
}

/// True when the mesh lies further from its own origin than [`FAR`] times its size.
fn is_far(mesh: &TriangleMesh) -> bool {
    bounds(&mesh.positions).is_some_and(|(lo, hi)| {
        let size = (hi - lo).max_element();
        lo.abs().max(hi.abs()).max_element() > FAR * size
    })
}

/// Makes `mesh`'s vertices relative to an origin near the mesh when its coordinates are large
/// for its size, reading them again in f64 from `text` (the OBJ file the mesh was read from);
/// returns that origin (zero when the mesh is left as it is).
fn recentre(text: &[u8], mesh: &mut TriangleMesh) -> DVec3 {
    let Some((lo, hi)) = bounds(&mesh.positions) else {
        return DVec3::ZERO;
    };
    if !is_far(mesh) {
        return DVec3::ZERO;
    }
    let Some(exact) = positions_f64(text, mesh.positions.len()) else {
        return DVec3::ZERO;
    };
    let origin = ((lo + hi) * 0.5).as_dvec3();
    for (p, e) in mesh.positions.iter_mut().zip(&exact) {
        *p = (*e - origin).as_vec3();
    }
    origin
}

fn bounds(positions: &[glam::Vec3]) -> Option<(glam::Vec3, glam::Vec3)> {
    let first = *positions.first()?;
    Some(
        positions
            .iter()
            .fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p))),
    )
}

/// The `v` lines of `text` in f64, or `None` unless there are exactly `count` of them and each
/// reads as the OBJ reader reads it (`x y z`, `x y z w` or `x y z r g b`).
fn positions_f64(text: &[u8], count: usize) -> Option<Vec<DVec3>> {
    let mut out = Vec::with_capacity(count);
    for line in text.split(|&b| b == b'\n') {
        let mut words = line
            .split(|b| matches!(b, b' ' | b'\t' | b'\r' | b'\x0b' | b'\x0c'))
            .filter(|w| !w.is_empty());
        if words.next() != Some(b"v") {
            continue;
        }
        let numbers: Vec<f64> = words.map(number).collect::<Option<_>>()?;
        let p = match numbers.as_slice() {
            [x, y, z] | [x, y, z, _, _, _] => DVec3::new(*x, *y, *z),
            [x, y, z, w] if *w != 0.0 => DVec3::new(*x, *y, *z) / *w,
            _ => return None,
        };
        out.push(p);
    }
    (out.len() == count && out.iter().all(|p| p.is_finite())).then_some(out)
}

fn number(word: &[u8]) -> Option<f64> {
    std::str::from_utf8(word).ok()?.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mesh_of(text: &str) -> TriangleMesh {
        crate::obj::parse(text.as_bytes(), std::path::Path::new("t.obj"), 10).expect("valid")
    }

    #[test]
    fn a_mesh_around_its_origin_is_left_exactly_as_read() {
        let text = "v -1 0 0\nv 1 0 0\nv 0 1.5 0\nf 1 2 3\n";
        let mut mesh = mesh_of(text);
        let before = mesh.clone();
        assert_eq!(recentre(text.as_bytes(), &mut mesh), DVec3::ZERO);
        assert_eq!(mesh, before);
    }

    #[test]
    fn a_far_mesh_keeps_its_decimal_coordinates_relative_to_its_centre() {
        // At 1e6 f32 is 0.0625 apart: 1000000.3 reads as 1000000.25 in f32.
        let text = "v 1000000.3 2000000.1 -3000000.7\nv 1000001.3 2000000.1 -3000000.7\n\
                    v 1000000.3 2000001.1 -3000000.2\nf 1 2 3\n";
        let mut mesh = mesh_of(text);
        let origin = recentre(text.as_bytes(), &mut mesh);
        assert_ne!(origin, DVec3::ZERO);
        let exact = [
            DVec3::new(1000000.3, 2000000.1, -3000000.7),
            DVec3::new(1000001.3, 2000000.1, -3000000.7),
            DVec3::new(1000000.3, 2000001.1, -3000000.2),
        ];
        for (p, e) in mesh.positions.iter().zip(exact) {
            // Within f32 rounding of a coordinate of size 1, not of size 1e6.
            assert!(
                (origin + p.as_dvec3() - e).abs().max_element() < 1e-6,
                "{p} {e}"
            );
        }
    }

    #[test]
    fn homogeneous_and_coloured_vertices_read_as_the_reader_reads_them() {
        let text = "v 2000000 0 0 2\nv 1000001 0 0 0.5 0.5 0.5\nv 1000000 1 0\nf 1 2 3\n";
        let mut mesh = mesh_of(text);
        let origin = recentre(text.as_bytes(), &mut mesh);
        let got: Vec<DVec3> = mesh
            .positions
            .iter()
            .map(|p| origin + p.as_dvec3())
            .collect();
        assert_eq!(got[0], DVec3::new(1e6, 0.0, 0.0));
        assert_eq!(got[1], DVec3::new(1000001.0, 0.0, 0.0));
        assert_eq!(got[2], DVec3::new(1e6, 1.0, 0.0));
    }
}
