#![doc = include_str!("../README.md")]
//!
//! # Design
//!
//! One scene kept live: the world, the scene as loaded, the in-memory edits on top
//! ([`edit`]), and incremental renders. An edit or a reload becomes a new checked
//! [`SceneDesc`], which [`SyncedScene`] writes into the world value by value, so that the
//! render systems' change detection rebuilds only what differs.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod arrows;
pub mod edit;
pub mod edit_json;
pub mod live;
pub mod summary;
pub mod watch;
pub mod worker;

use std::path::{Path, PathBuf};

use std::time::{Duration, Instant};

use bevy_ecs::world::World;
use lumen_render::preview::PreviewSink;
use lumen_render::{
    Frame, Progress, RebuildCounts, RenderError, RenderOptions, RenderSettings, StepTimes,
};
use lumen_scene::format::Scene;
use lumen_scene::{Loaded, SceneDesc, SyncReport, SyncedScene};

pub use crate::edit::EditError;
use crate::edit::{Edit, Edits};
pub use lumen_load::LoadError;

/// Reads the scene's files anew; the error says where (`file:line:column`).
pub type Loader = Box<dyn Fn() -> Result<Loaded, LoadError> + Send + Sync>;

/// One timed step of an update: `load`, `sync`, `geometry`, `materials`, `lights`,
/// `camera` or `render`, in milliseconds.
pub type Timing = (&'static str, f64);

/// A finished render of the session's current state.
#[derive(Clone, Debug)]
pub struct Rendered {
    /// The beauty image.
    pub frame: Frame,
    /// Rebuilds since the session started.
    pub rebuilds: RebuildCounts,
    /// What each step of this render took (only the steps that ran).
    pub timings: Vec<Timing>,
}

/// Why a render produced no image.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RenderFailure {
    /// A newer state arrived: the render was abandoned.
    #[error("the render was abandoned for a newer state")]
    Cancelled,
    /// The scene cannot be rendered.
    #[error("{}: {source}", origin.display())]
    Scene {
        /// The scene's file (`<dict>` for a scene from memory).
        origin: PathBuf,
        /// Why.
        source: RenderError,
    },
}

/// The live scene: a world kept in step with the files and the edits.
pub struct Session {
    world: World,
    synced: SyncedScene,
    origin: PathBuf,
    loaded: Loaded,
    edits: Edits,
    size: (Option<u32>, Option<u32>),
    /// Timings of the steps since the last finished render (loads, syncs, and the steps of
    /// abandoned renders), reported with the next one.
    pending: Vec<Timing>,
    /// The world changed since the last finished render.
    stale: bool,
    /// Where coarse images go, and after how slow a full render they are made.
    preview: Option<(Duration, PreviewSink)>,
}

impl Session {
    /// A session on `loaded` (from the scene at `origin`), rendered with `options`; `size`
    /// overrides the camera's width and height.
    pub fn new(
        loaded: Loaded,
        origin: &Path,
        options: RenderOptions,
        size: (Option<u32>, Option<u32>),
    ) -> Session {
        let mut world = World::new();
        world.insert_resource(RenderSettings { options });
        let synced = SyncedScene::spawn(resized(loaded.desc.clone(), size), &mut world);
        Session {
            world,
            synced,
            origin: origin.to_path_buf(),
            loaded,
            edits: Edits::default(),
            size,
            pending: Vec::new(),
            stale: true,
            preview: None,
        }
    }

    /// From now on, a full render is preceded by a coarse image handed to `sink` when the
    /// previous full render took at least `after` (and before the first).
    pub fn set_preview(&mut self, after: Duration, sink: PreviewSink) {
        self.preview = Some((after, sink));
    }

    /// The world (render data of the last render and the scene's entities).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The scene the world holds, edits included.
    pub fn desc(&self) -> &SceneDesc {
        self.synced.desc()
    }

    /// The files the scene was read from.
    pub fn files(&self) -> &[PathBuf] {
        &self.loaded.files
    }

    /// The in-memory edits.
    pub fn edits(&self) -> &Edits {
        &self.edits
    }

    /// The scene as loaded, with the edits applied: what `/api/export.ron` writes.
    pub fn edited_scene(&self) -> Scene {
        self.edits.apply(&self.loaded.scene)
    }

    /// [`Session::edited_scene`] with every light at its own colour, muted or not: the values
    /// the edits set, to show.
    pub fn edited_values(&self) -> Scene {
        self.edits.values(&self.loaded.scene)
    }

    /// Replaces the scene by a new load of the files (edits stay); `load_ms` is what the
    /// load took. Fails, leaving the session as it was, if the edits no longer fit.
    pub fn reload(
        &mut self,
        loaded: Loaded,
        load_ms: f64,
    ) -> Result<SyncReport, lumen_scene::SceneError> {
        let desc = self.desc_with(&loaded, &self.edits)?;
        self.loaded = loaded;
        self.pending.push(("load", load_ms));
        Ok(self.sync(desc))
    }

    /// Applies an in-page edit; refused (and forgotten) if it names what the scene has not,
    /// or if the edited scene is invalid ([`EditError::Invalid`]: file, field).
    pub fn edit(&mut self, edit: &Edit) -> Result<SyncReport, EditError> {
        let mut edits = self.edits.clone();
        edits.add(edit, &self.loaded.scene)?;
        let desc = self.desc_with(&self.loaded, &edits)?;
        self.edits = edits;
        Ok(self.sync(desc))
    }

    /// The render options.
    pub fn options(&self) -> RenderOptions {
        self.world.resource::<RenderSettings>().options
    }

    /// Renders with `options` from now on. Only a change of precision rebuilds anything (the
    /// geometry, in the other precision); an unchanged value marks nothing changed.
    pub fn set_options(&mut self, options: RenderOptions) {
        let mut settings = self.world.resource_mut::<RenderSettings>();
        if settings.options != options {
            settings.options = options;
            self.stale = true;
        }
    }

    /// The image size overrides (width, height; `None` keeps the camera's).
    pub fn size(&self) -> (Option<u32>, Option<u32>) {
        self.size
    }

    /// Overrides the camera's width and height from now on (`None` keeps the scene's): only
    /// the camera is rebuilt.
    pub fn set_size(&mut self, size: (Option<u32>, Option<u32>)) -> SyncReport {
        if size == self.size {
            return SyncReport::default();
        }
        self.size = size;
        let mut desc = self.synced.desc().clone();
        let camera = &self.loaded.desc.camera;
        (desc.camera.width, desc.camera.height) = (camera.width, camera.height);
        self.sync(desc)
    }

    fn desc_with(
        &self,
        loaded: &Loaded,
        edits: &Edits,
    ) -> Result<SceneDesc, lumen_scene::SceneError> {
        if edits.is_empty() {
            return Ok(loaded.desc.clone());
        }
        let scene = edits.apply(&loaded.scene);
        lumen_scene::check_with(&scene, &self.origin, &loaded.meshes)
    }

    fn sync(&mut self, desc: SceneDesc) -> SyncReport {
        let start = Instant::now();
        let report = self.synced.sync(&mut self.world, resized(desc, self.size));
        self.pending.push(("sync", ms(start)));
        self.stale |= !report.is_empty();
        report
    }

    /// Whether the world changed since the last finished render.
    pub fn is_stale(&self) -> bool {
        self.stale
    }

    /// Renders what changed since the last render; `progress` may abandon it.
    pub fn render(&mut self, progress: &Progress) -> Result<Rendered, RenderFailure> {
        let before = self.counts();
        self.arm_preview();
        self.world.insert_resource(progress.clone());
        lumen_render::run(&mut self.world);
        self.world.remove_resource::<Progress>();
        if let Some(e) = self.world.get_resource::<RenderError>() {
            return Err(RenderFailure::Scene {
                origin: self.origin.clone(),
                source: e.clone(),
            });
        }
        let times = self
            .world
            .get_resource::<StepTimes>()
            .copied()
            .unwrap_or_default();
        let after = self.counts();
        let mut timings = std::mem::take(&mut self.pending);
        // The steps that ran (by their counts: a fast step may take no measurable time).
        for (step, ran, d) in [
            ("geometry", after.geometry > before.geometry, times.geometry),
            (
                "materials",
                after.materials > before.materials,
                times.materials,
            ),
            ("lights", after.lights > before.lights, times.lights),
            ("camera", after.camera > before.camera, times.camera),
            ("render", after.frames > before.frames, times.render),
        ] {
            if ran {
                timings.push((step, d.as_secs_f64() * 1e3));
            }
        }
        // Taken out, not cloned; without a frame the next run renders again, which is what
        // an abandoned render needs too (its steps are reported with that run).
        let Some(frame) = self.world.remove_resource::<Frame>() else {
            self.pending = timings;
            return Err(RenderFailure::Cancelled);
        };
        self.stale = false;
        Ok(Rendered {
            frame,
            rebuilds: after,
            timings,
        })
    }
}

impl Session {
    /// Puts the preview sink in the world if this render should have a coarse image first.
    fn arm_preview(&mut self) {
        let last = self.world.get_resource::<StepTimes>().map(|t| t.render);
        match &self.preview {
            Some((after, sink)) if last.is_none_or(|t| t >= *after) => {
                self.world.insert_resource(sink.clone());
            }
            _ => {
                self.world.remove_resource::<PreviewSink>();
            }
        }
    }

    fn counts(&self) -> RebuildCounts {
        self.world
            .get_resource::<RebuildCounts>()
            .copied()
            .unwrap_or_default()
    }
}

fn resized(mut desc: SceneDesc, size: (Option<u32>, Option<u32>)) -> SceneDesc {
    desc.camera.width = size.0.unwrap_or(desc.camera.width);
    desc.camera.height = size.1.unwrap_or(desc.camera.height);
    desc
}

/// Milliseconds since `start`.
pub fn ms(start: Instant) -> f64 {
    start.elapsed().as_secs_f64() * 1e3
}
