//! What a native scene holds: the [`State`] behind its lock, shared with the inspectors'
//! render worker, and the worker's slot and feeds ([`Shown`]); [`Held`] is the state for one
//! call from Python. The calls themselves are in `py::session`, `py::edits` and `py::shown`.

use std::ops::{Deref, DerefMut};
use std::path::PathBuf;
use std::sync::{Arc, Condvar, Mutex, MutexGuard};

use lumen_session::worker::{lock as lock_std, Hold, Worker};
use pyo3::prelude::*;

use crate::py::run::lock;

/// The name a scene from a dict has in the session (its messages drop it).
pub const DICT: &str = "<dict>";

/// One scene kept live for Python (`lumen_rt.Scene` wraps it).
#[pyclass(module = "lumen_rt._lumen", name = "Session", frozen)]
pub struct Session {
    /// Shared with the inspectors' worker, which renders it.
    pub(crate) state: Arc<Mutex<State>>,
    /// The inspectors' worker and feeds.
    pub(crate) shown: Shown,
}

impl Session {
    /// A session over `session`, read from `origin` (`None`: a dict).
    pub fn new(
        session: lumen_session::Session,
        origin: Option<PathBuf>,
        warnings: Vec<String>,
    ) -> Session {
        let camera = session.desc().camera;
        Session {
            state: Arc::new(Mutex::new(State {
                camera_size: (camera.width, camera.height),
                session,
                origin,
                warnings,
                size: (None, None),
                timings: Vec::new(),
            })),
            shown: Shown::default(),
        }
    }

    /// The state, held off from the inspectors' worker (see [`Held`]).
    pub fn hold(&self, py: Python<'_>) -> Held<'_> {
        let hold = self.worker().map(|w| w.hold());
        let guard = lock(py, &self.state);
        Held { guard, hold }
    }

    /// The inspectors' worker, if one runs.
    pub(super) fn worker(&self) -> Option<Arc<Worker<State>>> {
        lock_std(&self.shown.worker).clone()
    }
}

/// What the lock guards.
pub struct State {
    /// The world, the scene as loaded and the edits.
    pub session: lumen_session::Session,
    /// The scene file; `None` for a scene made from a dict.
    pub origin: Option<PathBuf>,
    /// What the reader approximated or skipped.
    pub warnings: Vec<String>,
    /// The size set with `scene.width` / `scene.height`; a render's own arguments win.
    pub size: (Option<u32>, Option<u32>),
    /// The camera's size as the scene gives it.
    pub camera_size: (u32, u32),
    /// The steps of the last render and what each took, in milliseconds.
    pub timings: Vec<(&'static str, f64)>,
}

impl State {
    /// Whether the scene came from a dict.
    pub fn is_dict(&self) -> bool {
        self.origin.is_none()
    }

    /// The size a render with `size` overrides has.
    pub(super) fn size_for(&self, size: (Option<u32>, Option<u32>)) -> (Option<u32>, Option<u32>) {
        (size.0.or(self.size.0), size.1.or(self.size.1))
    }

    /// The size of a render without size arguments: the overrides, or the camera's.
    pub fn image_size(&self) -> (u32, u32) {
        (
            self.size.0.unwrap_or(self.camera_size.0),
            self.size.1.unwrap_or(self.camera_size.1),
        )
    }
}

/// The worker of a scene's inspectors and what each has not yet shown.
#[derive(Default)]
pub struct Shown {
    pub(super) worker: Mutex<Option<Arc<Worker<State>>>>,
    pub(super) feeds: Arc<Mutex<Vec<Arc<News>>>>,
}

/// One inspector's news, and the condition variable its thread waits on.
#[derive(Default)]
pub struct News {
    pub(super) flags: Mutex<Flags>,
    pub(super) cond: Condvar,
}

/// What a waiting inspector thread looks at.
#[derive(Default)]
pub(super) struct Flags {
    /// The worker published since the inspector last took its news.
    pub(super) published: bool,
    /// `Feed.wake()` was called since the last wait ended.
    pub(super) woken: bool,
}

impl News {
    /// Tells the inspector's thread that the worker published.
    pub(super) fn published(&self) {
        lock_std(&self.flags).published = true;
        self.cond.notify_all();
    }
}

/// The scene's state for one call from Python: while it is held the inspectors' render
/// under way is abandoned and none starts (it starts again after, if one is owed).
pub struct Held<'a> {
    // Dropped first: the lock is let go before the worker is let go.
    guard: MutexGuard<'a, State>,
    hold: Option<Hold<State>>,
}

impl Held<'_> {
    /// The call changed the scene: the inspectors render it.
    pub fn changed(&mut self) {
        if let Some(hold) = &mut self.hold {
            hold.changed(&self.guard.session);
        }
    }
}

impl Deref for Held<'_> {
    type Target = State;

    fn deref(&self) -> &State {
        &self.guard
    }
}

impl DerefMut for Held<'_> {
    fn deref_mut(&mut self) -> &mut State {
        &mut self.guard
    }
}
