//! Indexed triangle meshes.

use glam::Vec3;

use crate::single::Triangle;

/// An indexed triangle mesh in its own (object) space.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleMesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Per-vertex normals, index-aligned with `positions` (same length) when present.
    pub normals: Option<Vec<Vec3>>,
    /// Faces, three indices into `positions` each.
    pub indices: Vec<[u32; 3]>,
}

/// What is wrong with a [`TriangleMesh`].
#[derive(thiserror::Error, Debug, Clone, PartialEq)]
pub enum MeshError {
    /// A face index is not a valid vertex index.
    #[error("face {face} refers to vertex {index} but the mesh has {vertex_count} vertices")]
    IndexOutOfRange {
        /// The face.
        face: usize,
        /// The offending index.
        index: u32,
        /// `positions.len()`.
        vertex_count: usize,
    },
    /// A position has a NaN or infinite coordinate.
    #[error("vertex {vertex} has a non-finite position {position}")]
    NonFinitePosition {
        /// The vertex.
        vertex: usize,
        /// Its position.
        position: Vec3,
    },
    /// `normals` and `positions` differ in length.
    #[error(
        "the mesh has {normals} normals for {positions} vertices (they must be index-aligned)"
    )]
    NormalCountMismatch {
        /// `normals.len()`.
        normals: usize,
        /// `positions.len()`.
        positions: usize,
    },
    /// A normal has a NaN or infinite coordinate.
    #[error("vertex {vertex} has a non-finite normal {normal}")]
    NonFiniteNormal {
        /// The vertex.
        vertex: usize,
        /// Its normal.
        normal: Vec3,
    },
}

impl TriangleMesh {
    /// Number of faces.
    pub fn triangle_count(&self) -> usize {
        self.indices.len()
    }

    /// Face `i` in object space, with its vertex normals if the mesh has them.
    ///
    /// # Panics
    /// If `i` is out of range or the face refers to a missing vertex (see [`TriangleMesh::validate`]).
    pub fn triangle(&self, i: usize) -> Triangle {
        let [a, b, c] = self.indices[i].map(|k| k as usize);
        let v = [self.positions[a], self.positions[b], self.positions[c]];
        let normals = self.normals.as_ref().map(|n| [n[a], n[b], n[c]]);
        Triangle { v, normals }
    }

    /// Checks indices in range, finite coordinates and the normals' length.
    ///
    /// Degenerate (zero-area) faces are not errors: the geometry keeps them but never hits them.
    pub fn validate(&self) -> Result<(), MeshError> {
        if let Some(n) = &self.normals {
            if n.len() != self.positions.len() {
                return Err(MeshError::NormalCountMismatch {
                    normals: n.len(),
                    positions: self.positions.len(),
                });
            }
            if let Some((vertex, &normal)) = n.iter().enumerate().find(|(_, n)| !n.is_finite()) {
                return Err(MeshError::NonFiniteNormal { vertex, normal });
            }
        }
        if let Some((vertex, &position)) = self
            .positions
            .iter()
            .enumerate()
            .find(|(_, p)| !p.is_finite())
        {
            return Err(MeshError::NonFinitePosition { vertex, position });
        }
        let vertex_count = self.positions.len();
        for (face, idx) in self.indices.iter().enumerate() {
            if let Some(&index) = idx.iter().find(|&&k| k as usize >= vertex_count) {
                return Err(MeshError::IndexOutOfRange {
                    face,
                    index,
                    vertex_count,
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad() -> TriangleMesh {
        TriangleMesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
            normals: None,
            indices: vec![[0, 1, 2], [0, 2, 3]],
        }
    }

    #[test]
    fn valid_mesh_and_triangle_access() {
        let m = quad();
        assert_eq!(m.validate(), Ok(()));
        assert_eq!(m.triangle_count(), 2);
        assert_eq!(
            m.triangle(1).v,
            [Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0), Vec3::Y]
        );
        assert_eq!(m.triangle(1).normals, None);
        let mut m = m;
        m.normals = Some(vec![Vec3::Z; 4]);
        assert_eq!(m.triangle(0).normals, Some([Vec3::Z; 3]));
    }

    #[test]
    fn errors_have_clear_messages() {
        let mut m = quad();
        m.indices.push([0, 1, 7]);
        let e = m.validate().unwrap_err();
        assert_eq!(
            e.to_string(),
            "face 2 refers to vertex 7 but the mesh has 4 vertices"
        );

        let mut m = quad();
        m.positions[2].y = f32::NAN;
        assert!(matches!(
            m.validate(),
            Err(MeshError::NonFinitePosition { vertex: 2, .. })
        ));

        let mut m = quad();
        m.normals = Some(vec![Vec3::Z; 3]);
        assert_eq!(
            m.validate().unwrap_err().to_string(),
            "the mesh has 3 normals for 4 vertices (they must be index-aligned)"
        );

        let mut m = quad();
        m.normals = Some(vec![Vec3::Z, Vec3::Z, Vec3::INFINITY, Vec3::Z]);
        assert!(matches!(
            m.validate(),
            Err(MeshError::NonFiniteNormal { vertex: 2, .. })
        ));
    }
}
