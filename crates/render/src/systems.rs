//! The ECS systems: extract the world into render data when it changed, then render.
//!
//! Each extraction system looks at change detection (`Added`, `Changed`, removed
//! components, `Res::is_changed`) and rebuilds its resource only when its inputs changed;
//! [`RebuildCounts`] records every rebuild so that callers (and tests) can see it.

use bevy_ecs::prelude::*;
use bevy_ecs::system::SystemParam;
use glam::DVec3;
use lumen_geometry::PinholeCamera;
use lumen_scene::{
    Affine, Ambient, Background, Camera, DirectionalLight, Placement, PointLight, Shape, SpotLight,
    SurfaceMaterial,
};
use lumen_shading::double::Light;

pub use crate::anchor::anchor;
use crate::double;
pub use crate::error::RenderError;
use crate::frame::{Frame, RowFrame};
pub use crate::pass::Progress;
use crate::pass::{Precision, RenderOptions, RenderStats};
use crate::preview::PreviewSink;
use crate::single::{render_frame, render_rows, RenderCamera, RenderGeometry, SceneView};
use crate::{RenderLights, RenderMaterials};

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

/// How long each extraction and the render took in the last run of the schedule (zero for
/// the steps that had nothing to rebuild), for tools that show where an update's time went.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct StepTimes {
    /// Building the intersection data.
    pub geometry: std::time::Duration,
    /// Building the material table.
    pub materials: std::time::Duration,
    /// Building the light list.
    pub lights: std::time::Duration,
    /// Building the camera.
    pub camera: std::time::Duration,
    /// Rendering the frame.
    pub render: std::time::Duration,
}

/// Options of the render pass, as a resource.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct RenderSettings {
    /// The pass options.
    pub options: RenderOptions,
}

/// Renders only these rows of the image (each below the camera's height): the render system
/// then puts a [`RowFrame`] in the world instead of a [`Frame`], with the same values for
/// those rows as the whole frame has.
#[derive(Resource, Clone, Debug, Default, PartialEq, Eq)]
pub struct RenderRows(pub Vec<u32>);

/// The last render's ray counts.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LastRenderStats(pub RenderStats);

/// The label of lumen's render schedule in a world's schedules.
#[derive(bevy_ecs::schedule::ScheduleLabel, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct RenderSchedule;

/// The f32 render data of a world [`run`] has run on, if it has them all: what the probe,
/// the AOVs and the overlay read.
pub fn view(world: &World) -> Option<SceneView<'_>> {
    Some(SceneView {
        geometry: world.get_resource::<RenderGeometry>()?,
        materials: &world.get_resource::<RenderMaterials>()?.materials,
        lights: &world.get_resource::<RenderLights>()?.lights,
        camera: world.get_resource::<RenderCamera>()?,
    })
}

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
fn init_resources(
    mut commands: Commands,
    counts: Option<Res<RebuildCounts>>,
    times: Option<ResMut<StepTimes>>,
) {
    if counts.is_none() {
        commands.init_resource::<RebuildCounts>();
    }
    // Reset in place (a command would be applied only at the next sync point).
    match times {
        Some(mut t) => *t = StepTimes::default(),
        None => commands.init_resource::<StepTimes>(),
    }
}

type GeometryChanged = Or<(Changed<Shape>, Changed<Placement>, Changed<Affine>)>;

/// Rebuilds the intersection data (the BVH) when an object was added, edited or removed, in
/// the precision the settings ask for: [`RenderGeometry`] for f32, [`double::RenderGeometry`]
/// for f64 (only one of them exists at a time).
#[allow(clippy::too_many_arguments)]
pub fn build_geometry(
    mut commands: Commands,
    single: Option<Res<RenderGeometry>>,
    wide: Option<Res<double::RenderGeometry>>,
    settings: Option<Res<RenderSettings>>,
    changed: Query<(), GeometryChanged>,
    mut removed: (
        RemovedComponents<Shape>,
        RemovedComponents<Placement>,
        RemovedComponents<Affine>,
    ),
    objects: Query<(Entity, &Shape, Option<&Placement>, Option<&Affine>)>,
    camera: Option<Res<Camera>>,
    mut counts: ResMut<RebuildCounts>,
    mut times: ResMut<StepTimes>,
) {
    let removed =
        removed.0.read().count() + removed.1.read().count() + removed.2.read().count() > 0;
    let precision = settings.map(|s| s.options.precision).unwrap_or_default();
    // Positions are stored relative to a point near the eye: moving it moves every primitive.
    let anchor = anchor_of(camera.as_deref());
    let built = match precision {
        Precision::F32 => single.as_ref().map(|g| g.anchor),
        Precision::F64 => wide.as_ref().map(|g| g.anchor),
    };
    if built == Some(anchor) && changed.is_empty() && !removed {
        return;
    }
    let start = std::time::Instant::now();
    let mut entities: Vec<_> = objects.iter().collect();
    // Entity-index order is spawn order for a fresh world (scene-file order), and keeps the
    // object numbering stable whatever the archetype layout. (`Entity`'s own `Ord` is not
    // spawn order.)
    entities.sort_by_key(|(e, ..)| e.index_u32());
    match precision {
        Precision::F32 => {
            commands.insert_resource(RenderGeometry::extract(entities, anchor));
            commands.remove_resource::<double::RenderGeometry>();
        }
        Precision::F64 => {
            commands.insert_resource(double::RenderGeometry::extract(entities, anchor));
            commands.remove_resource::<RenderGeometry>();
        }
    }
    counts.geometry += 1;
    times.geometry = start.elapsed();
}

/// Rebuilds [`RenderMaterials`] when a material or the object list changed.
#[allow(clippy::too_many_arguments)]
pub fn build_materials(
    mut commands: Commands,
    single: Option<Res<RenderGeometry>>,
    wide: Option<Res<double::RenderGeometry>>,
    current: Option<Res<RenderMaterials>>,
    changed: Query<(), Changed<SurfaceMaterial>>,
    materials: Query<&SurfaceMaterial>,
    mut counts: ResMut<RebuildCounts>,
    mut times: ResMut<StepTimes>,
) {
    // Whichever precision the geometry was built in: both number the objects alike.
    let (objects, geometry_changed) = match (&single, &wide) {
        (Some(g), _) => (&g.objects, g.is_changed()),
        (None, Some(g)) => (&g.objects, g.is_changed()),
        (None, None) => return,
    };
    if current.is_some() && !geometry_changed && changed.is_empty() {
        return;
    }
    let start = std::time::Instant::now();
    let table = objects
        .iter()
        .map(|e| materials.get(*e).map(|m| m.material).unwrap_or_default())
        .collect();
    commands.insert_resource(RenderMaterials::new(table));
    counts.materials += 1;
    times.materials = start.elapsed();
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
    camera: Option<Res<Camera>>,
    mut counts: ResMut<RebuildCounts>,
    mut times: ResMut<StepTimes>,
) {
    let removed = removed_d.read().count() + removed_p.read().count() + removed_s.read().count();
    let anchor = anchor_of(camera.as_deref());
    let moved = current.as_ref().is_some_and(|c| c.anchor != anchor);
    if current.is_some() && !moved && changed.is_empty() && removed == 0 {
        return;
    }
    let start = std::time::Instant::now();
    let mut found: Vec<(Entity, Light)> = Vec::new();
    for (e, d, p, s) in &lights {
        // An entity may carry more than one light component; each is a light.
        found.extend(d.map(|l| (e, Light::Directional(l.0))));
        found.extend(p.map(|l| (e, Light::Point(l.0))));
        found.extend(s.map(|l| (e, Light::Spot(l.0))));
    }
    found.sort_by_key(|(e, _)| e.index_u32());
    commands.insert_resource(RenderLights::new(found, anchor));
    counts.lights += 1;
    times.lights = start.elapsed();
}

/// Rebuilds [`RenderCamera`] when the camera, ambient light or background changed.
pub fn build_camera(
    mut commands: Commands,
    current: Option<Res<RenderCamera>>,
    camera: Option<Res<Camera>>,
    ambient: Option<Res<Ambient>>,
    background: Option<Res<Background>>,
    mut counts: ResMut<RebuildCounts>,
    mut times: ResMut<StepTimes>,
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
    let start = std::time::Instant::now();
    let c = *camera;
    let at = anchor(&c);
    let (eye, target) = ((c.eye - at).as_vec3(), (c.look_at - at).as_vec3());
    let (fov, up) = (c.fov_y as f32, c.up.as_vec3());
    match PinholeCamera::new(eye, target, up, fov, c.width, c.height) {
        Ok(pinhole) => {
            commands.insert_resource(RenderCamera {
                camera: pinhole,
                ambient: ambient.map(|a| a.0).unwrap_or_default().as_vec3(),
                background: background.map(|b| b.0).unwrap_or_default().as_vec3(),
                anchor: at,
            });
            commands.remove_resource::<RenderError>();
            counts.camera += 1;
            times.camera = start.elapsed();
        }
        Err(e) => commands.insert_resource(RenderError::from(e)),
    }
}

/// The material table, the lights and the f32 camera the render system renders from.
type Tables<'a> = (&'a RenderMaterials, &'a RenderLights, &'a RenderCamera);

/// Everything the render system reads: the render data of both precisions, the scene's
/// camera and colours (the f64 path widens them itself), the settings and the requests.
#[derive(SystemParam)]
pub struct RenderInputs<'w> {
    single: Option<Res<'w, RenderGeometry>>,
    wide: Option<Res<'w, double::RenderGeometry>>,
    materials: Option<Res<'w, RenderMaterials>>,
    lights: Option<Res<'w, RenderLights>>,
    camera: Option<Res<'w, RenderCamera>>,
    scene_camera: Option<Res<'w, Camera>>,
    ambient: Option<Res<'w, Ambient>>,
    background: Option<Res<'w, Background>>,
    settings: Option<Res<'w, RenderSettings>>,
    progress: Option<Res<'w, Progress>>,
    /// The last whole frame.
    frame: Option<Res<'w, Frame>>,
    /// The rows to render instead of the whole frame, and their last render.
    only: Option<Res<'w, RenderRows>>,
    row_frame: Option<Res<'w, RowFrame>>,
    preview: Option<Res<'w, PreviewSink>>,
}

impl RenderInputs<'_> {
    /// The pass options (the default without settings).
    fn options(&self) -> RenderOptions {
        self.settings
            .as_ref()
            .map(|s| s.options)
            .unwrap_or_default()
    }

    /// The material table, the lights and the f32 camera, when all three exist.
    fn tables(&self) -> Option<Tables<'_>> {
        Some((
            self.materials.as_deref()?,
            self.lights.as_deref()?,
            self.camera.as_deref()?,
        ))
    }

    /// Whether the frame (or the rows) asked for must be rendered: it is missing, or some
    /// input changed since it was; `None` when there is nothing to render from.
    fn stale(&self) -> Option<bool> {
        let (materials, lights, camera) = (
            self.materials.as_ref()?,
            self.lights.as_ref()?,
            self.camera.as_ref()?,
        );
        let geometry_changed = match self.options().precision {
            Precision::F32 => self.single.as_ref().map(|g| g.is_changed()),
            Precision::F64 => self.wide.as_ref().map(|g| g.is_changed()),
        }?;
        let missing = match &self.only {
            Some(_) => self.row_frame.is_none(),
            None => self.frame.is_none(),
        };
        Some(
            missing
                || self.only.as_ref().is_some_and(|o| o.is_changed())
                || geometry_changed
                || materials.is_changed()
                || lights.is_changed()
                || camera.is_changed()
                || self.settings.as_ref().is_some_and(|s| s.is_changed()),
        )
    }

    /// The frame or rows in f32, with a coarse preview first when a sink asks for one.
    fn render_f32(
        &self,
        geometry: &RenderGeometry,
        (materials, lights, camera): Tables<'_>,
    ) -> (Rendered, RenderStats) {
        let view = SceneView {
            geometry,
            materials: &materials.materials,
            lights: &lights.lights,
            camera,
        };
        let (options, rows) = (self.options(), self.progress.as_deref());
        let size = (camera.camera.width(), camera.camera.height());
        match &self.only {
            Some(only) => rows_of(size, only, |r| render_rows(&view, &options, r, rows)),
            None => {
                if let Some(sink) = &self.preview {
                    (sink.0)(crate::preview::coarse_frame(&view, &options));
                }
                Rendered::full(render_frame(&view, &options, rows))
            }
        }
    }

    /// The frame or rows in f64, from the f64 geometry and the widened tables.
    fn render_f64(
        &self,
        geometry: &double::RenderGeometry,
        (materials, lights, _): Tables<'_>,
    ) -> Result<(Rendered, RenderStats), RenderError> {
        let scene_camera = self.scene_camera.as_deref().ok_or(RenderError::NoCamera)?;
        let colours = (self.ambient.as_deref(), self.background.as_deref());
        let widened = double::Widened::new(materials, lights, scene_camera, colours)?;
        let view = widened.view(geometry);
        let (options, rows) = (self.options(), self.progress.as_deref());
        let size = (view.camera.camera.width(), view.camera.camera.height());
        Ok(match &self.only {
            Some(only) => rows_of(size, only, |r| {
                double::render_rows(&view, &options, r, rows)
            }),
            None => Rendered::full(double::render_frame(&view, &options, rows)),
        })
    }
}

/// Renders a [`Frame`] (or the [`RowFrame`] of [`RenderRows`]) from the render data when any
/// of it changed since the last frame, in the precision the settings ask for.
pub fn render(
    mut commands: Commands,
    inputs: RenderInputs,
    mut counts: ResMut<RebuildCounts>,
    mut times: ResMut<StepTimes>,
) {
    let Some(tables) = inputs.tables() else {
        return;
    };
    if inputs.stale() != Some(true) {
        return;
    }
    let start = std::time::Instant::now();
    let (frame, stats) = match (inputs.options().precision, &inputs.single, &inputs.wide) {
        (Precision::F32, Some(geometry), _) => inputs.render_f32(geometry, tables),
        (Precision::F64, _, Some(geometry)) => match inputs.render_f64(geometry, tables) {
            Ok(rendered) => rendered,
            Err(e) => {
                commands.insert_resource(e);
                return;
            }
        },
        _ => return,
    };
    if inputs.progress.as_deref().is_some_and(Progress::cancelled) {
        // Abandoned: no frame, so that the next run renders this state again.
        commands.remove_resource::<Frame>();
        commands.remove_resource::<RowFrame>();
        return;
    }
    match frame {
        Rendered::Full(frame) => commands.insert_resource(frame),
        Rendered::Rows(part) => commands.insert_resource(part),
    }
    commands.insert_resource(LastRenderStats(stats));
    counts.frames += 1;
    times.render = start.elapsed();
}

/// The world point render data are relative to (the origin without a camera); see [`anchor`].
fn anchor_of(camera: Option<&Camera>) -> DVec3 {
    camera.map_or(DVec3::ZERO, anchor)
}

/// What the render system made: the whole frame, or the rows of [`RenderRows`].
enum Rendered {
    Full(Frame),
    Rows(RowFrame),
}

impl Rendered {
    fn full((frame, stats): (Frame, RenderStats)) -> (Rendered, RenderStats) {
        (Rendered::Full(frame), stats)
    }
}

/// Renders the rows of `only` (those inside the image) with `render`, as a [`RowFrame`].
fn rows_of(
    (width, height): (u32, u32),
    only: &RenderRows,
    render: impl FnOnce(&[u32]) -> (Vec<glam::Vec3>, RenderStats),
) -> (Rendered, RenderStats) {
    let rows: Vec<u32> = only.0.iter().copied().filter(|&j| j < height).collect();
    let (pixels, stats) = render(&rows);
    let part = RowFrame {
        width,
        height,
        rows,
        pixels,
    };
    (Rendered::Rows(part), stats)
}
