//! Three numbers of a directive as the scene format's triples and as glam vectors.

use glam::DVec3;
use lumen_scene::format::Triple;

/// The first three of a directive's numbers, as the scene format's triple.
pub(super) fn v3(n: &[f64]) -> Triple {
    (n[0], n[1], n[2])
}

/// A triple as a vector.
pub(super) fn vec(t: Triple) -> DVec3 {
    DVec3::new(t.0, t.1, t.2)
}

/// A vector as a triple.
pub(super) fn triple(v: DVec3) -> Triple {
    (v.x, v.y, v.z)
}
