//! The ECS systems: extract the world into render data when it changed, then render.
//!
//! Each extraction system looks at change detection (`Added`, `Changed`, removed
//! components, `Res::is_changed`) and rebuilds its resource only when its inputs changed;
//! [`RebuildCounts`] records every rebuild so that callers (and tests) can see it.

use std::sync::atomic::AtomicU64;
use std::sync::Arc;

use bevy_ecs::prelude::*;
use lumen_geometry::{CameraError, Ellipsoid, GeometryBuilder, PinholeCamera, Plane, Triangle};
use lumen_scene::{
    Affine, Ambient, Background, Camera, DirectionalLight, Placement, PointLight, Shape, SpotLight,
    SurfaceMaterial,
};
use lumen_shading::Light;

use crate::data::{RenderCamera, RenderGeometry, RenderLights, RenderMaterials, SceneView};
use crate::frame::Frame;
use crate::integrator::{render_frame, RenderOptions, RenderStats};

/// How many times each piece of render data was rebuilt, and how many frames were rendered.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RebuildCounts {
    /// Rebuilds of the intersection data (BVH).
    pub geometry: u32,
    /// Rebuilds of the material table.
    pub materials: u32,
    /// Rebuilds of the light list.
    pub lights: u32,
    /// Rebuilds of the camera.
    pub camera: u32,
    /// Frames rendered.
    pub frames: u32,
}

/// Options of the render pass, as a resource.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct RenderSettings {
    /// The pass options.
    pub options: RenderOptions,
}

/// Rows finished by the current render, for progress bars on another thread.
#[derive(Resource, Clone, Debug, Default)]
pub struct Progress {
    /// Rows done so far.
    pub rows_done: Arc<AtomicU64>,
}

/// Why the world could not be rendered.
#[derive(Resource, Clone, Debug, PartialEq, thiserror::Error)]
pub enum RenderError {
    /// The world has no `Camera` resource.
    #[error("the scene has no camera")]
    NoCamera,
    /// The camera is unusable.
    #[error("camera: {0}")]
    Camera(String),
}

impl From<CameraError> for RenderError {
    fn from(e: CameraError) -> Self {
        RenderError::Camera(e.to_string())
    }
}

/// The last render's ray counts.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LastRenderStats(pub RenderStats);

/// The label of lumen's render schedule in a world's schedules.
#[derive(bevy_ecs::schedule::ScheduleLabel, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct RenderSchedule;

/// Brings the render data of `world` up to date and renders a [`Frame`] if anything changed.
///
/// The schedule is kept in the world (added on the first call), so that change detection
/// compares against the previous run: a second call with no edit in between does nothing.
pub fn run(world: &mut World) {
    let present = world
        .get_resource::<Schedules>()
        .is_some_and(|s| s.contains(RenderSchedule));
    if !present {
        world.add_schedule(schedule());
    }
    world.run_schedule(RenderSchedule);
}

/// The schedule that brings the render data up to date and renders a [`Frame`]:
/// extraction systems first, then the render system. Keep it and run it again after
/// edits; [`run`] does that for you.
pub fn schedule() -> Schedule {
    let mut schedule = Schedule::new(RenderSchedule);
    // A chain: each system sees what the previous one inserted (bevy adds the sync points).
    schedule.add_systems(
        (
            init_resources,
            build_geometry,
            build_materials,
            build_lights,
            build_camera,
            render,
        )
            .chain(),
    );
    schedule
}

/// Inserts the bookkeeping resources the other systems write to, once.
fn init_resources(mut commands: Commands, counts: Option<Res<RebuildCounts>>) {
    if counts.is_none() {
        commands.init_resource::<RebuildCounts>();
    }
}

type GeometryChanged = Or<(Changed<Shape>, Changed<Placement>, Changed<Affine>)>;

/// Rebuilds [`RenderGeometry`] (the BVH) when an object was added, edited or removed.
pub fn build_geometry(
    mut commands: Commands,
    current: Option<Res<RenderGeometry>>,
    changed: Query<(), GeometryChanged>,
    mut removed: (
        RemovedComponents<Shape>,
        RemovedComponents<Placement>,
        RemovedComponents<Affine>,
    ),
    objects: Query<(Entity, &Shape, Option<&Placement>, Option<&Affine>)>,
    mut counts: ResMut<RebuildCounts>,
) {
    let removed =
        removed.0.read().count() + removed.1.read().count() + removed.2.read().count() > 0;
    if current.is_some() && changed.is_empty() && !removed {
        return;
    }
    let mut entities: Vec<_> = objects.iter().collect();
    // Entity-index order is spawn order for a fresh world (scene-file order), and keeps the
    // object numbering stable whatever the archetype layout. (`Entity`'s own `Ord` is not
    // spawn order.)
    entities.sort_by_key(|(e, ..)| e.index_u32());
    let mut builder = GeometryBuilder::new();
    let mut prim_object = Vec::new();
    let mut ids = Vec::with_capacity(entities.len());
    for (index, (entity, shape, placement, affine)) in entities.into_iter().enumerate() {
        let added = match (shape, affine) {
            // A general affine map: spheres become ellipsoids, flat shapes are mapped here
            // (normals by the inverse transpose).
            (Shape::Sphere(s), Some(Affine(m))) => {
                builder.ellipsoid(Ellipsoid::new(*s, *m));
                1
            }
            (Shape::Plane(p), Some(Affine(m))) => {
                let normal = m.matrix3.inverse().transpose() * glam::Vec3A::from(p.normal);
                builder.plane(Plane {
                    point: m.transform_point3(p.point),
                    normal: glam::Vec3::from(normal).normalize_or_zero(),
                });
                1
            }
            (Shape::Triangle(t), Some(Affine(m))) => {
                let v = t.v.map(|p| m.transform_point3(p));
                let n = m.matrix3.inverse().transpose();
                let normals = t.normals.map(|ns| {
                    ns.map(|x| glam::Vec3::from(n * glam::Vec3A::from(x)).normalize_or_zero())
                });
                builder.triangle(Triangle { v, normals });
                1
            }
            (Shape::Mesh(mesh), Some(Affine(m))) => {
                let placed = placement.copied().unwrap_or_default().to_affine();
                builder.mesh(mesh, *m * placed).len()
            }
            (shape, None) => match shape {
                Shape::Sphere(s) => {
                    builder.sphere(*s);
                    1
                }
                Shape::Plane(p) => {
                    builder.plane(*p);
                    1
                }
                Shape::Triangle(t) => {
                    builder.triangle(*t);
                    1
                }
                Shape::Mesh(mesh) => {
                    let affine = placement.copied().unwrap_or_default().to_affine();
                    builder.mesh(mesh, affine).len()
                }
            },
        };
        prim_object.extend(std::iter::repeat_n(index as u32, added));
        ids.push(entity);
    }
    commands.insert_resource(RenderGeometry {
        geometry: builder.build(),
        prim_object,
        objects: ids,
    });
    counts.geometry += 1;
}

/// Rebuilds [`RenderMaterials`] when a material or the object list changed.
pub fn build_materials(
    mut commands: Commands,
    geometry: Option<Res<RenderGeometry>>,
    current: Option<Res<RenderMaterials>>,
    changed: Query<(), Changed<SurfaceMaterial>>,
    materials: Query<&SurfaceMaterial>,
    mut counts: ResMut<RebuildCounts>,
) {
    let Some(geometry) = geometry else { return };
    if current.is_some() && !geometry.is_changed() && changed.is_empty() {
        return;
    }
    let table = geometry
        .objects
        .iter()
        .map(|e| materials.get(*e).map(|m| m.material).unwrap_or_default())
        .collect();
    commands.insert_resource(RenderMaterials { materials: table });
    counts.materials += 1;
}

type LightChanged = Or<(
    Changed<DirectionalLight>,
    Changed<PointLight>,
    Changed<SpotLight>,
)>;

/// Every light component an entity may carry.
type AnyLight = (
    Entity,
    Option<&'static DirectionalLight>,
    Option<&'static PointLight>,
    Option<&'static SpotLight>,
);

/// Rebuilds [`RenderLights`] when a light was added, edited or removed.
#[allow(clippy::too_many_arguments)]
pub fn build_lights(
    mut commands: Commands,
    current: Option<Res<RenderLights>>,
    changed: Query<(), LightChanged>,
    mut removed_d: RemovedComponents<DirectionalLight>,
    mut removed_p: RemovedComponents<PointLight>,
    mut removed_s: RemovedComponents<SpotLight>,
    lights: Query<AnyLight>,
    mut counts: ResMut<RebuildCounts>,
) {
    let removed = removed_d.read().count() + removed_p.read().count() + removed_s.read().count();
    if current.is_some() && changed.is_empty() && removed == 0 {
        return;
    }
    let mut found: Vec<(Entity, Light)> = Vec::new();
    for (e, d, p, s) in &lights {
        // An entity may carry more than one light component; each is a light.
        found.extend(d.map(|l| (e, Light::Directional(l.0))));
        found.extend(p.map(|l| (e, Light::Point(l.0))));
        found.extend(s.map(|l| (e, Light::Spot(l.0))));
    }
    found.sort_by_key(|(e, _)| e.index_u32());
    commands.insert_resource(RenderLights {
        entities: found.iter().map(|(e, _)| *e).collect(),
        lights: found.into_iter().map(|(_, l)| l).collect(),
    });
    counts.lights += 1;
}

/// Rebuilds [`RenderCamera`] when the camera, ambient light or background changed.
pub fn build_camera(
    mut commands: Commands,
    current: Option<Res<RenderCamera>>,
    camera: Option<Res<Camera>>,
    ambient: Option<Res<Ambient>>,
    background: Option<Res<Background>>,
    mut counts: ResMut<RebuildCounts>,
) {
    let Some(camera) = camera else {
        commands.insert_resource(RenderError::NoCamera);
        return;
    };
    let changed = camera.is_changed()
        || ambient.as_ref().is_some_and(|a| a.is_changed())
        || background.as_ref().is_some_and(|b| b.is_changed());
    if current.is_some() && !changed {
        return;
    }
    let c = *camera;
    match PinholeCamera::new(c.eye, c.look_at, c.up, c.fov_y, c.width, c.height) {
        Ok(pinhole) => {
            commands.insert_resource(RenderCamera {
                camera: pinhole,
                ambient: ambient.map(|a| a.0).unwrap_or_default(),
                background: background.map(|b| b.0).unwrap_or_default(),
            });
            commands.remove_resource::<RenderError>();
            counts.camera += 1;
        }
        Err(e) => commands.insert_resource(RenderError::from(e)),
    }
}

/// Renders a [`Frame`] from the render data when any of it changed since the last frame.
#[allow(clippy::too_many_arguments)]
pub fn render(
    mut commands: Commands,
    geometry: Option<Res<RenderGeometry>>,
    materials: Option<Res<RenderMaterials>>,
    lights: Option<Res<RenderLights>>,
    camera: Option<Res<RenderCamera>>,
    settings: Option<Res<RenderSettings>>,
    progress: Option<Res<Progress>>,
    frame: Option<Res<Frame>>,
    mut counts: ResMut<RebuildCounts>,
) {
    let (Some(geometry), Some(materials), Some(lights), Some(camera)) =
        (geometry, materials, lights, camera)
    else {
        return;
    };
    let stale = frame.is_none()
        || geometry.is_changed()
        || materials.is_changed()
        || lights.is_changed()
        || camera.is_changed()
        || settings.as_ref().is_some_and(|s| s.is_changed());
    if !stale {
        return;
    }
    let view = SceneView {
        geometry: &geometry,
        materials: &materials.materials,
        lights: &lights.lights,
        camera: &camera,
    };
    let options = settings.map(|s| s.options).unwrap_or_default();
    let rows = progress.as_ref().map(|p| p.rows_done.as_ref());
    let (frame, stats) = render_frame(&view, &options, rows);
    commands.insert_resource(frame);
    commands.insert_resource(LastRenderStats(stats));
    counts.frames += 1;
}
