//! Running lumen from Python: with the GIL released, on this process's pool, and, for
//! renders, interruptible by Ctrl-C.
//!
//! Python runs signal handlers only on the main thread and only when that thread asks, so a
//! render runs on a worker thread while the calling thread waits without the GIL, waking
//! every [`POLL`] to ask (`check_signals`). On KeyboardInterrupt it sets the render's cancel
//! flag: the tiles not yet started (8x8 pixels) are skipped, those in flight finish, the
//! session keeps no frame and renders that state again next time.

use std::sync::atomic::Ordering;
use std::sync::{Condvar, Mutex, MutexGuard, PoisonError};
use std::time::Duration;

use lumen_render::Progress;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

use crate::pool;

/// How often a waiting render call checks for Ctrl-C.
const POLL: Duration = Duration::from_millis(40);

/// The error of a pool that could not be made.
pub fn pool_error(e: pool::PoolError) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// Locks `mutex` without holding the GIL while it waits: a render holding it may need the
/// GIL back (to check signals) before it lets go.
pub fn lock<'a, T>(py: Python<'_>, mutex: &'a Mutex<T>) -> MutexGuard<'a, T>
where
    T: Send,
{
    loop {
        match mutex.try_lock() {
            Ok(guard) => return guard,
            Err(std::sync::TryLockError::Poisoned(p)) => return p.into_inner(),
            Err(std::sync::TryLockError::WouldBlock) => {
                // Wait detached until it is free, then try again with the GIL.
                py.detach(|| drop(mutex.lock().unwrap_or_else(PoisonError::into_inner)));
            }
        }
    }
}

/// Runs `f` on the pool of `threads` threads with the GIL released (not interruptible: for
/// loads, edits and other short work).
pub fn detached<T: Send>(
    py: Python<'_>,
    threads: Option<usize>,
    f: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    py.detach(|| pool::install(threads, f)).map_err(pool_error)
}

/// Set once by the worker when it is done.
#[derive(Default)]
struct Done {
    done: Mutex<bool>,
    wake: Condvar,
}

impl Done {
    fn set(&self) {
        *self.done.lock().unwrap_or_else(PoisonError::into_inner) = true;
        self.wake.notify_all();
    }

    /// Waits up to `timeout`; whether the worker is done.
    fn wait(&self, timeout: Duration) -> bool {
        let done = self.done.lock().unwrap_or_else(PoisonError::into_inner);
        let (done, _) = self
            .wake
            .wait_timeout_while(done, timeout, |d| !*d)
            .unwrap_or_else(PoisonError::into_inner);
        *done
    }
}

/// A Python callable told `(done, total)` rows while a render runs (`render(progress=...)`).
pub struct Report<'py> {
    /// Called with two ints; an exception it raises cancels the render, as Ctrl-C does.
    pub call: Bound<'py, PyAny>,
    /// The rows of the whole render.
    pub total: u64,
}

impl Report<'_> {
    fn tell(&self, progress: &Progress) -> PyResult<()> {
        let done = progress.rows_done.load(Ordering::Relaxed).min(self.total);
        self.call.call1((done, self.total)).map(drop)
    }
}

/// Runs `f(progress)` on the pool of `threads` threads, on a worker thread, while this thread
/// waits without the GIL and checks for signals (and tells `report` the rows done); a
/// KeyboardInterrupt (or any exception a signal handler or `report` raises) cancels
/// `progress`, waits for the worker and is returned.
pub fn interruptible<T: Send>(
    py: Python<'_>,
    threads: Option<usize>,
    report: Option<&Report<'_>>,
    f: impl FnOnce(&Progress) -> T + Send,
) -> PyResult<T> {
    let pool = pool::pool(threads).map_err(pool_error)?;
    let progress = Progress::default();
    let done = Done::default();
    std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            let out = pool.install(|| f(&progress));
            done.set();
            out
        });
        let mut interrupted = None;
        while !py.detach(|| done.wait(POLL)) {
            let told = report.map_or(Ok(()), |r| r.tell(&progress));
            if let Err(e) = py.check_signals().and(told) {
                progress.cancel.store(true, Ordering::Relaxed);
                interrupted = Some(e);
                break;
            }
        }
        let out = py.detach(|| worker.join());
        if let (None, Some(r)) = (&interrupted, report) {
            interrupted = r.tell(&progress).err();
        }
        match (interrupted, out) {
            (Some(e), _) => Err(e),
            (None, Ok(out)) => Ok(out),
            (None, Err(_)) => Err(PyRuntimeError::new_err(
                "lumen: internal error: the render thread panicked",
            )),
        }
    })
}
