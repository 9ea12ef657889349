#![doc = include_str!("../README.md")]
//!
//! # Design
//!
//! Rays, primitives and the acceleration structure of lumen.
//!
//! This crate knows rays and hits, never materials or lights: a [`Geometry`]
//! answers "what is the nearest surface along this ray" and "is anything in
//! the way on this segment", naming surfaces by [`PrimId`] only.
//!
//! * Primitives: [`Sphere`], infinite [`Plane`], [`Triangle`] (optionally with vertex normals)
//!   and indexed [`TriangleMesh`]es placed by an affine transform.
//! * [`GeometryBuilder`] collects them (PrimIds in insertion order) and builds a [`Geometry`]:
//!   an 8-wide BVH (our parallel binned-SAH builder, splitting straight into 8-wide nodes) over
//!   spheres, triangles and ellipsoids, planes tested beside it.
//! * Robustness: watertight triangle test, cancellation-free sphere test, hit points carrying a
//!   per-axis error bound that [`Geometry::occluded`] uses to leave surfaces without any fixed
//!   epsilon, so shadows are free of acne at every scale.
//! * [`PinholeCamera`] makes the primary rays.
//!
//! Build and traversal figures for 1M triangles are in docs/performance-notes.md;
//! `examples/bvh.rs` (random rays) and `examples/scene_rays.rs` (the peers' benchmark scene)
//! measure them.
//!
//! # Example
//!
//! ```
//! use lumen_geometry::{GeometryBuilder, Ray, Triangle, TriangleMesh, Vec3};
//! use glam::Affine3A;
//!
//! // A unit quad in the z = 0 plane, made of the caller's own triangles.
//! let quad = TriangleMesh {
//!     positions: vec![
//!         Vec3::new(0.0, 0.0, 0.0),
//!         Vec3::new(1.0, 0.0, 0.0),
//!         Vec3::new(1.0, 1.0, 0.0),
//!         Vec3::new(0.0, 1.0, 0.0),
//!     ],
//!     normals: None,
//!     indices: vec![[0, 1, 2], [0, 2, 3]],
//! };
//! quad.validate().expect("valid mesh");
//!
//! let mut builder = GeometryBuilder::new();
//! let faces = builder.mesh(&quad, Affine3A::from_translation(Vec3::new(0.0, 0.0, -2.0)));
//! let lone = builder.triangle(Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y));
//! let geometry = builder.build();
//! assert_eq!(faces, 0..2);
//! assert_eq!(lone, 2);
//!
//! // From z = 1 straight down: the lone triangle at z = 0 is nearer than the quad at z = -2.
//! let ray = Ray::new(Vec3::new(0.25, 0.25, 1.0), Vec3::new(0.0, 0.0, -1.0));
//! let hit = geometry.intersect(&ray).expect("hit");
//! assert_eq!(hit.prim, lone);
//! assert_eq!(hit.t, 1.0);
//! assert_eq!(hit.normal, Vec3::Z);
//!
//! // Is the quad shadowed from a light straight above? Yes, by the lone triangle.
//! let below = geometry
//!     .intersect(&Ray::new(Vec3::new(0.75, 0.75, -1.0), Vec3::new(0.0, 0.0, -1.0)))
//!     .expect("hit the quad");
//! assert!(faces.contains(&below.prim));
//! assert!(!geometry.occluded(&below, Vec3::Z, f32::INFINITY)); // (0.75, 0.75) is outside the triangle
//! let shaded = geometry
//!     .intersect(&Ray::new(Vec3::new(0.2, 0.2, -1.0), Vec3::new(0.0, 0.0, -1.0)))
//!     .expect("hit the quad");
//! assert!(geometry.occluded(&shaded, Vec3::Z, f32::INFINITY));
//! ```
#![forbid(unsafe_code)]
// `single` and `double` compile the same kernel files, once per precision: that is the point.
#![allow(clippy::duplicate_mod)]
#![warn(missing_docs)]
// `!(x > 0.0)` is deliberate throughout: it also rejects NaN, which `x <= 0.0` would let through.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

/// The kernel's modules and what they export, declared in `single` and again in `double`: the
/// same files compiled once per precision, with the `Real` and vector types each module sets.
macro_rules! kernel {
    () => {
        #[path = "kernel/build.rs"]
        mod build;
        #[path = "kernel/bvh.rs"]
        mod bvh;
        #[path = "kernel/camera.rs"]
        mod camera;
        #[path = "kernel/ellipsoid.rs"]
        mod ellipsoid;
        #[path = "kernel/float.rs"]
        pub(crate) mod float;
        #[path = "kernel/geometry.rs"]
        mod geometry;
        #[path = "kernel/packet.rs"]
        mod packet;
        #[path = "kernel/ray.rs"]
        mod ray;
        #[path = "kernel/screen.rs"]
        mod screen;
        #[path = "kernel/shapes.rs"]
        mod shapes;
        #[path = "kernel/walk.rs"]
        mod walk;
        #[cfg(test)]
        #[path = "kernel/wide_tests.rs"]
        mod wide_tests;

        pub use camera::{CameraError, PinholeCamera};
        pub use ellipsoid::Ellipsoid;
        pub use geometry::{BuildTimes, Geometry, GeometryBuilder, OccluderHint};
        pub use packet::{ShadowOrigins, ShadowPacket, ShadowTarget, LANES};
        pub use ray::{Hit, Ray};
        pub use screen::{BinCounts, ScreenBins};
        #[cfg(test)]
        pub(crate) use shapes::lanes_against_scalar;
        pub use shapes::{Plane, Sphere, Triangle};
    };
}
pub(crate) use kernel;

mod binned;
pub mod double;
mod mesh;
// Hidden: its items are re-exported at the crate root, which is the stable path; the module
// only exists to compile the shared source once in f32 (beside `double`).
#[doc(hidden)]
pub mod single;

#[cfg(test)]
mod tests;

pub use glam::Vec3;
pub use mesh::{MeshError, TriangleMesh};
pub use single::{
    BinCounts, BuildTimes, CameraError, Ellipsoid, Geometry, GeometryBuilder, Hit, OccluderHint,
    PinholeCamera, Plane, Ray, ScreenBins, ShadowOrigins, ShadowPacket, ShadowTarget, Sphere,
    Triangle, LANES,
};

/// Index of a primitive in a [`Geometry`], in the order the primitives were added.
pub type PrimId = u32;

/// [`lumen_wide::wide`]: the traversal in its AVX2 build where the CPU has it (a node's eight
/// child boxes in one 256-bit test per plane instead of two 128-bit ones); a test can ask for
/// the baseline build on its thread.
#[inline(always)]
pub(crate) fn wide<R>(f: impl FnOnce() -> R) -> R {
    lumen_wide::wide(cfg!(test) && lumen_wide::baseline(), f)
}
