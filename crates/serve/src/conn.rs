//! The connections: hyper's HTTP/1.1 (keep-alive, bounded heads, a head read timeout that
//! also closes idle keep-alive connections) on a small tokio runtime, a write timeout for
//! clients that stop reading, and a cap on open connections that makes room by closing the
//! longest idle one (then the oldest event stream) instead of refusing the newcomer.
//!
//! The routes ([`crate::http`]) are synchronous: those that may wait for the world (locked
//! while a render runs) are answered on tokio's blocking threads, so the runtime's own threads
//! only ever take short locks.

use std::collections::HashMap;
use std::future::Future;
use std::io;
use std::pin::Pin;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::task::{Context, Poll};
use std::time::{Duration, Instant};

use http_body_util::{Either, Full};
use hyper::body::{Bytes, Incoming};
use hyper::service::service_fn;
use hyper_util::rt::{TokioIo, TokioTimer};
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::oneshot;

use crate::backend::Shared;
use crate::http::{self, Hosts, Plan};
use crate::sse::Events;
use crate::wire::{self, Request, IO_TIMEOUT, MAX_HEAD, MAX_HEADERS};

/// A response body: in memory, or an event stream.
type Body = Either<Full<Bytes>, Events>;

/// Connections held open at once; past it the longest idle one is closed to make room.
pub const MAX_CONNECTIONS: usize = 512;
/// Threads that may wait for the world at once (probes, layers, edits); more wait in line.
pub const BLOCKING_THREADS: usize = 8;
/// How long an unused blocking thread lingers before it ends.
const THREAD_KEEP_ALIVE: Duration = Duration::from_secs(2);

/// What a connection is doing, for choosing whom to close when the cap is reached.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Activity {
    /// Between requests (or before the first): closed first.
    Idle,
    /// Streaming events: closed when there is no idle one.
    Events,
    /// Answering a request: never closed for room (it has its own timeouts).
    Busy,
}

struct Entry {
    activity: Activity,
    since: Instant,
    close: Option<oneshot::Sender<()>>,
}

/// The open connections.
#[derive(Default)]
struct Registry {
    /// The next id, and the connections by id.
    inner: Mutex<(u64, HashMap<u64, Entry>)>,
}

impl Registry {
    fn lock(&self) -> std::sync::MutexGuard<'_, (u64, HashMap<u64, Entry>)> {
        self.inner.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Registers a new connection (closing another first when at the cap); its id and the
    /// signal that asks it to close.
    fn open(&self) -> (u64, oneshot::Receiver<()>) {
        let mut guard = self.lock();
        let (next, conns) = &mut *guard;
        if conns.len() >= MAX_CONNECTIONS {
            let victim = conns
                .iter()
                .filter(|(_, e)| e.activity != Activity::Busy && e.close.is_some())
                .min_by_key(|(id, e)| (e.activity, e.since, **id))
                .map(|(id, _)| *id);
            if let Some(close) = victim.and_then(|id| conns.get_mut(&id)?.close.take()) {
                let _ = close.send(());
            }
        }
        let (tx, rx) = oneshot::channel();
        let id = *next;
        *next += 1;
        conns.insert(
            id,
            Entry {
                activity: Activity::Idle,
                since: Instant::now(),
                close: Some(tx),
            },
        );
        (id, rx)
    }

    fn set(&self, id: u64, activity: Activity) {
        if let Some(e) = self.lock().1.get_mut(&id) {
            e.activity = activity;
            e.since = Instant::now();
        }
    }

    fn close(&self, id: u64) {
        self.lock().1.remove(&id);
    }

    #[cfg(test)]
    fn len(&self) -> usize {
        self.lock().1.len()
    }
}

/// Accepts connections on `listener` until `stop` is set; returns once every task is gone
/// (or after a second for those that hang on).
pub fn serve(
    listener: std::net::TcpListener,
    shared: Arc<Shared>,
    hosts: Arc<Hosts>,
    stop: &AtomicBool,
) -> io::Result<()> {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .max_blocking_threads(BLOCKING_THREADS)
        .thread_keep_alive(THREAD_KEEP_ALIVE)
        .thread_name("lumen-http")
        .enable_io()
        .enable_time()
        .build()?;
    listener.set_nonblocking(true)?;
    let result = runtime.block_on(async {
        let listener = TcpListener::from_std(listener)?;
        let registry = Arc::new(Registry::default());
        let mut tick = tokio::time::interval(Duration::from_millis(100));
        while !stop.load(Ordering::Relaxed) {
            tokio::select! {
                accepted = listener.accept() => match accepted {
                    Ok((stream, _)) => {
                        let (id, close) = registry.open();
                        let c = Client {
                            shared: Arc::clone(&shared),
                            hosts: Arc::clone(&hosts),
                            registry: Arc::clone(&registry),
                            id,
                        };
                        tokio::spawn(c.run(stream, close));
                    }
                    // A connection reset before it was accepted, or out of descriptors for now.
                    Err(_) => tokio::time::sleep(Duration::from_millis(10)).await,
                },
                _ = tick.tick() => {}
            }
        }
        Ok(())
    });
    runtime.shutdown_timeout(Duration::from_secs(1));
    result
}

/// One connection's task.
struct Client {
    shared: Arc<Shared>,
    hosts: Arc<Hosts>,
    registry: Arc<Registry>,
    id: u64,
}

impl Client {
    async fn run(self, stream: TcpStream, close: oneshot::Receiver<()>) {
        let _ = stream.set_nodelay(true);
        let io = TokioIo::new(WriteTimeout::new(stream, IO_TIMEOUT));
        let this = Arc::new(self);
        let service = {
            let this = Arc::clone(&this);
            service_fn(move |request| {
                let this = Arc::clone(&this);
                async move { this.respond(request).await }
            })
        };
        let connection = hyper::server::conn::http1::Builder::new()
            .timer(TokioTimer::new())
            .header_read_timeout(IO_TIMEOUT)
            .max_header_size(MAX_HEAD)
            .max_headers(MAX_HEADERS)
            .serve_connection(io, service);
        // Closed for room, or done (the client left, timed out or broke the protocol).
        tokio::select! {
            _ = connection => {}
            _ = close => {}
        }
        this.registry.close(this.id);
    }

    async fn respond(
        &self,
        request: hyper::Request<Incoming>,
    ) -> Result<hyper::Response<Body>, io::Error> {
        self.registry.set(self.id, Activity::Busy);
        let answer = self.answer(request).await;
        let activity = match &answer {
            Ok(r) if matches!(r.body(), Either::Right(_)) => Activity::Events,
            _ => Activity::Idle,
        };
        self.registry.set(self.id, activity);
        answer
    }

    async fn answer(
        &self,
        request: hyper::Request<Incoming>,
    ) -> Result<hyper::Response<Body>, io::Error> {
        let request = match Request::read(request, http::MAX_BODY).await {
            Ok(r) => r,
            // Gone or stalled: an error closes the connection without an answer.
            Err(refusal) if refusal.status == 0 => {
                return Err(io::Error::new(io::ErrorKind::TimedOut, refusal.message))
            }
            Err(refusal) => return Ok(wire::refusal(&refusal).map(Either::Left)),
        };
        let answer = match http::plan(&self.shared, &self.hosts, &request) {
            Plan::Now(answer) => answer,
            Plan::Events => {
                let first = Events::state_event(&self.shared.state_line());
                let events = self.shared.hub.subscribe(first);
                let head = [
                    ("Content-Type", "text/event-stream"),
                    ("Cache-Control", "no-store"),
                ];
                let r = wire::response(200, &head, Vec::new());
                return Ok(r.map(|_| Either::Right(events)));
            }
            Plan::Blocking => {
                let shared = Arc::clone(&self.shared);
                let job = tokio::task::spawn_blocking(move || http::answer(&shared, &request));
                job.await.unwrap_or_else(|_| {
                    http::Answer::text(500, "the request failed inside the server")
                })
            }
        };
        Ok(answer.into_response().map(Either::Left))
    }
}

/// A stream whose writes fail once they have waited `limit` for the client to take bytes:
/// a client that stops reading holds its connection only that long.
struct WriteTimeout {
    stream: TcpStream,
    limit: Duration,
    stalled: Option<Pin<Box<tokio::time::Sleep>>>,
}

impl WriteTimeout {
    fn new(stream: TcpStream, limit: Duration) -> WriteTimeout {
        WriteTimeout {
            stream,
            limit,
            stalled: None,
        }
    }

    /// `Pending` turned into an error once the stall has lasted `limit`.
    fn watch<T>(&mut self, cx: &mut Context<'_>, poll: Poll<io::Result<T>>) -> Poll<io::Result<T>> {
        if poll.is_ready() {
            self.stalled = None;
            return poll;
        }
        let limit = self.limit;
        let stalled = self
            .stalled
            .get_or_insert_with(|| Box::pin(tokio::time::sleep(limit)));
        match stalled.as_mut().poll(cx) {
            Poll::Ready(()) => Poll::Ready(Err(io::Error::new(
                io::ErrorKind::TimedOut,
                "the client stopped reading",
            ))),
            Poll::Pending => Poll::Pending,
        }
    }
}

impl AsyncRead for WriteTimeout {
    fn poll_read(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<io::Result<()>> {
        Pin::new(&mut self.stream).poll_read(cx, buf)
    }
}

impl AsyncWrite for WriteTimeout {
    fn poll_write(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &[u8],
    ) -> Poll<io::Result<usize>> {
        let poll = Pin::new(&mut self.stream).poll_write(cx, buf);
        self.watch(cx, poll)
    }

    fn poll_write_vectored(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        bufs: &[io::IoSlice<'_>],
    ) -> Poll<io::Result<usize>> {
        let poll = Pin::new(&mut self.stream).poll_write_vectored(cx, bufs);
        self.watch(cx, poll)
    }

    fn is_write_vectored(&self) -> bool {
        self.stream.is_write_vectored()
    }

    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let poll = Pin::new(&mut self.stream).poll_flush(cx);
        self.watch(cx, poll)
    }

    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let poll = Pin::new(&mut self.stream).poll_shutdown(cx);
        self.watch(cx, poll)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cap_closes_the_longest_idle_connection_first() {
        let registry = Registry::default();
        let mut closes = Vec::new();
        for _ in 0..MAX_CONNECTIONS {
            closes.push(registry.open());
        }
        // The first is busy, the second streams events, the third is the longest idle.
        registry.set(closes[0].0, Activity::Busy);
        registry.set(closes[1].0, Activity::Events);
        for (id, _) in &closes[3..] {
            registry.set(*id, Activity::Idle);
        }
        let _newcomer = registry.open();
        let closed: Vec<u64> = closes
            .iter_mut()
            .filter_map(|(id, rx)| rx.try_recv().is_ok().then_some(*id))
            .collect();
        assert_eq!(closed, vec![closes[2].0]);
        assert_eq!(registry.len(), MAX_CONNECTIONS + 1);
    }
}
