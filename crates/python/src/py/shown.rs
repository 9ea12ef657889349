//! The notebook inspectors' renders: one `lumen_session::worker::Worker` per scene, started
//! by its first open inspector and stopped when the last closes, rendering the scene's own
//! session on a Rust thread (the GIL free meanwhile). Each inspector follows it through a
//! [`Feed`]; every call of the scene from Python holds the worker off for its length
//! ([`Session::hold`]), so a read or an edit waits for the tiles in flight, not for a render.

use std::sync::Arc;
use std::time::Duration;

use lumen_render::{Frame, Progress, RenderOptions};
use lumen_session::worker::{lock as lock_std, Event, Listener, Owner, Worker};
use lumen_session::{RenderFailure, Rendered};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

use crate::pool;
use crate::py::run::lock;
use crate::py::state::{News, Session, State};
use crate::py::values::{self, to_numpy};

impl Owner for State {
    fn session(&self) -> &lumen_session::Session {
        &self.session
    }

    fn session_mut(&mut self) -> &mut lumen_session::Session {
        &mut self.session
    }

    /// Back to the scene's own size and the options of `scene.render()` without arguments
    /// (the defaults), after a call with its own.
    fn prepare(&mut self) {
        self.session.set_size(self.size);
        self.session.set_options(RenderOptions::default());
    }

    /// On this process's pool (fork safety, `crate::pool`).
    fn render(&mut self, progress: &Progress) -> Result<Rendered, RenderFailure> {
        let session = &mut self.session;
        let rendered = match pool::pool(None) {
            Ok(pool) => pool.install(|| session.render(progress)),
            // No pool could be made: the calling thread's (as rayon falls back).
            Err(_) => session.render(progress),
        };
        if let Ok(r) = &rendered {
            self.timings = r.timings.clone();
        }
        rendered
    }

    /// As `scene.render()` raises it (a scene from a dict has no file to name).
    fn describe(&self, failure: &RenderFailure) -> String {
        match failure {
            RenderFailure::Scene { source, .. } if self.is_dict() => source.to_string(),
            other => other.to_string(),
        }
    }
}

impl Session {
    fn running(&self) -> PyResult<Arc<Worker<State>>> {
        self.worker()
            .ok_or_else(|| PyRuntimeError::new_err("no inspector of this scene is open"))
    }

    /// Starts the worker if none runs.
    fn start_worker(&self, py: Python<'_>) {
        if self.worker().is_some() {
            return;
        }
        let name = match &lock(py, &self.state).origin {
            Some(path) => path.display().to_string(),
            None => "scene from a dict".to_string(),
        };
        let feeds = Arc::clone(&self.shown.feeds);
        let listener: Listener = Box::new(move |event| {
            if let Event::State(_) = event {
                for news in lock_std(&feeds).iter() {
                    news.published();
                }
            }
        });
        let owner = Arc::clone(&self.state);
        // Detached: the start reads the scene, which a render may hold.
        let worker = py.detach(|| Worker::start(owner, name, None, listener));
        let mut slot = lock_std(&self.shown.worker);
        if slot.is_none() {
            *slot = Some(Arc::new(worker));
        } else {
            drop(slot);
            py.detach(|| worker.stop());
        }
    }

    /// Forgets `news`; the last inspector gone, the worker stops (and, if `wait`, is waited
    /// for).
    fn unsubscribe(&self, news: &Arc<News>, wait: Option<Python<'_>>) {
        let last = {
            let mut feeds = lock_std(&self.shown.feeds);
            feeds.retain(|n| !Arc::ptr_eq(n, news));
            feeds.is_empty()
        };
        if !last {
            return;
        }
        let Some(worker) = lock_std(&self.shown.worker).take() else {
            return;
        };
        match wait {
            Some(py) => py.detach(|| worker.stop()),
            None => worker.stop_soon(),
        }
    }
}

/// `Session.subscribe()`: a feed of what the inspectors' worker publishes, starting the
/// worker if none runs.
pub fn subscribe(slf: &Bound<'_, Session>) -> Feed {
    let scene = slf.get();
    let news = Arc::new(News::default());
    // The current state is news to a new inspector.
    news.published();
    lock_std(&scene.shown.feeds).push(Arc::clone(&news));
    scene.start_worker(slf.py());
    Feed {
        news,
        scene: slf.clone().unbind(),
    }
}

/// `Session.shown(known)`: the state the worker published (the session's `Summary`, as
/// `lumen serve`'s `/api/state`), and its image if its generation is not `known`.
pub fn shown<'py>(
    scene: &Session,
    py: Python<'py>,
    known: Option<u64>,
) -> PyResult<(Bound<'py, PyAny>, Option<Bound<'py, PyAny>>)> {
    let worker = scene.running()?;
    let (summary, frame) = {
        let p = worker.published();
        let newer = known.is_some_and(|k| k != p.summary.generation);
        (p.summary.clone(), p.frame.clone().filter(|_| newer))
    };
    let image = match frame {
        Some(frame) => Some(to_numpy(py, Frame::clone(&frame))?.into_any()),
        None => None,
    };
    Ok((values::to_py(py, &summary)?, image))
}

/// `Session.wait_idle(timeout)`: waits up to `timeout` seconds, the GIL free, until the worker
/// has nothing to render; whether it came to that.
pub fn wait_idle(scene: &Session, py: Python<'_>, timeout: f64) -> PyResult<bool> {
    let worker = scene.running()?;
    let timeout = seconds(timeout);
    Ok(py.detach(|| worker.wait_idle(timeout)))
}

/// `Session.refuse(message)`: publishes why an inspector's edit was refused (the next
/// applied edit clears it).
pub fn refuse(scene: &Session, message: &str) -> PyResult<()> {
    scene.running()?.refuse(message);
    Ok(())
}

/// A timeout in seconds from Python (negative: none; too large: forever).
fn seconds(timeout: f64) -> Duration {
    Duration::try_from_secs_f64(timeout.max(0.0)).unwrap_or(Duration::MAX)
}

/// One inspector's view of its scene's worker (`Session.subscribe()`).
#[pyclass(module = "lumen_rt._lumen", name = "Feed", frozen)]
pub struct Feed {
    news: Arc<News>,
    scene: Py<Session>,
}

#[pymethods]
impl Feed {
    /// Waits up to `timeout` seconds, the GIL free, for news or a `wake()`.
    fn wait(&self, py: Python<'_>, timeout: f64) {
        let timeout = seconds(timeout);
        py.detach(|| {
            let flags = lock_std(&self.news.flags);
            let (mut flags, _) = self
                .news
                .cond
                .wait_timeout_while(flags, timeout, |f| !f.published && !f.woken)
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            flags.woken = false;
        });
    }

    /// Whether the worker published since the last `take()`; clears it.
    fn take(&self) -> bool {
        std::mem::take(&mut lock_std(&self.news.flags).published)
    }

    /// Whether the worker published since the last `take()`.
    fn pending(&self) -> bool {
        lock_std(&self.news.flags).published
    }

    /// Ends a `wait()` now.
    fn wake(&self) {
        lock_std(&self.news.flags).woken = true;
        self.news.cond.notify_all();
    }

    /// Stops following the worker; the last feed of a scene closed, the worker stops.
    fn close(&self, py: Python<'_>) {
        self.scene.get().unsubscribe(&self.news, Some(py));
    }
}

impl Drop for Feed {
    fn drop(&mut self) {
        self.scene.get().unsubscribe(&self.news, None);
    }
}
