//! Server-Sent Events: each client has a short queue, filled without waiting by whoever
//! publishes (the render and loader threads), and a client whose queue is full (it stopped
//! reading, and its socket's buffer is full too) is dropped, so that publishing never waits
//! for any client. A dropped client's stream ends; one that cannot even take that is closed by
//! the connection's write timeout ([`crate::conn`]).

use std::future::Future;
use std::pin::Pin;
use std::sync::{Mutex, PoisonError};
use std::task::{Context, Poll};
use std::time::Duration;

use hyper::body::{Body, Bytes, Frame};
use tokio::sync::mpsc::{channel, error::TrySendError, Receiver, Sender};

/// Events a client may have waiting before it is dropped.
pub const QUEUE: usize = 16;
/// A comment line this often keeps proxies and the browser from closing an idle stream.
const PING: Duration = Duration::from_secs(15);

/// The clients listening to `/events`.
#[derive(Default)]
pub struct Hub {
    clients: Mutex<Vec<Sender<Bytes>>>,
}

impl Hub {
    /// A new client's stream, which starts with `first` (the current state).
    pub fn subscribe(&self, first: String) -> Events {
        let (tx, rx) = channel(QUEUE);
        self.lock().push(tx);
        Events {
            first: Some(Bytes::from(first)),
            rx,
            // Made on the first poll, inside the runtime.
            ping: None,
        }
    }

    /// Sends `event: NAME` with `data` (one line of JSON) to every client; drops the ones
    /// that are gone or too far behind.
    pub fn publish(&self, name: &str, data: &str) {
        let message = Bytes::from(format!("event: {name}\ndata: {data}\n\n"));
        self.lock().retain(|tx| match tx.try_send(message.clone()) {
            Ok(()) => true,
            Err(TrySendError::Full(_)) | Err(TrySendError::Closed(_)) => false,
        });
    }

    /// Clients listening now (as of the last publish: a client gone since still counts).
    pub fn len(&self) -> usize {
        self.lock().len()
    }

    /// Whether no client listens.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Vec<Sender<Bytes>>> {
        self.clients.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// One client's event stream, as a response body: the first event, then each one published,
/// a ping when nothing came for a while; it ends when the hub drops the client.
pub struct Events {
    first: Option<Bytes>,
    rx: Receiver<Bytes>,
    ping: Option<Pin<Box<tokio::time::Sleep>>>,
}

impl Events {
    /// The event `event: state` with `data`, as [`Hub::subscribe`] takes its first one.
    pub fn state_event(data: &str) -> String {
        format!("event: state\ndata: {data}\n\n")
    }
}

impl Body for Events {
    type Data = Bytes;
    type Error = std::convert::Infallible;

    fn poll_frame(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
    ) -> Poll<Option<Result<Frame<Bytes>, Self::Error>>> {
        if let Some(first) = self.first.take() {
            return Poll::Ready(Some(Ok(Frame::data(first))));
        }
        let next = match self.rx.poll_recv(cx) {
            Poll::Ready(Some(message)) => message,
            Poll::Ready(None) => return Poll::Ready(None),
            Poll::Pending => {
                let ping = self
                    .ping
                    .get_or_insert_with(|| Box::pin(tokio::time::sleep(PING)));
                if ping.as_mut().poll(cx).is_pending() {
                    return Poll::Pending;
                }
                Bytes::from_static(b": ping\n\n")
            }
        };
        // The next ping comes a full interval after this event.
        self.ping = None;
        Poll::Ready(Some(Ok(Frame::data(next))))
    }
}
