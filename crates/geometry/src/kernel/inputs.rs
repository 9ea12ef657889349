//! The build's sort of the inputs into the PrimId table, and the table's leaf slots, in
//! parallel: the same table for any thread count.

use std::sync::atomic::{AtomicU32, Ordering};

use rayon::prelude::*;

use super::super::bvh::{Bvh, Kinds, NO_SLOT};
use super::super::{Ellipsoid, Plane};
use super::{Input, Prim};
use crate::PrimId;

/// Inputs per chunk of the parallel sort of the inputs (fixed: the result does not depend on
/// the thread count).
const SORT_CHUNK: usize = 16 * 1024;

/// The inputs sorted: the PrimId table, the planes and ellipsoids, and the PrimIds the BVH
/// bounds (ascending), with their kinds.
pub(super) struct Sorted {
    pub(super) prims: Vec<Prim>,
    pub(super) planes: Vec<(Plane, PrimId)>,
    pub(super) ellipsoids: Vec<(Ellipsoid, PrimId)>,
    pub(super) bounded: Vec<PrimId>,
    pub(super) kinds: Kinds,
}

/// An input's entry in the PrimId table, with `NO_SLOT` and (for planes and ellipsoids)
/// `u32::MAX` where the slot or index is not known yet.
fn sorted_input(input: &Input, keep: bool) -> Prim {
    match *input {
        // The slots are filled in once the BVH has put the primitives in leaf order.
        Input::Sphere(_) if keep => Prim::Sphere { slot: NO_SLOT },
        // A plane without a normal or a point is found degenerate where it is stored.
        Input::Plane(_) => Prim::Plane(u32::MAX),
        Input::Ellipsoid(_) if keep => Prim::Ellipsoid(u32::MAX),
        // Degenerate triangles are skipped here, so no test ever sees them.
        Input::Triangle(_) | Input::Face(_) if keep => Prim::Triangle { slot: NO_SLOT },
        _ => Prim::Degenerate,
    }
}

/// The plane as the geometry tests it (normal normalised), if it has a normal and a point.
fn plane_of(p: &Plane) -> Option<Plane> {
    let normal = p.normal.try_normalize()?;
    p.point.is_finite().then_some(Plane {
        point: p.point,
        normal,
    })
}

/// Sorts the inputs (`keep`: which pass the degeneracy tests) in parallel, in chunks of
/// [`SORT_CHUNK`]: the PrimId table first, then a count pass over it sizes each chunk's
/// share of `bounded`, then each chunk writes its share, its planes and its ellipsoids.
pub(super) fn sort_inputs(
    inputs: &[Input],
    keep: &[bool],
    input_planes: &[Plane],
    input_ellipsoids: &[Ellipsoid],
) -> Sorted {
    let mut prims: Vec<Prim> = lumen_pages::vec_with_capacity(inputs.len());
    let entries = inputs.par_iter().zip(keep).with_min_len(1024);
    prims.par_extend(entries.map(|(input, &keep)| sorted_input(input, keep)));
    // Per chunk: how many triangles, spheres and ellipsoids the BVH bounds.
    let counts: Vec<[usize; 3]> = (prims.par_chunks(SORT_CHUNK))
        .map(|prims| {
            let mut n = [0; 3];
            for prim in prims {
                match prim {
                    Prim::Triangle { .. } => n[0] += 1,
                    Prim::Sphere { .. } => n[1] += 1,
                    Prim::Ellipsoid(_) => n[2] += 1,
                    Prim::Plane(_) | Prim::Degenerate => {}
                }
            }
            n
        })
        .collect();
    let total = (counts.iter()).fold([0; 3], |t, n| [0, 1, 2].map(|k| t[k] + n[k]));
    let kinds = Kinds {
        triangles: total[0] > 0,
        spheres: total[1] > 0,
        external: total[2] > 0,
    };
    let zeros = (0..total.iter().sum()).into_par_iter().with_min_len(4096);
    let mut bounded: Vec<PrimId> = lumen_pages::vec_with_capacity(zeros.len());
    bounded.par_extend(zeros.map(|_| 0));
    let mut shares = Vec::with_capacity(counts.len());
    let mut rest = &mut bounded[..];
    for n in &counts {
        let (share, tail) = rest.split_at_mut(n.iter().sum());
        shares.push(share);
        rest = tail;
    }
    // Each chunk's planes and ellipsoids, with their PrimIds, as the chunk numbers them.
    type Tables = (Vec<(Plane, PrimId)>, Vec<(Ellipsoid, PrimId)>);
    let tables: Vec<Tables> = (prims.par_chunks_mut(SORT_CHUNK).zip(shares))
        .enumerate()
        .map(|(c, (prims, share))| {
            let (mut planes, mut ellipsoids, mut at) = (Vec::new(), Vec::new(), 0);
            for (i, prim) in prims.iter_mut().enumerate() {
                let id = (c * SORT_CHUNK + i) as PrimId;
                match (&mut *prim, inputs[id as usize]) {
                    (Prim::Triangle { .. } | Prim::Sphere { .. }, _) => {}
                    (Prim::Plane(index), Input::Plane(k)) => {
                        match plane_of(&input_planes[k as usize]) {
                            Some(plane) => {
                                *index = planes.len() as u32;
                                planes.push((plane, id));
                            }
                            None => *prim = Prim::Degenerate,
                        }
                        continue;
                    }
                    (Prim::Ellipsoid(index), Input::Ellipsoid(k)) => {
                        *index = ellipsoids.len() as u32;
                        ellipsoids.push((input_ellipsoids[k as usize], id));
                    }
                    _ => continue,
                }
                // Triangles, spheres and ellipsoids are bounded.
                share[at] = id;
                at += 1;
            }
            (planes, ellipsoids)
        })
        .collect();
    // The chunks' plane and ellipsoid indices, made global (few chunks hold any).
    let (mut planes, mut ellipsoids) = (Vec::new(), Vec::new());
    for (c, (p, e)) in tables.into_iter().enumerate() {
        if p.is_empty() && e.is_empty() {
            continue;
        }
        let (plane_base, ellipsoid_base) = (planes.len() as u32, ellipsoids.len() as u32);
        for prim in &mut prims[c * SORT_CHUNK..((c + 1) * SORT_CHUNK).min(inputs.len())] {
            match prim {
                Prim::Plane(index) => *index += plane_base,
                Prim::Ellipsoid(index) => *index += ellipsoid_base,
                _ => {}
            }
        }
        planes.extend(p);
        ellipsoids.extend(e);
    }
    Sorted {
        prims,
        planes,
        ellipsoids,
        bounded,
        kinds,
    }
}

/// Points the PrimId table's triangles and spheres at their leaf slots in `bvh`: each PrimId
/// is in one slot, so the slots are scattered in parallel (relaxed atomic stores to distinct
/// entries), then copied into the table.
pub(super) fn set_slots(prims: &mut [Prim], bvh: &Bvh) {
    let slot_of: Vec<AtomicU32> = (0..prims.len())
        .into_par_iter()
        .with_min_len(4096)
        .map(|_| AtomicU32::new(NO_SLOT))
        .collect();
    bvh.par_slots()
        .for_each(|(slot, id)| slot_of[id as usize].store(slot, Ordering::Relaxed));
    prims
        .par_iter_mut()
        .zip(&slot_of)
        .with_min_len(4096)
        .for_each(|(prim, slot)| {
            if let Prim::Triangle { slot: s } | Prim::Sphere { slot: s } = prim {
                *s = slot.load(Ordering::Relaxed);
            }
        });
}
