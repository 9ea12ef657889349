//! Server-Sent Events, written by hand: each client has its own thread and a short queue,
//! and a client whose queue is full (it stopped reading) is dropped, so that publishing an
//! update never waits for any client.

use std::io::Write;
use std::sync::mpsc::{sync_channel, Receiver, RecvTimeoutError, SyncSender, TrySendError};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

/// Events a client may have waiting before it is dropped.
const QUEUE: usize = 16;
/// A comment line this often keeps proxies and the browser from closing an idle stream.
const PING: Duration = Duration::from_secs(15);

/// The clients listening to `/events`.
#[derive(Default)]
pub struct Hub {
    clients: Mutex<Vec<SyncSender<Arc<String>>>>,
}

impl Hub {
    /// A new client's queue.
    pub fn subscribe(&self) -> Receiver<Arc<String>> {
        let (tx, rx) = sync_channel(QUEUE);
        self.lock().push(tx);
        rx
    }

    /// Sends `event: NAME` with `data` (one line of JSON) to every client; drops the ones
    /// that are gone or too far behind.
    pub fn publish(&self, name: &str, data: &str) {
        let message = Arc::new(format!("event: {name}\ndata: {data}\n\n"));
        self.lock()
            .retain(|tx| match tx.try_send(Arc::clone(&message)) {
                Ok(()) => true,
                Err(TrySendError::Full(_)) | Err(TrySendError::Disconnected(_)) => false,
            });
    }

    /// Clients listening now.
    pub fn len(&self) -> usize {
        self.lock().len()
    }

    /// Whether no client listens.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Vec<SyncSender<Arc<String>>>> {
        self.clients.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// Streams the events of `rx` to `out` (the raw connection) until the client goes away or
/// the hub drops it; `first` is sent at once (the current state).
pub fn stream(mut out: Box<dyn Write + Send>, rx: Receiver<Arc<String>>, first: &str) {
    let head = "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n";
    if write_all(&mut out, head).is_err() || write_all(&mut out, first).is_err() {
        return;
    }
    loop {
        let message = match rx.recv_timeout(PING) {
            Ok(m) => m,
            Err(RecvTimeoutError::Timeout) => Arc::new(": ping\n\n".to_string()),
            Err(RecvTimeoutError::Disconnected) => return,
        };
        if write_all(&mut out, &message).is_err() {
            return;
        }
    }
}

fn write_all(out: &mut Box<dyn Write + Send>, s: &str) -> std::io::Result<()> {
    out.write_all(s.as_bytes())?;
    out.flush()
}
