//! Mesh primitives as lumen meshes: triangle lists, strips and fans, indexed or not, with
//! their vertex normals where given; one shared [`MeshData`] per `(mesh, primitive)`.

use std::sync::Arc;

use gltf::mesh::Mode;
use lumen_scene::format::{MeshData, Triple};

use crate::accessor::{read_indices, read_vec3, Buffers, Indices};
use crate::ErrorKind;

/// How many vertices and triangles may still be read: a file whose primitives all name one
/// huge accessor must not read it a thousand times.
pub(crate) struct Budget {
    pub vertices: usize,
    pub triangles: usize,
}

impl Budget {
    pub fn new() -> Budget {
        Budget {
            vertices: 3 * lumen_scene::MAX_TRIANGLES,
            triangles: lumen_scene::MAX_TRIANGLES,
        }
    }
}

/// Why a primitive was refused: its data is malformed ([`ErrorKind::Data`]), or more than a
/// scene may hold ([`ErrorKind::TooLarge`]).
#[derive(Debug)]
pub(crate) struct Refused {
    pub kind: ErrorKind,
    pub message: String,
}

impl From<String> for Refused {
    fn from(message: String) -> Refused {
        Refused {
            kind: ErrorKind::Data,
            message,
        }
    }
}

/// What a primitive gave.
pub(crate) enum Primitive {
    /// Its triangles, and a note on what was left out (a normal accessor, say).
    Mesh(Arc<MeshData>, Option<String>),
    /// Points or lines: nothing lumen can render (the message says which).
    Skipped(String),
}

/// Reads the primitive `p` of a mesh; `who` names it in messages.
pub(crate) fn primitive(
    p: &gltf::Primitive,
    buffers: &Buffers,
    budget: &mut Budget,
    who: &str,
) -> Result<Primitive, Refused> {
    let mode = p.mode();
    if matches!(
        mode,
        Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip
    ) {
        return Ok(Primitive::Skipped(format!(
            "{mode:?} are outside lumen's model (skipped)"
        )));
    }
    let position = p
        .get(&gltf::Semantic::Positions)
        .ok_or_else(|| format!("{who}: has no POSITION attribute"))?;
    take(&mut budget.vertices, position.count(), who, "vertices")?;
    let positions = read_vec3(&position, buffers).map_err(|e| format!("{who}: POSITION {e}"))?;
    if let Some(k) = positions
        .iter()
        .position(|&(x, y, z)| !(x.is_finite() && y.is_finite() && z.is_finite()))
    {
        let (x, y, z) = positions[k];
        return Err(format!(
            "{who}: POSITION accessors[{}] has a non-finite vertex {k}: ({x}, {y}, {z})",
            position.index()
        )
        .into());
    }
    let indices = match p.indices() {
        Some(a) => {
            take(&mut budget.vertices, a.count(), who, "indices")?;
            let indices = read_indices(&a, buffers).map_err(|e| format!("{who}: indices {e}"))?;
            Some((a.index(), indices))
        }
        None => None,
    };
    let faces = match &indices {
        Some((index, source)) => {
            let view = &source.indices();
            let faces = triangles(mode, &Corners::Indexed(view), budget, who)?;
            let n = positions.len() as u32;
            if let Some(k) = (0..view.len()).find(|&k| view.at(k) >= n) {
                return Err(format!(
                    "{who}: indices accessors[{index}] element {k} is {} but there are {n} vertices",
                    view.at(k)
                )
                .into());
            }
            faces
        }
        None => triangles(mode, &Corners::Sequential(positions.len()), budget, who)?,
    };
    let (normals, note) = normals(p, buffers, positions.len(), who)?;
    let data = MeshData {
        positions,
        normals,
        faces,
    };
    Ok(Primitive::Mesh(Arc::new(data), note))
}

fn take(left: &mut usize, n: usize, who: &str, what: &str) -> Result<(), Refused> {
    *left = left.checked_sub(n).ok_or_else(|| Refused {
        kind: ErrorKind::TooLarge,
        message: format!("{who}: {n} {what} would exceed what a scene may hold (at most {} triangles, {} vertices and indices in all)",
            lumen_scene::MAX_TRIANGLES, 3 * lumen_scene::MAX_TRIANGLES),
    })?;
    Ok(())
}

/// The vertex of each corner: an index list, or `0..n` for a primitive without indices.
enum Corners<'v, 'b> {
    Indexed(&'v Indices<'b>),
    Sequential(usize),
}

impl Corners<'_, '_> {
    fn len(&self) -> usize {
        match self {
            Corners::Indexed(i) => i.len(),
            Corners::Sequential(n) => *n,
        }
    }

    fn at(&self, k: usize) -> u32 {
        match self {
            Corners::Indexed(i) => i.at(k),
            // A vertex count fits u32: it was bounded by the triangle budget.
            Corners::Sequential(_) => k as u32,
        }
    }
}

/// The triangles of a list, strip or fan (the specification's vertex orders, which keep
/// every triangle counter-clockwise).
fn triangles(
    mode: Mode,
    c: &Corners,
    budget: &mut Budget,
    who: &str,
) -> Result<Vec<(u32, u32, u32)>, Refused> {
    let n = c.len();
    let count = match mode {
        Mode::Triangles => n / 3,
        _ => n.saturating_sub(2),
    };
    take(&mut budget.triangles, count, who, "triangles")?;
    let mut faces = crate::accessor::mesh_vec(count);
    match mode {
        Mode::Triangles => {
            faces.extend((0..count).map(|t| (c.at(3 * t), c.at(3 * t + 1), c.at(3 * t + 2))))
        }
        Mode::TriangleStrip => faces.extend((0..count).map(|i| {
            let odd = i % 2;
            (c.at(i), c.at(i + 1 + odd), c.at(i + 2 - odd))
        })),
        _ => faces.extend((0..count).map(|i| (c.at(i + 1), c.at(i + 2), c.at(0)))),
    }
    Ok(faces)
}

/// The primitive's vertex normals, or none (faces then use their flat normal) with a note
/// when the file's normals cannot be used.
fn normals(
    p: &gltf::Primitive,
    buffers: &Buffers,
    vertices: usize,
    who: &str,
) -> Result<(Vec<Triple>, Option<String>), String> {
    let Some(a) = p.get(&gltf::Semantic::Normals) else {
        return Ok((Vec::new(), None));
    };
    if a.count() != vertices {
        return Err(format!(
            "{who}: NORMAL accessors[{}] has {} elements for {vertices} vertices",
            a.index(),
            a.count()
        ));
    }
    let normals = read_vec3(&a, buffers).map_err(|e| format!("{who}: NORMAL {e}"))?;
    let bad = normals.iter().position(|&(x, y, z)| {
        let len2 = x * x + y * y + z * z;
        !(len2.is_finite() && len2 > 0.0)
    });
    Ok(match bad {
        None => (normals, None),
        Some(k) => {
            let (x, y, z) = normals[k];
            let note = format!(
                "NORMAL accessors[{}] vertex {k} is ({x}, {y}, {z}), not a direction: the faces use their flat normals",
                a.index()
            );
            (Vec::new(), Some(note))
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn faces(mode: Mode, c: Corners) -> Vec<(u32, u32, u32)> {
        triangles(mode, &c, &mut Budget::new(), "t").unwrap()
    }

    #[test]
    fn strips_and_fans_follow_the_specification_order() {
        // glTF 2.0, 3.7.2.1: strip triangle i is (p_i, p_{i+(1+i%2)}, p_{i+(2-i%2)}).
        assert_eq!(
            faces(Mode::TriangleStrip, Corners::Sequential(5)),
            [(0, 1, 2), (1, 3, 2), (2, 3, 4)]
        );
        // Fan triangle i is (p_{i+1}, p_{i+2}, p_0).
        let bytes = [7u8, 8, 9, 10];
        let fan = Indices::for_test(&bytes);
        assert_eq!(
            faces(Mode::TriangleFan, Corners::Indexed(&fan)),
            [(8, 9, 7), (9, 10, 7)]
        );
        assert_eq!(
            faces(Mode::Triangles, Corners::Sequential(7)),
            [(0, 1, 2), (3, 4, 5)]
        );
        assert!(faces(Mode::TriangleStrip, Corners::Sequential(2)).is_empty());
    }

    #[test]
    fn the_budget_stops_huge_counts_before_allocating() {
        let mut budget = Budget {
            vertices: 10,
            triangles: 3,
        };
        let e = triangles(
            Mode::TriangleFan,
            &Corners::Sequential(usize::MAX),
            &mut budget,
            "p",
        )
        .unwrap_err();
        assert!(
            e.kind == ErrorKind::TooLarge && e.message.contains("would exceed"),
            "{}",
            e.message
        );
    }
}
