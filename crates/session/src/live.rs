//! A session kept live in the background while its files are edited (`lumen serve`,
//! `lumen render --watch`): the scene's files are watched ([`crate::watch`]); a loader
//! thread re-reads them after each burst of saves and hands the difference to the session's
//! render worker ([`crate::worker`], which the notebook inspector runs on alone).

use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::edit::Edit;
use crate::watch::{FileWatcher, WatchError};
pub use crate::worker::{lock, Event, Listener, Published, Signal};
use crate::worker::{Core, Source, Worker, TICK};
use crate::{ms, EditError, LoadError, Loader, Session};

/// Why a reload published an error instead of a new state.
#[derive(Debug, thiserror::Error)]
enum ReloadError {
    #[error(transparent)]
    Load(#[from] LoadError),
    #[error(transparent)]
    Scene(#[from] lumen_scene::SceneError),
}

/// What the loader thread works with.
struct Reloader {
    core: Arc<Core<Session>>,
    loader: Loader,
    files_changed: Signal,
}

/// A session with a loader thread, a render worker and a file watcher; stopped on drop.
pub struct Live {
    worker: Worker<Session>,
    loader_thread: Mutex<Option<JoinHandle<()>>>,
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
        let worker = Worker::start(
            Arc::new(Mutex::new(session)),
            scene,
            preview_after,
            listener,
        );
        let reloader = Arc::new(Reloader {
            core: Arc::clone(worker.core()),
            loader,
            files_changed: Signal::default(),
        });
        let notify = Arc::clone(&reloader);
        let mut watcher = FileWatcher::new(move || notify.files_changed.raise())?;
        watcher.watch(&files)?;
        let watcher = Arc::new(Mutex::new(watcher));
        let (r, w) = (Arc::clone(&reloader), Arc::clone(&watcher));
        let loader_thread = std::thread::spawn(move || r.loader_thread(&w));
        Ok(Live {
            worker,
            loader_thread: Mutex::new(Some(loader_thread)),
            _watcher: watcher,
        })
    }

    /// The session, for reading the world (probes, AOVs); a render holds it meanwhile.
    pub fn session(&self) -> MutexGuard<'_, Session> {
        self.worker.owner()
    }

    /// What is published; never held across a render.
    pub fn published(&self) -> MutexGuard<'_, Published> {
        self.worker.published()
    }

    /// Applies an in-memory edit (a render in progress is abandoned) and renders it; the
    /// reason it was refused otherwise.
    pub fn edit(&self, edit: &Edit) -> Result<(), EditError> {
        self.worker.change(|session| session.edit(edit).map(drop))
    }

    /// Stops the threads (abandoning a render in progress) and waits for them.
    pub fn stop(&self) {
        self.worker.stop();
        if let Some(t) = lock(&self.loader_thread).take() {
            let _ = t.join();
        }
    }

    /// Whether [`Live::stop`] was called.
    pub fn is_stopped(&self) -> bool {
        self.worker.is_stopped()
    }
}

impl Drop for Live {
    fn drop(&mut self) {
        self.stop();
    }
}

impl Reloader {
    /// Re-reads the files and applies the difference; an error is published and the last
    /// good state stays.
    fn reload(&self, watcher: &Mutex<FileWatcher>) {
        let start = Instant::now();
        self.core.change_started(start);
        let loaded = (self.loader)().map_err(ReloadError::from);
        let load_ms = ms(start);
        let result = loaded.and_then(|loaded| {
            let files = loaded.files.clone();
            let mut hold = self.core.hold();
            let mut session = self.core.owner();
            let report = session.reload(loaded, load_ms)?;
            hold.changed(&session);
            drop(session);
            // New includes or meshes are watched from now on; a failure keeps the old set.
            let _ = lock(watcher).watch(&files);
            Ok((report, hold))
        });
        match result {
            Ok((report, hold)) => {
                self.core.clear_errors();
                // Saved without a change: nothing to render, but a cleared error shows;
                // otherwise the image announces the new state.
                hold.announce_on_drop(report.is_empty());
            }
            // A render abandoned for this failed change still has to finish (the hold's drop
            // woke the worker).
            Err(e) => self.core.fail(&e.to_string(), Source::Load),
        }
    }

    /// The loader thread: one reload per burst of changes, until quit.
    fn loader_thread(&self, watcher: &Mutex<FileWatcher>) {
        while !self.core.quit.load(std::sync::atomic::Ordering::SeqCst) {
            if self.files_changed.take(TICK) {
                self.reload(watcher);
            }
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
