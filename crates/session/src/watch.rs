//! Watching the scene's files: their folders are watched (editors that save by writing a
//! new file and renaming it over the old one replace the file, which a watch on the file
//! itself would lose), and only events on the scene's own files count.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use notify::{RecommendedWatcher, RecursiveMode};
use notify_debouncer_mini::{new_debouncer, DebounceEventResult, Debouncer};

/// How long the files must be quiet before a change is reported: editors write in steps.
pub const DEBOUNCE: Duration = Duration::from_millis(25);

/// Why watching failed.
#[derive(Debug, thiserror::Error)]
#[error("cannot watch {path}: {source}")]
pub struct WatchError {
    /// The folder.
    pub path: String,
    /// The watcher's error.
    pub source: notify::Error,
}

/// What identifies a version of a file: its size and modification time (`None`: missing).
type Stamp = Option<(u64, Option<std::time::SystemTime>)>;

fn stamp(path: &Path) -> Stamp {
    let m = std::fs::metadata(path).ok()?;
    Some((m.len(), m.modified().ok()))
}

/// Calls a function (on the watcher's thread) whenever one of a set of files changes.
///
/// The folders' events include files being opened (by our own loader, too), so an event
/// counts only when the file's size or modification time differs from what was last seen.
pub struct FileWatcher {
    debouncer: Debouncer<RecommendedWatcher>,
    dirs: BTreeSet<PathBuf>,
    files: Arc<Mutex<BTreeMap<PathBuf, Stamp>>>,
}

/// The absolute form of `path` with its folder resolved (the file itself may be missing
/// for a moment during a save by rename).
fn key(path: &Path) -> PathBuf {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let dir = dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf());
    match path.file_name() {
        Some(name) => dir.join(name),
        None => dir,
    }
}

impl FileWatcher {
    /// A watcher that calls `on_change` after changes to the files given to [`Self::watch`].
    pub fn new(on_change: impl Fn() + Send + 'static) -> Result<FileWatcher, WatchError> {
        let files: Arc<Mutex<BTreeMap<PathBuf, Stamp>>> = Arc::default();
        let watched = Arc::clone(&files);
        let handler = move |result: DebounceEventResult| {
            let Ok(events) = result else { return };
            let mut files = watched.lock().unwrap_or_else(PoisonError::into_inner);
            let mut changed = false;
            for e in events {
                if let Some(seen) = files.get_mut(&key(&e.path)) {
                    let now = stamp(&e.path);
                    if *seen != now {
                        *seen = now;
                        changed = true;
                    }
                }
            }
            drop(files);
            if changed {
                on_change();
            }
        };
        let debouncer = new_debouncer(DEBOUNCE, handler).map_err(|source| WatchError {
            path: String::new(),
            source,
        })?;
        Ok(FileWatcher {
            debouncer,
            dirs: BTreeSet::new(),
            files,
        })
    }

    /// Watches exactly `files` from now on (their folders are added as needed).
    pub fn watch(&mut self, files: &[PathBuf]) -> Result<(), WatchError> {
        let keys: BTreeSet<PathBuf> = files.iter().map(|f| key(f)).collect();
        for k in &keys {
            let Some(dir) = k.parent() else { continue };
            if self.dirs.contains(dir) {
                continue;
            }
            self.debouncer
                .watcher()
                .watch(dir, RecursiveMode::NonRecursive)
                .map_err(|source| WatchError {
                    path: dir.display().to_string(),
                    source,
                })?;
            self.dirs.insert(dir.to_path_buf());
        }
        let mut files = self.files.lock().unwrap_or_else(PoisonError::into_inner);
        // Files already watched keep their stamp: a save since it was taken still counts.
        files.retain(|k, _| keys.contains(k));
        for k in keys {
            files.entry(k.clone()).or_insert_with(|| stamp(&k));
        }
        Ok(())
    }
}
