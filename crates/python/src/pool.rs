//! Thread pools owned by this process, never rayon's global one.
//!
//! Why: after `fork`, a child has only the thread that forked, but rayon's global pool (a
//! static) still believes its workers exist, so the child's first parallel loop waits for
//! them forever. Every parallel call of the bindings runs inside [`install`] on a pool made
//! by this process, found by its id: a forked child sees another id, drops nothing of the
//! parent's (those threads are not there to stop) and makes its own.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, PoisonError};

use rayon::ThreadPool;

/// The pools of one process: its id and a pool per thread count.
struct Pools {
    pid: u32,
    by_threads: HashMap<usize, Arc<ThreadPool>>,
}

static POOLS: Mutex<Option<Pools>> = Mutex::new(None);

/// Why a pool could not be made.
#[derive(Debug, thiserror::Error)]
#[error("cannot start {threads} render threads: {why}")]
pub struct PoolError {
    /// The thread count asked for.
    pub threads: usize,
    /// The system's reason.
    pub why: String,
}

/// The thread count for `threads`: the machine's cores when `None`, as rayon's global pool
/// would have.
pub fn thread_count(threads: Option<usize>) -> usize {
    threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// This process's pool of `thread_count(threads)` threads, made on first use.
pub fn pool(threads: Option<usize>) -> Result<Arc<ThreadPool>, PoolError> {
    let n = thread_count(threads);
    let pid = std::process::id();
    // The lock is held only to look up or insert: a fork while another thread holds it is
    // the one case it cannot cover (as with any lock).
    let mut pools = POOLS.lock().unwrap_or_else(PoisonError::into_inner);
    if pools.as_ref().is_some_and(|p| p.pid != pid) {
        // A forked child: the parent's pools have no threads here, so there is nothing to
        // stop; leak them (one small struct per fork) rather than signal absent workers.
        std::mem::forget(pools.take());
    }
    let pools = pools.get_or_insert_with(|| Pools {
        pid,
        by_threads: HashMap::new(),
    });
    if let Some(pool) = pools.by_threads.get(&n) {
        return Ok(Arc::clone(pool));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .thread_name(|i| format!("lumen-{i}"))
        .build()
        .map_err(|e| PoolError {
            threads: n,
            why: e.to_string(),
        })?;
    let pool = Arc::new(pool);
    pools.by_threads.insert(n, Arc::clone(&pool));
    Ok(pool)
}

/// Runs `f` on this process's pool of `threads` threads: every rayon loop inside it (the
/// pass, the BVH build, mesh reading, PNG conversion) runs there.
pub fn install<T: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> T + Send,
) -> Result<T, PoolError> {
    Ok(pool(threads)?.install(f))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pools_are_kept_per_thread_count_and_run_there() {
        let a = pool(Some(2)).unwrap();
        let b = pool(Some(2)).unwrap();
        assert!(Arc::ptr_eq(&a, &b));
        let c = pool(Some(1)).unwrap();
        assert!(!Arc::ptr_eq(&a, &c));
        assert_eq!(install(Some(1), rayon::current_num_threads).unwrap(), 1);
        assert_eq!(install(Some(2), rayon::current_num_threads).unwrap(), 2);
        // Not rayon's global pool: its workers are not this pool's.
        let inside = install(Some(2), || rayon::current_thread_index().is_some()).unwrap();
        assert!(inside);
        assert_eq!(thread_count(Some(3)), 3);
        assert!(thread_count(None) >= 1);
    }
}
