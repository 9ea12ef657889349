//! A progress bar on stderr for renders that take more than a moment.

use std::sync::atomic::Ordering;
use std::sync::mpsc;
use std::time::Duration;

use lumen_render::Progress;

/// A progress bar on stderr that appears only if the render takes more than a moment.
pub struct ProgressBar {
    stop: Option<mpsc::Sender<()>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl ProgressBar {
    /// Starts watching `progress`; the bar shows after 400 ms, and goes when dropped.
    pub fn start(progress: Progress, rows: u32) -> ProgressBar {
        let (stop, stopped) = mpsc::channel::<()>();
        let thread = std::thread::spawn(move || {
            // Quick renders finish before the bar would show: no flicker.
            let waited = stopped.recv_timeout(Duration::from_millis(400));
            if !matches!(waited, Err(mpsc::RecvTimeoutError::Timeout)) {
                return;
            }
            let bar = indicatif::ProgressBar::new(rows as u64);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{spinner} rendering [{bar:40}] {pos}/{len} rows, {eta} left",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            loop {
                bar.set_position(progress.rows_done.load(Ordering::Relaxed));
                match stopped.recv_timeout(Duration::from_millis(100)) {
                    Err(mpsc::RecvTimeoutError::Timeout) => continue,
                    _ => break,
                }
            }
            bar.finish_and_clear();
        });
        ProgressBar {
            stop: Some(stop),
            thread: Some(thread),
        }
    }
}

impl Drop for ProgressBar {
    fn drop(&mut self) {
        drop(self.stop.take());
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
