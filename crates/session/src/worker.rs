//! The render worker every live front end runs on (`lumen serve`, `lumen render --watch`
//! through [`crate::live::Live`], and the notebook inspector): one thread that renders the
//! newest state of a session shared with its owner, abandoning a render in progress when the
//! owner needs the session ([`Worker::hold`]: an edit, or a read that must not wait for a
//! whole render) and starting it again after; coarse previews after slow renders. What it
//! publishes is told to a [`Listener`] and kept in [`Published`].
//!
//! Superseding is race-free: a [`Hold`] counts itself before it cancels the render, and the
//! worker, having taken the session, clears the cancel flag before it looks at that count,
//! so a cancel is never lost to a render that starts just after it.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use lumen_render::preview::PreviewSink;
use lumen_render::{Frame, Progress};

use crate::summary::{steps, SceneSummary, Summary};
use crate::{RenderFailure, Rendered, Session};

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

/// What the worker tells its listener, on its own threads (no lock is held).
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

/// Told of everything the worker publishes.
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

/// What a worker renders: a session, or a front end's state around one.
pub trait Owner: Send + 'static {
    /// The session.
    fn session(&self) -> &Session;

    /// The session, to change.
    fn session_mut(&mut self) -> &mut Session;

    /// Brings the session to what the worker shows (a front end's standing options and
    /// size) before the worker decides whether to render.
    fn prepare(&mut self) {}

    /// Renders the session (a front end may run it on its own thread pool).
    fn render(&mut self, progress: &Progress) -> Result<Rendered, RenderFailure> {
        self.session_mut().render(progress)
    }

    /// The message a failed render publishes.
    fn describe(&self, failure: &RenderFailure) -> String {
        failure.to_string()
    }
}

impl Owner for Session {
    fn session(&self) -> &Session {
        self
    }

    fn session_mut(&mut self) -> &mut Session {
        self
    }
}

/// How often the threads look at the quit flag.
pub(crate) const TICK: Duration = Duration::from_millis(200);

/// What set the published error, and so what clears it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Source {
    /// A reload: the next good reload clears it.
    Load,
    /// A render: the next finished render clears it (or a good reload).
    Render,
    /// A refused edit ([`Worker::refuse`]): the next applied change clears it.
    Edit,
}

/// Whether a render is owed, and whether one is under way.
#[derive(Default)]
struct Work {
    /// Set by the start, changes and abandoned renders; cleared when a render is taken on.
    due: bool,
    /// Between taking a render on and telling the listener how it ended.
    rendering: bool,
}

pub(crate) struct Core<T> {
    owner: Arc<Mutex<T>>,
    published: Mutex<Published>,
    /// What set `published.summary.error` (locked inside `published`).
    source: Mutex<Option<Source>>,
    progress: Progress,
    dirty: Signal,
    work: Mutex<Work>,
    settled: Condvar,
    /// Holds waiting for or holding the session: no render starts meanwhile.
    holds: AtomicUsize,
    pub(crate) quit: AtomicBool,
    listener: Listener,
    /// When the oldest change not yet in an image was noticed.
    started: Mutex<Option<Instant>>,
}

/// The render worker over a session shared with its owner; stopped on drop.
pub struct Worker<T: Owner = Session> {
    core: Arc<Core<T>>,
    thread: Mutex<Option<JoinHandle<()>>>,
}

/// The session held for its owner: the render under way is abandoned, none starts until the
/// hold is dropped, and then the worker renders again if a render is owed.
pub struct Hold<T: Owner> {
    core: Arc<Core<T>>,
    /// Tell the listener the summary when dropped.
    announce: bool,
}

impl<T: Owner> Worker<T> {
    /// Starts rendering `owner`'s session; `scene` is the scene as the user named it,
    /// `preview_after` when a coarse image comes first (`None`: never).
    pub fn start(
        owner: Arc<Mutex<T>>,
        scene: String,
        preview_after: Option<Duration>,
        listener: Listener,
    ) -> Worker<T> {
        let summary = Summary {
            scene,
            info: SceneSummary::of(lock(&owner).session()),
            ..Default::default()
        };
        let core = Arc::new(Core {
            owner,
            published: Mutex::new(Published {
                summary,
                ..Default::default()
            }),
            source: Mutex::new(None),
            progress: Progress::default(),
            dirty: Signal::default(),
            work: Mutex::new(Work {
                due: true,
                rendering: false,
            }),
            settled: Condvar::new(),
            holds: AtomicUsize::new(0),
            quit: AtomicBool::new(false),
            listener,
            started: Mutex::new(Some(Instant::now())),
        });
        if let Some(after) = preview_after {
            // Weak: the sink lives in the session, which the core holds.
            let weak = Arc::downgrade(&core);
            let sink = PreviewSink(Arc::new(move |frame: Frame| {
                if let Some(core) = weak.upgrade() {
                    core.publish_preview(frame);
                }
            }));
            lock(&core.owner).session_mut().set_preview(after, sink);
        }
        let c = Arc::clone(&core);
        let thread = std::thread::spawn(move || c.render_thread());
        core.dirty.raise();
        Worker {
            core,
            thread: Mutex::new(Some(thread)),
        }
    }

    pub(crate) fn core(&self) -> &Arc<Core<T>> {
        &self.core
    }

    /// The owner, for reading the world (probes, AOVs); a render holds it meanwhile.
    pub fn owner(&self) -> MutexGuard<'_, T> {
        lock(&self.core.owner)
    }

    /// What is published; never held across a render.
    pub fn published(&self) -> MutexGuard<'_, Published> {
        lock(&self.core.published)
    }

    /// Abandons the render under way and keeps the worker from starting one until the
    /// returned hold is dropped; the caller then takes the owner's lock (without waiting for
    /// more than the tiles in flight).
    pub fn hold(&self) -> Hold<T> {
        self.core.hold()
    }

    /// Applies `change` to the owner (a render under way is abandoned) and, if it succeeds,
    /// publishes the scene's new summary and renders it.
    pub fn change<R, E>(&self, change: impl FnOnce(&mut T) -> Result<R, E>) -> Result<R, E> {
        let mut hold = self.hold();
        let mut owner = lock(&self.core.owner);
        let out = change(&mut owner);
        if out.is_ok() {
            hold.changed(owner.session());
        }
        out
    }

    /// Tells the listener the summary as it is now.
    pub fn announce(&self) {
        self.core.announce();
    }

    /// Publishes why an edit was refused; the next applied change clears it.
    pub fn refuse(&self, message: &str) {
        self.core.fail(message, Source::Edit);
    }

    /// Waits up to `timeout` until no render is owed or under way (its listener told);
    /// whether it came to that (also when stopped).
    pub fn wait_idle(&self, timeout: Duration) -> bool {
        let work = lock(&self.core.work);
        let (work, _) = self
            .core
            .settled
            .wait_timeout_while(work, timeout, |w| {
                !self.is_stopped() && (w.due || w.rendering)
            })
            .unwrap_or_else(PoisonError::into_inner);
        self.is_stopped() || !(work.due || work.rendering)
    }

    /// Stops the thread (abandoning a render in progress) and waits for it.
    pub fn stop(&self) {
        self.core.stop();
        if let Some(t) = lock(&self.thread).take() {
            let _ = t.join();
        }
    }

    /// Stops the thread without waiting for it: it ends after the tiles in flight.
    pub fn stop_soon(&self) {
        self.core.stop();
        lock(&self.thread).take();
    }

    /// Whether [`Worker::stop`] was called.
    pub fn is_stopped(&self) -> bool {
        self.core.quit.load(Ordering::SeqCst)
    }
}

impl<T: Owner> Drop for Worker<T> {
    fn drop(&mut self) {
        self.stop();
    }
}

impl<T: Owner> Hold<T> {
    /// The held session changed (it is `session` now): its summary is published when the
    /// hold is dropped, a render is owed, and a refused edit's error is cleared.
    pub fn changed(&mut self, session: &Session) {
        let info = SceneSummary::of(session);
        lock(&self.core.started).get_or_insert_with(Instant::now);
        {
            let mut p = lock(&self.core.published);
            p.summary.info = info;
            self.core.clear_error(&mut p, &[Source::Edit]);
        }
        lock(&self.core.work).due = true;
        self.announce = true;
    }

    /// Lets go, telling the listener the summary only if `announce` (a change whose image
    /// will tell it anyway need not).
    pub fn announce_on_drop(mut self, announce: bool) {
        self.announce = announce;
    }
}

impl<T: Owner> Drop for Hold<T> {
    fn drop(&mut self) {
        self.core.holds.fetch_sub(1, Ordering::SeqCst);
        if self.announce {
            self.core.announce();
        }
        self.core.dirty.raise();
    }
}

impl<T: Owner> Core<T> {
    pub(crate) fn hold(self: &Arc<Self>) -> Hold<T> {
        self.holds.fetch_add(1, Ordering::SeqCst);
        self.progress.cancel.store(true, Ordering::SeqCst);
        Hold {
            core: Arc::clone(self),
            announce: false,
        }
    }

    pub(crate) fn owner(&self) -> MutexGuard<'_, T> {
        lock(&self.owner)
    }

    fn stop(&self) {
        self.quit.store(true, Ordering::SeqCst);
        self.progress.cancel.store(true, Ordering::SeqCst);
        self.settled.notify_all();
    }

    /// Notes when a change began (a reload's load, before it takes the session).
    pub(crate) fn change_started(&self, at: Instant) {
        lock(&self.started).get_or_insert(at);
    }

    /// Tells the listener the summary as it is now.
    pub(crate) fn announce(&self) {
        let summary = lock(&self.published).summary.clone();
        (self.listener)(Event::State(&summary));
    }

    /// Publishes a failure from `source`; the message is what every front end shows.
    pub(crate) fn fail(&self, message: &str, source: Source) {
        {
            let mut p = lock(&self.published);
            p.summary.error = Some(message.to_string());
            *lock(&self.source) = Some(source);
        }
        (self.listener)(Event::Error(message));
        self.announce();
    }

    /// Clears the published error if one of `sources` set it.
    fn clear_error(&self, p: &mut Published, sources: &[Source]) {
        let mut source = lock(&self.source);
        if source.is_some_and(|s| sources.contains(&s)) {
            p.summary.error = None;
            *source = None;
        }
    }

    /// Clears the published error, whatever set it (a good reload).
    pub(crate) fn clear_errors(&self) {
        let mut p = lock(&self.published);
        self.clear_error(&mut p, &[Source::Load, Source::Render, Source::Edit]);
    }

    /// Marks a render owed (one abandoned for a hold).
    fn owe_render(&self) {
        lock(&self.work).due = true;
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

    /// Renders the newest state whenever one is owed, until quit.
    fn render_thread(&self) {
        while !self.quit.load(Ordering::SeqCst) {
            if self.dirty.take(TICK) {
                self.render_once();
            }
        }
        self.settled.notify_all();
    }

    /// Takes a render on if one is owed and no hold waits, with the owner locked.
    fn take_on(&self) -> bool {
        // Cleared before the holds are counted: a hold counted after this look cancels
        // after this store, so the render sees it.
        self.progress.cancel.store(false, Ordering::SeqCst);
        if self.holds.load(Ordering::SeqCst) > 0 || self.quit.load(Ordering::SeqCst) {
            return false;
        }
        let mut work = lock(&self.work);
        let due = std::mem::take(&mut work.due);
        work.rendering = due;
        due
    }

    fn render_once(&self) {
        let mut owner = lock(&self.owner);
        if !self.take_on() {
            return;
        }
        owner.prepare();
        let needed = owner.session().is_stale() || lock(&self.published).frame.is_none();
        let result = needed.then(|| owner.render(&self.progress));
        let message = match &result {
            Some(Err(e @ RenderFailure::Scene { .. })) => Some(owner.describe(e)),
            _ => None,
        };
        drop(owner);
        match result {
            None => {}
            Some(Ok(r)) => self.publish_image(r),
            // A hold abandoned it: render again once the hold is dropped.
            Some(Err(RenderFailure::Cancelled)) => self.owe_render(),
            Some(Err(RenderFailure::Scene { .. })) => {
                self.fail(message.as_deref().unwrap_or_default(), Source::Render);
            }
        }
        lock(&self.work).rendering = false;
        self.settled.notify_all();
    }

    fn publish_image(&self, r: Rendered) {
        let generation = {
            let mut p = lock(&self.published);
            p.summary.generation += 1;
            p.frame = Some(Arc::new(r.frame));
            p.summary.rebuilds = r.rebuilds.into();
            p.summary.timings = steps(&r.timings);
            self.clear_error(&mut p, &[Source::Render]);
            p.summary.generation
        };
        let started = lock(&self.started).take().unwrap_or_else(Instant::now);
        self.announce();
        (self.listener)(Event::Image {
            generation,
            started,
        });
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use lumen_render::RenderOptions;

    use super::*;
    use crate::edit::{Edit, LightField, LightRef};

    const SCENE: &str = r#"Scene(
        camera: (eye: (0.0, 1.0, 5.0), look_at: (0.0, 0.5, 0.0), fov_y: 40.0, width: 640, height: 480),
        materials: { "m": (diffuse: (0.7, 0.5, 0.3), k_spec: 0.3) },
        lights: [ Point(name: "lamp", position: (2.0, 3.0, 2.0), color: (1.0, 1.0, 1.0)) ],
        objects: [ Sphere(center: (0.0, 0.5, 0.0), radius: 0.5, material: "m") ],
    )"#;

    fn session() -> Session {
        let origin = Path::new("scene.ron");
        let loaded = lumen_scene::Loaded {
            scene: lumen_scene::format::from_str(SCENE).unwrap(),
            desc: lumen_scene::parse(SCENE, origin).unwrap(),
            files: vec![origin.to_path_buf()],
            meshes: Default::default(),
            warnings: Vec::new(),
        };
        let options = RenderOptions {
            sampling: lumen_render::sampling::Sampling::Stratified(16),
            ..RenderOptions::default()
        };
        Session::new(loaded, origin, options, (None, None))
    }

    fn recolor(session: &mut Session, color: (f64, f64, f64)) -> Result<(), crate::EditError> {
        let field = LightField::Color(color);
        let light = LightRef::Index(0);
        session.edit(&Edit::Light { light, field }).map(drop)
    }

    fn start() -> Worker<Session> {
        let owner = Arc::new(Mutex::new(session()));
        Worker::start(owner, "scene.ron".into(), None, Box::new(|_| {}))
    }

    fn wait(worker: &Worker<Session>) {
        assert!(
            worker.wait_idle(Duration::from_secs(60)),
            "the worker never settled"
        );
    }

    #[test]
    fn a_change_made_while_held_supersedes_the_render_under_way() {
        let worker = start();
        // Held at once: the first render is abandoned (or never started), so no image of the
        // scene before the change is ever published.
        worker.change(|s| recolor(s, (0.2, 0.3, 0.9))).unwrap();
        wait(&worker);
        let p = worker.published().clone();
        assert_eq!(p.summary.generation, 1);
        let mut expected = session();
        recolor(&mut expected, (0.2, 0.3, 0.9)).unwrap();
        let frame = expected.render(&Progress::default()).unwrap().frame;
        assert_eq!(p.frame.as_deref(), Some(&frame));
        // A read (a hold with no change) renders nothing again.
        drop(worker.hold());
        wait(&worker);
        assert_eq!(worker.published().summary.generation, 1);
        worker.stop();
        assert!(worker.is_stopped() && worker.wait_idle(Duration::ZERO));
    }

    #[test]
    fn errors_are_cleared_by_what_follows_their_cause() {
        let worker = start();
        wait(&worker);
        worker.refuse("no light 7");
        assert_eq!(
            worker.published().summary.error.as_deref(),
            Some("no light 7")
        );
        // A finished render leaves a refused edit's message; an applied change clears it.
        worker.change(|s| recolor(s, (0.5, 0.5, 0.5))).unwrap();
        let error = worker.published().summary.error.clone();
        assert_eq!(error, None);
        wait(&worker);
        assert_eq!(worker.published().summary.generation, 2);
        // A refused change publishes nothing and owes no render.
        let mute = Edit::Mute {
            light: LightRef::Index(5),
            muted: true,
        };
        let refused = worker.change(|s| s.edit(&mute));
        assert!(refused.is_err());
        wait(&worker);
        let p = worker.published().clone();
        assert_eq!((p.summary.generation, p.summary.error), (2, None));
    }
}
