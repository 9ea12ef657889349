//! Ctrl-C (SIGINT), SIGTERM and SIGHUP while rendering: the earlier file at the output path
//! stays as it was, no temporary file is left behind, and lumen says why it stopped.
//!
//! The image is written through a temporary file `.NAME.XXXXXX.tmp` next to the output and
//! renamed into place (`lumen_render::output`). A signal handler thread removes such a file
//! if this process created it, prints `lumen: error: interrupted by SIGINT` and exits with
//! status 128 + the signal number, as shells report a process killed by that signal.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, SystemTime};

use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
use signal_hook::iterator::Signals;

/// From now on, SIGINT, SIGTERM or SIGHUP end the process cleanly, without leaving a
/// temporary file for `output`. If the handler cannot be installed, the signals keep their
/// default action (the render stops and writes nothing).
pub fn clean_up_on_interrupt(output: &Path) {
    let Ok(mut signals) = Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        return;
    };
    let output = output.to_path_buf();
    // Filesystem timestamps lag the clock by up to a tick: allow a second.
    let since = SystemTime::now()
        .checked_sub(Duration::from_secs(1))
        .unwrap_or(SystemTime::UNIX_EPOCH);
    let spawned = std::thread::Builder::new()
        .name("signals".into())
        .spawn(move || {
            if let Some(signal) = signals.forever().next() {
                remove_temporaries(&output, since);
                eprintln!("lumen: error: interrupted by {}", name(signal));
                std::process::exit(128 + signal);
            }
        });
    // Without the thread the default actions stay in place, which also write nothing.
    drop(spawned);
}

/// A flag set by the first SIGINT, SIGTERM or SIGHUP, for commands that stop by themselves
/// (`lumen serve`). Without a handler the signals keep their default action.
pub fn stop_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    if let Ok(mut signals) = Signals::new([SIGINT, SIGTERM, SIGHUP]) {
        let set = Arc::clone(&flag);
        let spawned = std::thread::Builder::new()
            .name("signals".into())
            .spawn(move || {
                if signals.forever().next().is_some() {
                    set.store(true, Ordering::Relaxed);
                }
            });
        drop(spawned);
    }
    flag
}

fn name(signal: i32) -> &'static str {
    match signal {
        SIGINT => "SIGINT",
        SIGTERM => "SIGTERM",
        SIGHUP => "SIGHUP",
        _ => "a signal",
    }
}

/// Removes the temporary files of `output` (`.NAME.*.tmp` in its folder) modified at or
/// after `since`, that is, the ones this process may have created; returns what it removed.
fn remove_temporaries(output: &Path, since: SystemTime) -> Vec<PathBuf> {
    let Some(name) = output.file_name() else {
        return Vec::new();
    };
    let prefix = format!(".{}.", name.to_string_lossy());
    let folder = match output.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let Ok(entries) = std::fs::read_dir(folder) else {
        return Vec::new();
    };
    let mut removed = Vec::new();
    for entry in entries.flatten() {
        let file_name = entry.file_name().to_string_lossy().into_owned();
        if !(file_name.starts_with(&prefix) && file_name.ends_with(".tmp")) {
            continue;
        }
        let recent = entry
            .metadata()
            .and_then(|m| m.modified())
            .is_ok_and(|t| t >= since);
        if recent && std::fs::remove_file(entry.path()).is_ok() {
            removed.push(entry.path());
        }
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_recent_temporaries_of_the_output_are_removed() {
        let dir = tempfile::tempdir().unwrap();
        let p = |n: &str| dir.path().join(n);
        for n in [
            "out.png",
            ".out.png.a1B2c3.tmp",
            ".out.png.zz.tmp",
            ".other.png.a1B2c3.tmp",
            ".out.png.keep",
        ] {
            std::fs::write(p(n), b"x").unwrap();
        }
        let before = SystemTime::now() - Duration::from_secs(60);
        let mut removed = remove_temporaries(&p("out.png"), before);
        removed.sort();
        assert_eq!(
            removed,
            vec![p(".out.png.a1B2c3.tmp"), p(".out.png.zz.tmp")]
        );
        for n in ["out.png", ".other.png.a1B2c3.tmp", ".out.png.keep"] {
            assert!(p(n).exists(), "{n} was removed");
        }
        // A temporary file older than the process is not ours: it stays.
        std::fs::write(p(".out.png.old.tmp"), b"x").unwrap();
        let later = SystemTime::now() + Duration::from_secs(60);
        assert!(remove_temporaries(&p("out.png"), later).is_empty());
        assert!(p(".out.png.old.tmp").exists());
    }
}
