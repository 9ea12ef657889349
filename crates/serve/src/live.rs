//! The threads behind the server: the loader (re-reads the files after a save), the render
//! worker (owns the renders; only the newest state is rendered, and a render in progress is
//! abandoned when a newer state arrives), and the state they publish.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant};

use lumen_render::aov::{render_aovs, AovSet};
use lumen_render::{Frame, Progress, RenderOptions};

use crate::sse::Hub;
use crate::state::Published;
use crate::watch::FileWatcher;
use lumen_session::edit::Edit;
use lumen_session::summary::{steps, SceneSummary};
use lumen_session::{ms, Loader, RenderFailure, Session};

/// A flag with a condition variable: "there is work", set by one thread, taken by another.
#[derive(Default)]
pub struct Signal {
    set: Mutex<bool>,
    cond: Condvar,
}

impl Signal {
    /// Sets the flag and wakes the waiting thread.
    pub fn raise(&self) {
        *self.set.lock().unwrap_or_else(PoisonError::into_inner) = true;
        self.cond.notify_all();
    }

    /// Waits up to `timeout` for the flag; clears it and says whether it was set.
    pub fn take(&self, timeout: Duration) -> bool {
        let guard = self.set.lock().unwrap_or_else(PoisonError::into_inner);
        let (mut guard, _) = self
            .cond
            .wait_timeout_while(guard, timeout, |set| !*set)
            .unwrap_or_else(PoisonError::into_inner);
        std::mem::take(&mut *guard)
    }
}

/// Everything the server's threads share.
pub struct Shared {
    /// The live scene; locked while syncing, rendering and probing.
    pub session: Mutex<Session>,
    /// Re-reads the files.
    pub loader: Loader,
    /// What `/api/state` shows; never held across a render.
    pub published: Mutex<Published>,
    /// The progress and cancel flag of the render in progress.
    pub progress: Progress,
    /// "The files changed": set by the watcher, taken by the loader thread.
    pub files_changed: Signal,
    /// "There is a new state to render": taken by the render worker.
    pub dirty: Signal,
    /// The SSE clients.
    pub hub: Hub,
    /// Set to stop every thread.
    pub quit: AtomicBool,
    /// The AOVs of the latest image, rendered on the first `/api/layer` request for it.
    pub layers: Mutex<Option<(u64, Arc<AovSet>)>>,
    /// The PNG of the latest image, encoded on the first request for it.
    pub png: Mutex<Option<(u64, Arc<Vec<u8>>)>>,
    /// "A new image was published": taken by the display thread, if there is one.
    pub shown: Signal,
    /// The latest coarse image, with the generation its full image will have.
    pub preview: Mutex<Option<(u64, Arc<Frame>)>>,
}

/// Called with each new image and its AOVs, on a thread of its own (so that a slow viewer
/// never holds up the page): `lumen serve --display-server` sends them to tev with it.
pub type DisplayHook = Box<dyn FnMut(&Frame, &AovSet) + Send>;

/// Locks `m`, also after a panic elsewhere (the data are replaced wholesale, never torn).
pub fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// How often the threads look at the quit flag.
const TICK: Duration = Duration::from_millis(200);

impl Shared {
    /// The state JSON on one line, as SSE sends it.
    pub fn state_line(&self) -> String {
        lock(&self.published).to_json().to_string()
    }

    /// Publishes the state to the SSE clients.
    pub fn announce(&self) {
        let line = self.state_line();
        self.hub.publish("state", &line);
    }

    /// Takes the session for a change: any render in progress is abandoned first.
    fn session_for_change(&self) -> MutexGuard<'_, Session> {
        self.progress.cancel.store(true, Ordering::Relaxed);
        lock(&self.session)
    }

    /// Re-reads the files and applies the difference; an error is published and the last
    /// good state stays.
    pub fn reload(&self, watcher: &Mutex<FileWatcher>) {
        let start = Instant::now();
        let loaded = (self.loader)();
        let load_ms = ms(start);
        let result = loaded.and_then(|loaded| {
            let files = loaded.files.clone();
            let mut session = self.session_for_change();
            let report = session.reload(loaded, load_ms)?;
            let info = SceneSummary::of(&session);
            drop(session);
            // New includes or meshes are watched from now on; a failure keeps the old set.
            let _ = lock(watcher).watch(&files);
            Ok((report, info))
        });
        match result {
            Ok((report, info)) => {
                {
                    let mut p = lock(&self.published);
                    p.summary.error = None;
                    p.summary.info = info;
                }
                if report.is_empty() {
                    // Saved without a change: nothing to render, but a cleared error shows.
                    self.announce();
                }
                // (The worker renders only if the world changed, or a render was abandoned.)
                self.dirty.raise();
            }
            Err(message) => {
                lock(&self.published).summary.error = Some(message);
                self.announce();
                // A render abandoned for this failed change still has to finish.
                self.dirty.raise();
            }
        }
    }

    /// Applies an in-page edit; answers the new state JSON, or the reason it was refused.
    pub fn edit(&self, edit: &Edit) -> Result<String, String> {
        let mut session = self.session_for_change();
        let report = match session.edit(edit) {
            Ok(r) => r,
            Err(e) => {
                // A render abandoned for this refused edit still has to finish.
                self.dirty.raise();
                return Err(e);
            }
        };
        let info = SceneSummary::of(&session);
        drop(session);
        lock(&self.published).summary.info = info;
        // Also when nothing changed: a render abandoned for the edit has to finish.
        let _ = report;
        self.dirty.raise();
        self.announce();
        Ok(self.state_line())
    }

    /// Keeps a coarse image of the state being rendered and tells the SSE clients.
    pub fn publish_preview(&self, frame: Frame) {
        let generation = lock(&self.published).summary.generation + 1;
        *lock(&self.preview) = Some((generation, Arc::new(frame)));
        let data = format!("{{\"generation\":{generation}}}");
        self.hub.publish("preview", &data);
    }

    /// The AOVs of the world's current render data, cached for `generation`; `None` before
    /// the first image.
    pub fn aovs(&self, generation: u64) -> Option<Arc<AovSet>> {
        let mut cache = lock(&self.layers);
        if let Some((g, set)) = &*cache {
            if *g == generation {
                return Some(Arc::clone(set));
            }
        }
        let session = lock(&self.session);
        let view = crate::view(session.world())?;
        let set = Arc::new(render_aovs(&view, &RenderOptions::default(), true));
        *cache = Some((generation, Arc::clone(&set)));
        Some(set)
    }

    /// The display thread: hands every new image (the newest, when several came meanwhile)
    /// and its AOVs to `hook`, until quit.
    pub fn display_thread(&self, mut hook: DisplayHook) {
        let mut shown = 0;
        while !self.quit.load(Ordering::Relaxed) {
            let latest = {
                let p = lock(&self.published);
                p.frame.clone().map(|f| (p.summary.generation, f))
            };
            match latest {
                Some((generation, frame)) if generation != shown => {
                    if let Some(set) = self.aovs(generation) {
                        hook(&frame, &set);
                    }
                    shown = generation;
                }
                _ => {
                    self.shown.take(TICK);
                }
            }
        }
    }

    /// The loader thread: one reload per burst of changes, until quit.
    pub fn loader_thread(&self, watcher: &Mutex<FileWatcher>) {
        while !self.quit.load(Ordering::Relaxed) {
            if self.files_changed.take(TICK) {
                self.reload(watcher);
            }
        }
    }

    /// The render worker: renders the newest state whenever there is one, until quit.
    pub fn render_thread(&self) {
        while !self.quit.load(Ordering::Relaxed) {
            if self.dirty.take(TICK) {
                self.render_once();
            }
        }
    }

    fn render_once(&self) {
        let mut session = lock(&self.session);
        if !session.is_stale() {
            return;
        }
        self.progress.cancel.store(false, Ordering::Relaxed);
        let result = session.render(&self.progress);
        drop(session);
        match result {
            Ok(r) => {
                let mut p = lock(&self.published);
                p.summary.generation += 1;
                p.frame = Some(Arc::new(r.frame));
                p.summary.rebuilds = r.rebuilds.into();
                p.summary.timings = steps(&r.timings);
                drop(p);
                self.announce();
                self.shown.raise();
            }
            // A newer state is on its way, and raised `dirty` again.
            Err(RenderFailure::Cancelled) => {}
            Err(RenderFailure::Scene(message)) => {
                lock(&self.published).summary.error = Some(message);
                self.announce();
            }
        }
    }
}
