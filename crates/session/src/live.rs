//! A session kept live in the background, for every front end that shows a scene while its
//! files are edited (`lumen serve`, `lumen render --watch`, the notebook): the scene's files
//! are watched ([`crate::watch`]); a loader thread re-reads them after each burst of saves; one
//! render worker renders the newest state, abandoning a render in progress when a newer state
//! arrives (a coarse preview first after slow renders). What they publish is told to a
//! [`Listener`] and kept in [`Published`].

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use lumen_render::preview::PreviewSink;
use lumen_render::{Frame, Progress};

use crate::edit::Edit;
use crate::summary::{steps, SceneSummary, Summary};
use crate::watch::{FileWatcher, WatchError};
use crate::{ms, EditError, LoadError, Loader, RenderFailure, Session};

/// Why a reload published an error instead of a new state.
#[derive(Debug, thiserror::Error)]
enum ReloadError {
    #[error(transparent)]
    Load(#[from] LoadError),
    #[error(transparent)]
    Scene(#[from] lumen_scene::SceneError),
}

/// A flag with a condition variable: "there is work", set by one thread, taken by another.
#[derive(Default)]
pub struct Signal {
    set: Mutex<bool>,
    cond: Condvar,
}

impl Signal {
    /// Sets the flag and wakes the waiting thread.
    pub fn raise(&self) {
        *lock(&self.set) = true;
        self.cond.notify_all();
    }

    /// Waits up to `timeout` for the flag; clears it and says whether it was set.
    pub fn take(&self, timeout: Duration) -> bool {
        let guard = lock(&self.set);
        let (mut guard, _) = self
            .cond
            .wait_timeout_while(guard, timeout, |set| !*set)
            .unwrap_or_else(PoisonError::into_inner);
        std::mem::take(&mut *guard)
    }
}

/// Locks `m`, also after a panic elsewhere (the data are replaced wholesale, never torn).
pub fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// What the live session tells its listener, on its own threads (no lock is held).
#[derive(Clone, Copy, Debug)]
pub enum Event<'a> {
    /// The summary changed: a load, an edit, a new image or an error.
    State(&'a Summary),
    /// A load or a render failed with this message (published already); the last good
    /// state stays, and a [`Event::State`] with the error follows.
    Error(&'a str),
    /// A new full image is published.
    Image {
        /// Its generation (1 for the first).
        generation: u64,
        /// When the first change it shows was noticed (the start, for the first image).
        started: Instant,
    },
    /// A coarse image of the state being rendered is published.
    Preview {
        /// The generation its full image will have.
        generation: u64,
    },
}

/// Told of everything the live session publishes.
pub type Listener = Box<dyn Fn(Event<'_>) + Send + Sync>;

/// What is published: the latest full image and the summary.
#[derive(Clone, Debug, Default)]
pub struct Published {
    /// The latest full image.
    pub frame: Option<Arc<Frame>>,
    /// Its generation, the update's rebuilds, timings and error, and the scene.
    pub summary: Summary,
    /// The latest coarse image, with the generation its full image will have.
    pub preview: Option<(u64, Arc<Frame>)>,
}

/// How often the threads look at the quit flag.
const TICK: Duration = Duration::from_millis(200);

struct Inner {
    session: Mutex<Session>,
    loader: Loader,
    published: Mutex<Published>,
    progress: Progress,
    files_changed: Signal,
    dirty: Signal,
    quit: AtomicBool,
    listener: Listener,
    /// When the oldest change not yet in an image was noticed.
    started: Mutex<Option<Instant>>,
}

/// A session with a loader thread, a render worker and a file watcher; stopped on drop.
pub struct Live {
    inner: Arc<Inner>,
    threads: Mutex<Vec<JoinHandle<()>>>,
    _watcher: Arc<Mutex<FileWatcher>>,
}

impl Live {
    /// Watches `session`'s files, re-reading them with `loader` after each save, and starts
    /// rendering; `scene` is the scene as the user named it, `preview_after` when a coarse
    /// image comes first (`None`: never).
    pub fn start(
        session: Session,
        loader: Loader,
        scene: String,
        preview_after: Option<Duration>,
        listener: Listener,
    ) -> Result<Live, WatchError> {
        let files = session.files().to_vec();
        let summary = Summary {
            scene,
            info: SceneSummary::of(&session),
            ..Default::default()
        };
        let inner = Arc::new(Inner {
            session: Mutex::new(session),
            loader,
            published: Mutex::new(Published {
                summary,
                ..Default::default()
            }),
            progress: Progress::default(),
            files_changed: Signal::default(),
            dirty: Signal::default(),
            quit: AtomicBool::new(false),
            listener,
            started: Mutex::new(Some(Instant::now())),
        });
        if let Some(after) = preview_after {
            // Weak: the sink lives in the session, which lives in `inner`.
            let weak = Arc::downgrade(&inner);
            let sink = PreviewSink(Arc::new(move |frame: Frame| {
                if let Some(inner) = weak.upgrade() {
                    inner.publish_preview(frame);
                }
            }));
            lock(&inner.session).set_preview(after, sink);
        }
        let notify = Arc::clone(&inner);
        let mut watcher = FileWatcher::new(move || notify.files_changed.raise())?;
        watcher.watch(&files)?;
        let watcher = Arc::new(Mutex::new(watcher));
        let (a, b, w) = (Arc::clone(&inner), Arc::clone(&inner), Arc::clone(&watcher));
        let threads = vec![
            std::thread::spawn(move || a.render_thread()),
            std::thread::spawn(move || b.loader_thread(&w)),
        ];
        inner.dirty.raise();
        Ok(Live {
            inner,
            threads: Mutex::new(threads),
            _watcher: watcher,
        })
    }

    /// The session, for reading the world (probes, AOVs); a render holds it meanwhile.
    pub fn session(&self) -> MutexGuard<'_, Session> {
        lock(&self.inner.session)
    }

    /// What is published; never held across a render.
    pub fn published(&self) -> MutexGuard<'_, Published> {
        lock(&self.inner.published)
    }

    /// Applies an in-memory edit (a render in progress is abandoned) and renders it; the
    /// reason it was refused otherwise.
    pub fn edit(&self, edit: &Edit) -> Result<(), EditError> {
        self.inner.edit(edit)
    }

    /// Stops the threads (abandoning a render in progress) and waits for them.
    pub fn stop(&self) {
        self.inner.quit.store(true, Ordering::Relaxed);
        self.inner.progress.cancel.store(true, Ordering::Relaxed);
        for t in lock(&self.threads).drain(..) {
            let _ = t.join();
        }
    }

    /// Whether [`Live::stop`] was called.
    pub fn is_stopped(&self) -> bool {
        self.inner.quit.load(Ordering::Relaxed)
    }
}

impl Drop for Live {
    fn drop(&mut self) {
        self.stop();
    }
}

impl Inner {
    /// Tells the listener the summary as it is now.
    fn announce(&self) {
        let summary = lock(&self.published).summary.clone();
        (self.listener)(Event::State(&summary));
    }

    /// Publishes a failed reload or render; the message is what every front end shows.
    fn fail(&self, error: &dyn std::fmt::Display) {
        let message = error.to_string();
        lock(&self.published).summary.error = Some(message.clone());
        (self.listener)(Event::Error(&message));
        self.announce();
    }

    /// Takes the session for a change: any render in progress is abandoned first.
    fn session_for_change(&self) -> MutexGuard<'_, Session> {
        lock(&self.started).get_or_insert_with(Instant::now);
        self.progress.cancel.store(true, Ordering::Relaxed);
        lock(&self.session)
    }

    /// Re-reads the files and applies the difference; an error is published and the last
    /// good state stays.
    fn reload(&self, watcher: &Mutex<FileWatcher>) {
        let start = Instant::now();
        lock(&self.started).get_or_insert(start);
        let loaded = (self.loader)().map_err(ReloadError::from);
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
            Err(e) => {
                self.fail(&e);
                // A render abandoned for this failed change still has to finish.
                self.dirty.raise();
            }
        }
    }

    fn edit(&self, edit: &Edit) -> Result<(), EditError> {
        let mut session = self.session_for_change();
        if let Err(e) = session.edit(edit) {
            // A render abandoned for this refused edit still has to finish.
            self.dirty.raise();
            return Err(e);
        }
        let info = SceneSummary::of(&session);
        drop(session);
        lock(&self.published).summary.info = info;
        // Also when nothing changed: a render abandoned for the edit has to finish.
        self.dirty.raise();
        self.announce();
        Ok(())
    }

    /// Keeps a coarse image of the state being rendered and tells the listener.
    fn publish_preview(&self, frame: Frame) {
        let generation = {
            let mut p = lock(&self.published);
            let generation = p.summary.generation + 1;
            p.preview = Some((generation, Arc::new(frame)));
            generation
        };
        (self.listener)(Event::Preview { generation });
    }

    /// The loader thread: one reload per burst of changes, until quit.
    fn loader_thread(&self, watcher: &Mutex<FileWatcher>) {
        while !self.quit.load(Ordering::Relaxed) {
            if self.files_changed.take(TICK) {
                self.reload(watcher);
            }
        }
    }

    /// The render worker: renders the newest state whenever there is one, until quit.
    fn render_thread(&self) {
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
                let generation = {
                    let mut p = lock(&self.published);
                    p.summary.generation += 1;
                    p.frame = Some(Arc::new(r.frame));
                    p.summary.rebuilds = r.rebuilds.into();
                    p.summary.timings = steps(&r.timings);
                    p.summary.generation
                };
                let started = lock(&self.started).take().unwrap_or_else(Instant::now);
                self.announce();
                (self.listener)(Event::Image {
                    generation,
                    started,
                });
            }
            // A newer state is on its way, and raised `dirty` again.
            Err(RenderFailure::Cancelled) => {}
            Err(e @ RenderFailure::Scene { .. }) => self.fail(&e),
        }
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;
    use std::sync::mpsc::{channel, Receiver};

    use lumen_render::RenderOptions;

    use super::*;
    use crate::edit::LightRef;

    const SCENE: &str = r#"Scene(
        camera: (eye: (0.0, 1.0, 5.0), look_at: (0.0, 0.5, 0.0), fov_y: 40.0, width: 48, height: 32),
        materials: { "m": (diffuse: (0.7, 0.5, 0.3), k_spec: 0.3) },
        lights: [ Point(position: (2.0, 3.0, 2.0), color: (1.0, 1.0, 1.0)) ],
        objects: [ Sphere(center: (0.0, 0.5, 0.0), radius: 0.5, material: "m") ],
    )"#;

    /// What the listener was told, owned.
    #[derive(Debug, PartialEq)]
    enum Told {
        Image(u64),
        Error(String),
    }

    fn start(path: &Path) -> (Live, Receiver<Told>) {
        let file = path.to_path_buf();
        let loader: Loader = Box::new(move || lumen_load::load(&file, &Default::default()));
        let session = Session::new(
            loader().unwrap(),
            path,
            RenderOptions::default(),
            (None, None),
        );
        let (tx, rx) = channel();
        let listener: Listener = Box::new(move |event| {
            let told = match event {
                Event::Image { generation, .. } => Told::Image(generation),
                Event::Error(m) => Told::Error(m.to_string()),
                _ => return,
            };
            let _ = tx.send(told);
        });
        let live = Live::start(session, loader, "scene.ron".into(), None, listener).unwrap();
        (live, rx)
    }

    fn next(rx: &Receiver<Told>) -> Told {
        rx.recv_timeout(Duration::from_secs(30))
            .expect("nothing published")
    }

    #[test]
    fn saves_are_rendered_rebuilding_what_changed_and_a_broken_save_keeps_the_image() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("scene.ron");
        std::fs::write(&path, SCENE).unwrap();
        let (live, rx) = start(&path);
        assert_eq!(next(&rx), Told::Image(1));
        let first = live.published().frame.clone().unwrap();
        assert_eq!(live.published().summary.rebuilds.materials, 1);
        std::fs::write(&path, SCENE.replace("(0.7, 0.5, 0.3)", "(0.25, 0.6, 0.9)")).unwrap();
        assert_eq!(next(&rx), Told::Image(2));
        let p = live.published().clone();
        assert_eq!(
            (p.summary.rebuilds.materials, p.summary.rebuilds.geometry),
            (2, 1)
        );
        assert!(
            p.frame.as_deref() != Some(&*first),
            "the save changed nothing"
        );
        assert!(p.summary.timings.iter().any(|s| s.step == "load"));
        std::fs::write(&path, "Scene(").unwrap();
        let Told::Error(message) = next(&rx) else {
            panic!("a broken save was not reported")
        };
        assert!(message.contains("scene.ron"), "{message}");
        let p = live.published().clone();
        assert_eq!((p.summary.generation, p.summary.error), (2, Some(message)));
        let mute = Edit::Mute {
            light: LightRef::Index(5),
            muted: true,
        };
        assert!(live.edit(&mute).is_err());
        live.stop();
        assert!(live.is_stopped());
    }
}
