//! Flat render data: what the per-pixel pass reads instead of the world.

use bevy_ecs::prelude::{Entity, Resource};
use glam::{DAffine3, DVec3};
use lumen_geometry::PrimId;
use lumen_scene::{Affine, Placement, Shape};

use super::geometry::{
    self, Geometry, GeometryBuilder, Hit, PinholeCamera, Ray, ScreenBins,
};
use super::shading::{Light, Material};
use super::{affine, real, real3, Real, Vec3};

/// The intersection data: every primitive of every object, and which object each belongs to.
#[derive(Resource)]
pub struct RenderGeometry {
    /// Primitives and their BVH.
    pub geometry: Geometry,
    /// The first PrimId of each object, in object order (each object's primitives have
    /// consecutive PrimIds).
    object_starts: Vec<u32>,
    /// The object of each primitive, only for scenes of more than [`SEARCH_OBJECTS`] objects;
    /// with fewer, a binary search of `object_starts` (a few cached entries) is cheaper than
    /// a table read that misses the cache on large meshes.
    prim_object: Vec<u32>,
    /// The entity of each object, in object-index order.
    pub objects: Vec<Entity>,
    /// The world point the primitives are relative to (near the camera's eye, see
    /// [`crate::systems::anchor`]): every position of
    /// the geometry is `world - anchor`, computed in f64 before it was rounded.
    pub anchor: DVec3,
}

impl RenderGeometry {
    /// Geometry with no objects at all.
    pub fn empty() -> Self {
        RenderGeometry {
            geometry: GeometryBuilder::new().build(),
            object_starts: Vec::new(),
            prim_object: Vec::new(),
            objects: Vec::new(),
            anchor: DVec3::ZERO,
        }
    }

    /// Puts `objects` (entity, shape, placement, general affine map), in the order given, into
    /// one geometry: each object's primitives get consecutive PrimIds. Positions are made
    /// relative to `anchor` in f64, then rounded to this precision.
    pub fn extract<'a>(
        objects: impl IntoIterator<
            Item = (Entity, &'a Shape, Option<&'a Placement>, Option<&'a Affine>),
        >,
        anchor: DVec3,
    ) -> Self {
        let mut builder = GeometryBuilder::new();
        let mut object_starts = Vec::new();
        let mut ids = Vec::new();
        for (entity, shape, placement, general) in objects {
            // The builder hands out u32 PrimIds (it refuses more), so its count fits.
            let start = builder.prim_count();
            object_starts.push(start as u32);
            let added = add_object(&mut builder, shape, placement, general, anchor);
            debug_assert_eq!(builder.prim_count(), start + added);
            ids.push(entity);
        }
        let mut extracted = RenderGeometry {
            geometry: builder.build(),
            object_starts,
            prim_object: Vec::new(),
            objects: ids,
            anchor,
        };
        if extracted.objects.len() > SEARCH_OBJECTS {
            let objects = 0..extracted.objects.len() as u32;
            let runs = objects.map(|o| std::iter::repeat_n(o, extracted.prims_of(o).len()));
            extracted.prim_object = runs.flatten().collect();
        }
        extracted
    }

    /// The object index of a primitive (of a valid PrimId of this geometry).
    #[inline]
    pub fn object_of(&self, prim: PrimId) -> u32 {
        if let Some(&object) = self.prim_object.get(prim as usize) {
            return object;
        }
        // The last object starting at or before `prim` (objects without primitives share
        // their start with the next one, which is the one that has it).
        self.object_starts
            .partition_point(|&start| start <= prim)
            .saturating_sub(1) as u32
    }

    /// The PrimIds of object `object`.
    pub fn prims_of(&self, object: u32) -> std::ops::Range<PrimId> {
        let start = |k: usize| {
            self.object_starts
                .get(k)
                .copied()
                .unwrap_or(self.geometry.prim_count() as u32)
        };
        start(object as usize)..start(object as usize + 1)
    }
}

/// Up to this many objects, a primitive's object is found by binary search. Measured: on the
/// 1M-triangle benchmark (2 objects) the table cost 18 ms of the build and 4 MB, and the render
/// was no faster with it; on 10,000 spheres the search made the render 6 % slower, hence the
/// table there.
const SEARCH_OBJECTS: usize = 64;

/// The camera and the world-wide light and colour settings.
#[derive(Resource)]
pub struct RenderCamera {
    /// The pinhole camera rays come from.
    pub camera: PinholeCamera,
    /// The ambient light intensity `a`.
    pub ambient: Vec3,
    /// The colour of rays that hit nothing.
    pub background: Vec3,
    /// The world point every position of the render data is relative to: near the camera's
    /// eye (see [`crate::systems::anchor`]).
    pub anchor: DVec3,
}

/// Borrowed view of all render data: the only input of the per-pixel pass.
#[derive(Clone, Copy)]
pub struct SceneView<'a> {
    /// Intersection data.
    pub geometry: &'a RenderGeometry,
    /// Materials by object.
    pub materials: &'a [Material],
    /// Lights.
    pub lights: &'a [Light],
    /// Camera, ambient and background.
    pub camera: &'a RenderCamera,
}

impl SceneView<'_> {
    /// The camera ray through image position `(x, y)` (as `ray_at` makes it) and its nearest
    /// hit, from the screen bins when there are some: the tree's hit, bit for bit, either way.
    #[inline]
    pub(super) fn camera_hit(
        &self,
        bins: Option<&ScreenBins>,
        x: Real,
        y: Real,
    ) -> (Ray, Option<Hit>) {
        let geometry = &self.geometry.geometry;
        match bins {
            Some(bins) => bins.cast(geometry, x, y),
            None => {
                let ray = self.camera.camera.ray_at(x, y);
                let hit = geometry.intersect(&ray);
                (ray, hit)
            }
        }
    }
}

/// Adds one object's primitives, relative to `anchor`; returns how many.
fn add_object(
    builder: &mut GeometryBuilder,
    shape: &Shape,
    placement: Option<&Placement>,
    general: Option<&Affine>,
    anchor: DVec3,
) -> usize {
    // The world map of the object's own coordinates, then moved so that `anchor` is the origin.
    let relative = |m: DAffine3| DAffine3::from_translation(-anchor) * m;
    match (shape, general) {
        // A general affine map: spheres become ellipsoids, flat shapes are mapped here in f64
        // (normals by the inverse transpose).
        (Shape::Sphere(s), Some(Affine(m))) => {
            // The centre goes into the map, so that the object-space sphere sits at the origin.
            let to_world = relative(*m * DAffine3::from_translation(s.center));
            let sphere = geometry::Sphere {
                center: Vec3::ZERO,
                radius: real(s.radius),
            };
            builder.ellipsoid(geometry::Ellipsoid::new(sphere, affine(to_world)));
            1
        }
        (Shape::Plane(p), Some(Affine(m))) => {
            let normal = m.matrix3.inverse().transpose() * p.normal;
            builder.plane(geometry::Plane {
                point: real3(relative(*m).transform_point3(p.point)),
                normal: real3(normal.normalize_or_zero()).normalize_or_zero(),
            });
            1
        }
        (Shape::Triangle(t), Some(Affine(m))) => {
            let v = t.v.map(|p| real3(relative(*m).transform_point3(p)));
            let n = m.matrix3.inverse().transpose();
            let normals = t
                .normals
                .map(|ns| ns.map(|x| real3((n * x).normalize_or_zero()).normalize_or_zero()));
            builder.triangle(geometry::Triangle { v, normals });
            1
        }
        (Shape::Mesh(mesh), general) => {
            let placed = placement.copied().unwrap_or_default().to_affine();
            let world = general.map_or(placed, |Affine(m)| *m * placed);
            builder.mesh_f64(mesh, relative(world)).len()
        }
        (Shape::Sphere(s), None) => {
            builder.sphere(geometry::Sphere {
                center: real3(s.center - anchor),
                radius: real(s.radius),
            });
            1
        }
        (Shape::Plane(p), None) => {
            builder.plane(geometry::Plane {
                point: real3(p.point - anchor),
                normal: real3(p.normal).normalize_or_zero(),
            });
            1
        }
        (Shape::Triangle(t), None) => {
            builder.triangle(geometry::Triangle {
                v: t.v.map(|p| real3(p - anchor)),
                normals: t.normals.map(|ns| ns.map(|n| real3(n).normalize_or_zero())),
            });
            1
        }
    }
}
