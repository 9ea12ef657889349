//! `serve-soak`: what a long session and a crowd of connections leave behind in a real
//! `lumen serve` process, read from `/proc/PID/status` (VmRSS, Threads) and `/proc/PID/fd`.
//!
//! - `soak`: 1,000 saves of the scene file in a row (two texts alternating, each save waited
//!   for until its image is published), then 1,000 edits through `POST /api/edit` (a light's
//!   position, two values alternating, each waited for likewise); the figures at the start,
//!   after the first 100 of each and after all of them.
//! - `connections`: the time `/api/state` and `/` take to answer, alone and with 200 idle
//!   connections and 50 event streams that are never read open at once; then the crowd goes,
//!   and how long the descriptors and threads take to come back to where they were.
//!
//! Linux only (it reads `/proc`); every connection is to 127.0.0.1.
//!
//! ```sh
//! cargo build --release && cargo run --release -p lumen-bench --bin serve-soak -- soak
//! cargo run --release -p lumen-bench --bin serve-soak -- connections
//! ```

use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use serde_json::Value;

const USAGE: &str =
    "usage: serve-soak soak|connections [--lumen PATH] [--count N] [--dir DIR] [--size WxH]";

struct Args {
    mode: String,
    lumen: PathBuf,
    count: usize,
    dir: PathBuf,
    size: (u32, u32),
}

fn parse_args() -> Result<Args, String> {
    let mut it = std::env::args().skip(1);
    let mode = it.next().ok_or(USAGE)?;
    let mut args = Args {
        mode,
        lumen: PathBuf::from("target/release/lumen"),
        count: 1000,
        dir: std::env::temp_dir().join("lumen-serve-soak"),
        size: (320, 180),
    };
    while let Some(a) = it.next() {
        let mut value = || it.next().ok_or(format!("{a} needs a value\n{USAGE}"));
        match a.as_str() {
            "--lumen" => args.lumen = PathBuf::from(value()?),
            "--count" => args.count = value()?.parse().map_err(|e| format!("--count: {e}"))?,
            "--dir" => args.dir = PathBuf::from(value()?),
            "--size" => {
                let v = value()?;
                let (w, h) = v.split_once('x').ok_or(format!("--size {v}: use WxH"))?;
                let n = |s: &str| s.parse::<u32>().map_err(|e| format!("--size: {e}"));
                args.size = (n(w)?, n(h)?);
            }
            _ => return Err(USAGE.into()),
        }
    }
    Ok(args)
}

/// What `/proc` says of a process.
#[derive(Clone, Copy, Debug)]
struct Figures {
    rss_kib: u64,
    fds: usize,
    threads: u64,
}

fn figures(pid: u32) -> Result<Figures, String> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status"))
        .map_err(|e| format!("/proc/{pid}/status: {e}"))?;
    let field = |name: &str| -> Result<u64, String> {
        status
            .lines()
            .find_map(|l| l.strip_prefix(name))
            .and_then(|v| v.split_whitespace().next()?.parse().ok())
            .ok_or(format!("no {name} in /proc/{pid}/status"))
    };
    let fds = std::fs::read_dir(format!("/proc/{pid}/fd"))
        .map_err(|e| format!("/proc/{pid}/fd: {e}"))?
        .count();
    Ok(Figures {
        rss_kib: field("VmRSS:")?,
        fds,
        threads: field("Threads:")?,
    })
}

mod served;
use served::Served as Server;

/// The showcase at `size`, with its mesh beside it in `dir`; the scene file's path.
fn showcase(dir: &Path, size: (u32, u32)) -> Result<(PathBuf, String), String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let text = std::fs::read_to_string(root.join("scenes/showcase.ron"))
        .map_err(|e| e.to_string())?
        .replace("width: 640", &format!("width: {}", size.0))
        .replace("height: 360", &format!("height: {}", size.1));
    std::fs::create_dir_all(dir.join("meshes")).map_err(|e| e.to_string())?;
    std::fs::copy(
        root.join("scenes/meshes/blob.obj"),
        dir.join("meshes/blob.obj"),
    )
    .map_err(|e| e.to_string())?;
    let scene = dir.join("scene.ron");
    std::fs::write(&scene, &text).map_err(|e| e.to_string())?;
    Ok((scene, text))
}

impl Server {
    /// Starts the server and waits for its first image.
    fn started(lumen: &Path, scene: &Path) -> Result<Server, String> {
        let mut server = Server::start(lumen, scene)?;
        server.state_at(1)?;
        Ok(server)
    }

    fn pid(&self) -> u32 {
        self.child.id()
    }

    /// Waits for a state event with an image at or past `generation`.
    fn state_at(&mut self, generation: u64) -> Result<Value, String> {
        loop {
            let (name, v) = self.next_event()?;
            if name == "state" && v["generation"].as_u64() >= Some(generation) {
                return Ok(v);
            }
        }
    }

    /// One request on a connection of its own: the status and the body.
    fn request(&self, method: &str, path: &str, body: &str) -> Result<(u16, Vec<u8>), String> {
        let mut s = TcpStream::connect(("127.0.0.1", self.port)).map_err(|e| e.to_string())?;
        s.set_read_timeout(Some(Duration::from_secs(60)))
            .map_err(|e| e.to_string())?;
        let host = format!("127.0.0.1:{}", self.port);
        write!(
            s,
            "{method} {path} HTTP/1.1\r\nHost: {host}\r\nOrigin: http://{host}\r\n\
             Connection: close\r\nContent-Length: {}\r\n\r\n{body}",
            body.len()
        )
        .map_err(|e| e.to_string())?;
        let mut bytes = Vec::new();
        s.read_to_end(&mut bytes).map_err(|e| e.to_string())?;
        let status = std::str::from_utf8(bytes.get(9..12).unwrap_or_default())
            .ok()
            .and_then(|s| s.parse().ok())
            .ok_or("not an HTTP answer")?;
        let at = bytes.windows(4).position(|w| w == b"\r\n\r\n").unwrap_or(0);
        Ok((status, bytes.split_off(at + 4)))
    }
}

fn row(label: &str, f: Figures, reference: Option<Figures>) {
    let change = reference.map_or("".to_string(), |r| {
        format!(
            "{:+.1} %",
            (f.rss_kib as f64 / r.rss_kib as f64 - 1.0) * 100.0
        )
    });
    println!(
        "| {label} | {:.1} | {change} | {} | {} |",
        f.rss_kib as f64 / 1024.0,
        f.fds,
        f.threads
    );
}

fn soak(args: &Args) -> Result<(), String> {
    let (scene, text) = showcase(&args.dir, args.size)?;
    let mut server = Server::started(&args.lumen, &scene)?;
    let pid = server.pid();
    let other = text.replace("k_spec: 0.4", "k_spec: 0.9");
    let start = figures(pid)?;
    println!(
        "showcase at {}x{}, {} saves then {} edits, each waited for until its image is out",
        args.size.0, args.size.1, args.count, args.count
    );
    println!();
    println!("| after | RSS MiB | against the first 100 | fds | threads |");
    println!("|---|---|---|---|---|");
    row("start", start, None);
    let mut generation = 1;
    let saves_s = soak_phase(&mut server, args.count, "saves", &mut generation, |_, i| {
        // Saved as editors do: a new file renamed over the old one.
        let tmp = scene.with_extension("ron.tmp");
        std::fs::write(&tmp, if i % 2 == 0 { &other } else { &text }).map_err(|e| e.to_string())?;
        std::fs::rename(&tmp, &scene).map_err(|e| e.to_string())
    })?;
    let edits_s = soak_phase(
        &mut server,
        args.count,
        "edits",
        &mut generation,
        |server, i| {
            let x = if i % 2 == 0 { 1.5 } else { -1.5 };
            let body = format!(r#"{{"light": 1, "field": "position", "value": [{x}, 2.5, 1.0]}}"#);
            let (status, answer) = server.request("POST", "/api/edit", &body)?;
            if status != 202 {
                return Err(format!(
                    "edit {i}: {status} {}",
                    String::from_utf8_lossy(&answer)
                ));
            }
            Ok(())
        },
    )?;
    println!();
    println!(
        "{} saves in {saves_s:.0} s, {} edits in {edits_s:.0} s; {generation} images in all",
        args.count, args.count
    );
    Ok(())
}

/// Runs `step(server, i)` for `i` in `0..count`, each waited for until the image of the
/// generation after `generation` is out; prints the figures after the first 100 steps and after
/// the last (against the first 100); returns the seconds it took.
fn soak_phase(
    server: &mut Server,
    count: usize,
    what: &str,
    generation: &mut u64,
    mut step: impl FnMut(&Server, usize) -> Result<(), String>,
) -> Result<f64, String> {
    let pid = server.pid();
    let mut at_100 = None;
    let clock = Instant::now();
    for i in 0..count {
        step(server, i)?;
        *generation = server.state_at(*generation + 1)?["generation"]
            .as_u64()
            .unwrap_or(*generation + 1);
        if i + 1 == 100 {
            let f = figures(pid)?;
            row(&format!("100 {what}"), f, None);
            at_100 = Some(f);
        }
    }
    let seconds = clock.elapsed().as_secs_f64();
    row(&format!("{count} {what}"), figures(pid)?, at_100);
    Ok(seconds)
}

/// Times `path` `n` times: the median and the slowest ms, and the statuses seen.
fn time_requests(server: &Server, path: &str, n: usize) -> Result<(f64, f64, String), String> {
    let mut times = Vec::with_capacity(n);
    let mut statuses = Vec::new();
    for _ in 0..n {
        let start = Instant::now();
        // No answer at all (a reset, a refusal before the request was read) counts as 0.
        let status = server.request("GET", path, "").map_or(0, |(s, _)| s);
        times.push(start.elapsed().as_secs_f64() * 1e3);
        if !statuses.contains(&status) {
            statuses.push(status);
        }
    }
    times.sort_by(f64::total_cmp);
    let statuses = statuses
        .iter()
        .map(u16::to_string)
        .collect::<Vec<_>>()
        .join(", ");
    Ok((times[n / 2], times[n - 1], statuses))
}

/// Waits up to a minute for `done`; the seconds it took, or `None`.
fn settle(pid: u32, done: impl Fn(Figures) -> bool) -> Result<Option<f64>, String> {
    settle_within(pid, Duration::from_secs(60), done)
}

/// Waits up to `limit` for `done`; the seconds it took, or `None`.
fn settle_within(
    pid: u32,
    limit: Duration,
    done: impl Fn(Figures) -> bool,
) -> Result<Option<f64>, String> {
    let start = Instant::now();
    while start.elapsed() < limit {
        if done(figures(pid)?) {
            return Ok(Some(start.elapsed().as_secs_f64()));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    Ok(None)
}

fn connections(args: &Args) -> Result<(), String> {
    let (scene, _) = showcase(&args.dir, args.size)?;
    let server = Server::started(&args.lumen, &scene)?;
    let pid = server.pid();
    let host = format!("127.0.0.1:{}", server.port);
    // Warm: a blocking thread's first job, the page's files.
    server.request("GET", "/api/probe?x=1&y=1", "")?;
    server.request("GET", "/", "")?;
    std::thread::sleep(Duration::from_secs(3));
    let base = figures(pid)?;
    println!("| connections open | request | median ms | slowest ms | statuses |");
    println!("|---|---|---|---|---|");
    for path in ["/api/state", "/"] {
        let (median, max, statuses) = time_requests(&server, path, 20)?;
        println!("| none | `{path}` | {median:.2} | {max:.2} | {statuses} |");
    }
    let mut crowd = Vec::new();
    for _ in 0..200 {
        crowd.push(TcpStream::connect(("127.0.0.1", server.port)).map_err(|e| e.to_string())?);
    }
    for _ in 0..50 {
        let mut c = TcpStream::connect(("127.0.0.1", server.port)).map_err(|e| e.to_string())?;
        // (A server that refused the connection already may have closed it.)
        let _ = write!(c, "GET /events HTTP/1.1\r\nHost: {host}\r\n\r\n");
        crowd.push(c);
    }
    let opened = Instant::now();
    // (A server that refuses some of them never holds all 250: measured after 5 s then.)
    let _ = settle_within(pid, Duration::from_secs(5), |f| f.fds >= base.fds + 250)?;
    let held = figures(pid)?;
    for path in ["/api/state", "/"] {
        let (median, max, statuses) = time_requests(&server, path, 20)?;
        println!("| 200 idle + 50 unread SSE | `{path}` | {median:.2} | {max:.2} | {statuses} |");
    }
    let asked = opened.elapsed().as_secs_f64();
    // How long the page stays locked out, if it is (the server before hyper: about 15 s).
    let mut first_200 = None;
    while opened.elapsed() < Duration::from_secs(60) {
        if server
            .request("GET", "/api/state", "")
            .is_ok_and(|r| r.0 == 200)
        {
            first_200 = Some(opened.elapsed().as_secs_f64());
            break;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    drop(crowd);
    let fds_back = settle(pid, |f| f.fds <= base.fds)?;
    let threads_back = settle(pid, |f| f.threads <= base.threads)?;
    let after = figures(pid)?;
    let secs = |s: Option<f64>| s.map_or("not within 60 s".into(), |s| format!("{s:.2} s"));
    println!();
    println!(
        "(all asked within {asked:.1} s of opening the crowd; the first 200 from /api/state \
         {} after it)",
        secs(first_200)
    );
    println!();
    println!("| | fds | threads | RSS MiB |");
    println!("|---|---|---|---|");
    for (label, f) in [
        ("before", base),
        ("crowd open", held),
        ("after it went", after),
    ] {
        println!(
            "| {label} | {} | {} | {:.1} |",
            f.fds,
            f.threads,
            f.rss_kib as f64 / 1024.0
        );
    }
    println!();
    println!(
        "descriptors back to {} in {}, threads back to {} in {}",
        base.fds,
        secs(fds_back),
        base.threads,
        secs(threads_back)
    );
    Ok(())
}

fn main() -> ExitCode {
    let result = parse_args().and_then(|args| match args.mode.as_str() {
        "soak" => soak(&args),
        "connections" => connections(&args),
        _ => Err(USAGE.into()),
    });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("serve-soak: {e}");
            ExitCode::FAILURE
        }
    }
}
