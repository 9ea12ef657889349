//! Many connections at once: idle ones and event streams that are never read neither
//! starve the page nor stay held once they go.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

use super::{showcase_text, Served, PATIENCE};

/// The open file descriptors and threads of process `pid` (Linux's `/proc`).
fn fds_and_threads(pid: u32) -> (usize, usize) {
    let fds = std::fs::read_dir(format!("/proc/{pid}/fd"))
        .unwrap()
        .count();
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    let threads = status
        .lines()
        .find_map(|l| l.strip_prefix("Threads:"))
        .and_then(|n| n.trim().parse().ok())
        .unwrap();
    (fds, threads)
}

/// The descriptors and threads once they stop changing (a connection just answered may
/// still be closing).
fn settled(pid: u32) -> (usize, usize) {
    let mut last = fds_and_threads(pid);
    let mut same = 0;
    let start = Instant::now();
    while same < 5 && start.elapsed() < PATIENCE {
        std::thread::sleep(Duration::from_millis(100));
        let now = fds_and_threads(pid);
        same = if now == last { same + 1 } else { 0 };
        last = now;
    }
    last
}

/// Polls `f` until it holds (or the patience runs out); says whether it did.
fn eventually(f: impl Fn() -> bool) -> bool {
    let start = Instant::now();
    while start.elapsed() < PATIENCE {
        if f() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    false
}

#[test]
fn a_crowd_of_idle_and_stalled_connections_neither_starves_the_page_nor_stays_held() {
    let s = Served::start();
    let pid = s.child.id();
    let host = s.host();
    let (fds, threads) = settled(pid);
    // 200 connections that never send a byte, 50 event streams that are never read.
    let mut crowd: Vec<TcpStream> = (0..200)
        .map(|_| TcpStream::connect(("127.0.0.1", s.port)).unwrap())
        .collect();
    for _ in 0..50 {
        let mut c = TcpStream::connect(("127.0.0.1", s.port)).unwrap();
        write!(c, "GET /events HTTP/1.1\r\nHost: {host}\r\n\r\n").unwrap();
        crowd.push(c);
    }
    // Every one of them is held by the server (one descriptor each) before we ask.
    assert!(
        eventually(|| fds_and_threads(pid).0 >= fds + 250),
        "the server did not take the crowd: {} fds, {fds} before",
        fds_and_threads(pid).0
    );
    // An update reaches the stalled streams meanwhile.
    s.save_by_rename(&showcase_text().replace("k_spec: 0.4", "k_spec: 0.9"));
    for path in ["/api/state", "/", "/api/state", "/app.js"] {
        let start = Instant::now();
        let r = s.get(path);
        let took = start.elapsed();
        assert_eq!(r.status, 200, "{path}: {}", r.text());
        // A functional bound (the old server answered 503 for ~15 s), not a speed figure.
        assert!(took < Duration::from_secs(1), "{path} took {took:?}");
    }
    s.wait(|st| st["generation"].as_u64() >= Some(2));
    assert_eq!(s.get("/api/probe?x=80&y=60").status, 200);
    drop(crowd);
    assert!(
        eventually(|| fds_and_threads(pid).0 <= fds),
        "descriptors still held: {} against {fds}",
        fds_and_threads(pid).0
    );
    // (Blocking threads end 2 s after their last job.)
    assert!(
        eventually(|| fds_and_threads(pid).1 <= threads),
        "threads still held: {} against {threads}",
        fds_and_threads(pid).1
    );
}

#[test]
fn past_the_cap_the_longest_idle_connection_makes_room_for_the_newcomer() {
    let s = Served::start();
    let cap = lumen_serve::MAX_CONNECTIONS;
    let first = TcpStream::connect(("127.0.0.1", s.port)).unwrap();
    // Ordered: the first is the longest idle once the others arrive.
    std::thread::sleep(Duration::from_millis(200));
    let crowd: Vec<TcpStream> = (0..cap + 10)
        .map(|_| TcpStream::connect(("127.0.0.1", s.port)).unwrap())
        .collect();
    let started = Instant::now();
    first
        .set_read_timeout(Some(Duration::from_secs(30)))
        .unwrap();
    let closed = (&first).read(&mut [0u8; 16]);
    assert!(matches!(closed, Ok(0)), "{closed:?}");
    // Closed for room, well before its 10 s head timeout.
    assert!(
        started.elapsed() < Duration::from_secs(5),
        "{:?}",
        started.elapsed()
    );
    // Past the cap, the page still answers.
    assert_eq!(s.get("/api/state").status, 200);
    let pid = s.child.id();
    let fds = std::fs::read_dir(format!("/proc/{pid}/fd"))
        .unwrap()
        .count();
    assert!(fds < cap + 40, "{fds} descriptors held past a cap of {cap}");
    drop(crowd);
}

#[test]
fn a_download_that_is_never_read_is_closed_after_the_write_timeout() {
    // 1920x1080: the beauty layer is 24.9 MB, more than the sockets' buffers hold.
    let text = showcase_text()
        .replace("width: 160", "width: 1920")
        .replace("height: 90", "height: 1080");
    let (dir, scene) = super::scene_dir(&text);
    let s = Served::start_on(dir, scene, &[]);
    let pid = s.child.id();
    let (fds, _) = settled(pid);
    let mut c = TcpStream::connect(("127.0.0.1", s.port)).unwrap();
    write!(
        c,
        "GET /api/layer?name=beauty HTTP/1.1\r\nHost: {}\r\n\r\n",
        s.host()
    )
    .unwrap();
    let asked = Instant::now();
    assert!(eventually(|| fds_and_threads(pid).0 > fds));
    // The server lets go of it once the client has taken nothing for 10 s.
    assert!(
        eventually(|| fds_and_threads(pid).0 <= fds),
        "the stalled download is still held"
    );
    assert!(
        asked.elapsed() >= Duration::from_secs(9),
        "{:?}",
        asked.elapsed()
    );
    // What the client can still read is what the buffers held, not the whole layer.
    let mut got = Vec::new();
    c.set_read_timeout(Some(PATIENCE)).unwrap();
    let _ = c.read_to_end(&mut got);
    assert!(got.len() < 1920 * 1080 * 12, "{} bytes", got.len());
    assert_eq!(s.get("/api/state").status, 200);
}
