//! `lumen serve` over real HTTP: the real binary on port 0, requests written by hand over a
//! TCP stream (so that Host and Origin can be anything), files edited as an editor would.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::util::{lumen, root};

mod api;
mod connections;

/// A server on a copy of the showcase (small, so that renders are quick) in a temp folder.
struct Served {
    child: Child,
    port: u16,
    scene: PathBuf,
    _dir: tempfile::TempDir,
}

/// The showcase at 160x90, meshes beside it.
fn showcase_text() -> String {
    std::fs::read_to_string(root().join("scenes/showcase.ron"))
        .unwrap()
        .replace("width: 640", "width: 160")
        .replace("height: 360", "height: 90")
}

/// A temp folder with `text` as `scene.ron` and the showcase's mesh beside it.
fn scene_dir(text: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("meshes")).unwrap();
    let mesh = root().join("scenes/meshes/blob.obj");
    std::fs::copy(mesh, dir.path().join("meshes/blob.obj")).unwrap();
    let scene = dir.path().join("scene.ron");
    std::fs::write(&scene, text).unwrap();
    (dir, scene)
}

/// The PNG `lumen render` writes for the scene `text` (with the showcase's mesh beside it).
fn cli_png(text: &str) -> Vec<u8> {
    let (_dir, scene) = scene_dir(text);
    render_png(&scene)
}

/// The PNG `lumen render` writes of `scene` (beside it, as `SCENE.png`).
fn render_png(scene: &Path) -> Vec<u8> {
    let png = scene.with_extension("png");
    let cli = lumen(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
        "-q",
    ]);
    assert!(
        cli.status.success(),
        "{}",
        String::from_utf8_lossy(&cli.stderr)
    );
    std::fs::read(&png).unwrap()
}

/// How long a test waits for the server to show an update (the machine may be busy).
const PATIENCE: Duration = Duration::from_secs(60);

impl Served {
    fn start() -> Served {
        Served::start_with(&[])
    }

    /// A server with these further arguments.
    fn start_with(extra: &[&str]) -> Served {
        let (dir, scene) = scene_dir(&showcase_text());
        Served::start_on(dir, scene, extra)
    }

    /// A server on `scene`, a file in `dir` (which the server then owns).
    fn start_on(dir: tempfile::TempDir, scene: PathBuf, extra: &[&str]) -> Served {
        let mut child = Command::new(env!("CARGO_BIN_EXE_lumen"))
            .args(["serve", scene.to_str().unwrap(), "--port", "0"])
            .args(extra)
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("lumen serve starts");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        let port = line
            .trim()
            .strip_prefix("http://127.0.0.1:")
            .and_then(|r| r.strip_suffix('/'))
            .and_then(|p| p.parse().ok())
            .unwrap_or_else(|| panic!("not the URL line: {line:?}"));
        let served = Served {
            child,
            port,
            scene,
            _dir: dir,
        };
        served.wait(|s| s["generation"].as_u64() >= Some(1));
        served
    }

    fn host(&self) -> String {
        format!("127.0.0.1:{}", self.port)
    }

    /// One request with exactly these headers (and a body); the status and body back.
    fn raw(&self, method: &str, path: &str, headers: &[(&str, &str)], body: &[u8]) -> Reply {
        let mut s = TcpStream::connect(("127.0.0.1", self.port)).unwrap();
        s.set_read_timeout(Some(PATIENCE)).unwrap();
        let mut head = format!("{method} {path} HTTP/1.1\r\nConnection: close\r\n");
        for (k, v) in headers {
            head.push_str(&format!("{k}: {v}\r\n"));
        }
        head.push_str(&format!("Content-Length: {}\r\n\r\n", body.len()));
        s.write_all(head.as_bytes()).unwrap();
        s.write_all(body).unwrap();
        let mut bytes = Vec::new();
        s.read_to_end(&mut bytes).unwrap();
        Reply::parse(&bytes)
    }

    fn get(&self, path: &str) -> Reply {
        self.raw("GET", path, &[("Host", &self.host())], b"")
    }

    fn state(&self) -> Value {
        let r = self.get("/api/state");
        assert_eq!(r.status, 200);
        serde_json::from_slice(&r.body).unwrap()
    }

    /// Polls the state until `done` holds; returns it.
    fn wait(&self, done: impl Fn(&Value) -> bool) -> Value {
        let start = Instant::now();
        loop {
            let s = self.state();
            if done(&s) {
                return s;
            }
            assert!(start.elapsed() < PATIENCE, "no such state came: {s}");
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// `POST /api/edit` with `json`, from the page's own origin.
    fn edit(&self, json: &str) -> Reply {
        let (host, origin) = (self.host(), format!("http://{}", self.host()));
        let headers = [
            ("Host", host.as_str()),
            ("Origin", origin.as_str()),
            ("Content-Type", "application/json"),
        ];
        self.raw("POST", "/api/edit", &headers, json.as_bytes())
    }

    /// Saves the scene as editors that write a new file and rename it do.
    fn save_by_rename(&self, text: &str) {
        let tmp = self.scene.with_extension("ron.swp");
        std::fs::write(&tmp, text).unwrap();
        std::fs::rename(&tmp, &self.scene).unwrap();
    }
}

impl Drop for Served {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

struct Reply {
    status: u16,
    headers: Vec<(String, String)>,
    body: Vec<u8>,
}

impl Reply {
    fn parse(bytes: &[u8]) -> Reply {
        let split = bytes
            .windows(4)
            .position(|w| w == b"\r\n\r\n")
            .expect("a header");
        let head = String::from_utf8_lossy(&bytes[..split]).into_owned();
        let mut lines = head.lines();
        let status = lines
            .next()
            .unwrap()
            .split(' ')
            .nth(1)
            .unwrap()
            .parse()
            .unwrap();
        let headers = lines
            .filter_map(|l| l.split_once(':'))
            .map(|(k, v)| (k.trim().to_ascii_lowercase(), v.trim().to_string()))
            .collect();
        Reply {
            status,
            headers,
            body: bytes[split + 4..].to_vec(),
        }
    }

    fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }

    fn text(&self) -> String {
        String::from_utf8_lossy(&self.body).into_owned()
    }
}

fn counts(s: &Value) -> [u64; 4] {
    ["geometry", "materials", "lights", "camera"].map(|k| s["rebuilds"][k].as_u64().unwrap())
}

#[test]
fn probe_and_image_equal_the_command_line() {
    let s = Served::start();
    let scene = s.scene.to_str().unwrap().to_string();
    for (x, y) in [(80, 60), (30, 50), (120, 40), (0, 0), (159, 89)] {
        let served = s.get(&format!("/api/probe?x={x}&y={y}"));
        assert_eq!(served.status, 200, "{}", served.text());
        let pixel = format!("{x},{y}");
        let cli = lumen(&["probe", &scene, "--pixel", &pixel, "--json"]);
        assert!(cli.status.success());
        assert_eq!(
            served.text(),
            String::from_utf8(cli.stdout).unwrap(),
            "pixel {pixel}"
        );
    }
    let dir = tempfile::tempdir().unwrap();
    for ext in ["png", "exr"] {
        let out = dir.path().join(format!("out.{ext}"));
        let cli = lumen(&["render", &scene, "-o", out.to_str().unwrap(), "--quiet"]);
        assert!(cli.status.success());
        let served = s.get(&format!("/api/image.{ext}"));
        assert_eq!(served.status, 200);
        let written = std::fs::read(&out).unwrap();
        if ext == "png" {
            assert!(served.body == written, "the PNG bytes differ");
        }
        let a = image::load_from_memory(&served.body).unwrap().into_rgb32f();
        let b = image::load_from_memory(&written).unwrap().into_rgb32f();
        assert!(a == b, "the {ext} pixels differ");
    }
    // Arrows: `n` starts where the hit point projects, the pixel's centre, and is as long as
    // asked; on the floor (normal +y, camera upright) it points up the screen.
    let floor = (80, 85);
    let probe: Value = serde_json::from_slice(
        &s.get(&format!("/api/probe?x={}&y={}", floor.0, floor.1))
            .body,
    )
    .unwrap();
    assert_eq!(probe["hit"]["object"], "floor");
    let arrows: Value = serde_json::from_slice(
        &s.get(&format!(
            "/api/arrows?x={}&y={}&length=30",
            floor.0, floor.1
        ))
        .body,
    )
    .unwrap();
    let n = &arrows["n"];
    let (x0, y0) = (n[0][0].as_f64().unwrap(), n[0][1].as_f64().unwrap());
    let (x1, y1) = (n[1][0].as_f64().unwrap(), n[1][1].as_f64().unwrap());
    assert!((x0 - 80.5).abs() < 1e-3 && (y0 - 85.5).abs() < 1e-3, "{n}");
    assert!(((x1 - x0).hypot(y1 - y0) - 30.0).abs() < 1e-3, "{n}");
    assert!(y1 < y0, "{n}");
    assert_eq!(arrows["lights"].as_array().unwrap().len(), 3);
    // The beauty layer is the EXR's values, as little-endian f32 RGB.
    let layer = s.get("/api/layer?name=beauty");
    assert_eq!(layer.header("x-width"), Some("160"));
    let exr = image::load_from_memory(&s.get("/api/image.exr").body)
        .unwrap()
        .into_rgb32f();
    let floats: Vec<f32> = layer
        .body
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    assert!(floats == exr.into_raw(), "the beauty layer differs");
}

#[test]
fn file_edits_rebuild_only_what_changed_and_bad_edits_keep_the_last_image() {
    let s = Served::start();
    let first = s.state();
    let [geometry, materials, lights, camera] = counts(&first);
    let text = showcase_text();

    // A material edit, saved by rename.
    let blue = text.replace("diffuse: (0.1, 0.25, 0.8)", "diffuse: (0.8, 0.25, 0.1)");
    s.save_by_rename(&blue);
    let after = s.wait(|st| st["generation"].as_u64() > first["generation"].as_u64());
    assert_eq!(counts(&after), [geometry, materials + 1, lights, camera]);
    let steps: Vec<&str> = after["timings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["step"].as_str().unwrap())
        .collect();
    assert!(
        steps.contains(&"materials") && !steps.contains(&"geometry"),
        "{steps:?}"
    );

    // A light edit, written in place.
    let lit = blue.replace("color: (1.6, 1.5, 1.3)", "color: (0.2, 1.5, 0.3)");
    std::fs::write(&s.scene, &lit).unwrap();
    let lit_state = s.wait(|st| st["generation"].as_u64() > after["generation"].as_u64());
    assert_eq!(
        counts(&lit_state),
        [geometry, materials + 1, lights + 1, camera]
    );
    let image = s.get("/api/image.png").body;

    // A broken edit: the error names the file, line and column; the image stays.
    let line = lit
        .lines()
        .position(|l| l.contains("\"blue ball\""))
        .unwrap()
        + 1;
    let broken = lit.replace("radius: 0.45", "radius: -1");
    std::fs::write(&s.scene, &broken).unwrap();
    // (Written in place, the file may be read half-written first: that error passes.)
    let bad = s.wait(|st| st["error"].as_str().is_some_and(|e| e.contains("radius")));
    let error = bad["error"].as_str().unwrap();
    let at = format!("scene.ron:{line}:");
    assert!(error.contains(&at) && error.contains("radius"), "{error}");
    assert_eq!(bad["generation"], lit_state["generation"]);
    assert!(
        s.get("/api/image.png").body == image,
        "the last image was lost"
    );
    assert_eq!(s.get("/api/probe?x=80&y=60").status, 200);

    // Fixing it recovers.
    std::fs::write(&s.scene, text.replace("radius: 0.45", "radius: 0.5")).unwrap();
    let fixed = s.wait(|st| st["error"].is_null() && st["generation"] != bad["generation"]);
    assert_eq!(counts(&fixed)[0], geometry + 1);
}

#[test]
fn requests_from_elsewhere_and_bad_queries_are_refused() {
    let s = Served::start();
    let host = s.host();
    // DNS rebinding: another name, or the right name with another port.
    for foreign in ["evil.example:80", "evil.example", "127.0.0.1:1"] {
        let r = s.raw("GET", "/api/state", &[("Host", foreign)], b"");
        assert_eq!(r.status, 403, "Host {foreign}");
    }
    assert_eq!(s.raw("GET", "/api/state", &[], b"").status, 403);
    assert_eq!(
        s.raw(
            "GET",
            "/",
            &[("Host", &format!("localhost:{}", s.port))],
            b""
        )
        .status,
        200
    );
    let edit = br#"{"light": 0, "muted": true}"#;
    let json = ("Content-Type", "application/json");
    let own = format!("http://{host}");
    for origin in [None, Some("http://evil.example"), Some("null")] {
        let mut headers = vec![("Host", host.as_str()), json];
        headers.extend(origin.map(|o| ("Origin", o)));
        assert_eq!(
            s.raw("POST", "/api/edit", &headers, edit).status,
            403,
            "{origin:?}"
        );
    }
    assert_eq!(s.state()["lights"][0]["muted"], false);
    let ok = s.raw(
        "POST",
        "/api/edit",
        &[("Host", &host), json, ("Origin", &own)],
        edit,
    );
    assert_eq!(ok.status, 202, "{}", ok.text());
    assert_eq!(s.state()["lights"][0]["muted"], true);
    let big = vec![b' '; 100_000];
    let r = s.raw(
        "POST",
        "/api/edit",
        &[("Host", &host), json, ("Origin", &own)],
        &big,
    );
    assert_eq!(r.status, 413);
    for bad in [
        "/api/probe?x=abc&y=1",
        "/api/probe?x=160&y=0",
        "/api/probe?x=0&y=90",
        "/api/probe?x=1",
        "/api/probe?x=-1&y=2",
        "/api/layer?name=nothing",
        "/api/layer?name=diffuse.L9",
    ] {
        let r = s.get(bad);
        assert_eq!(r.status, 400, "{bad}: {}", r.text());
        assert!(!r.text().trim().is_empty(), "{bad}: no message");
    }
    let r = s.raw(
        "POST",
        "/api/edit",
        &[("Host", &host), json, ("Origin", &own)],
        b"{\"light\": 7, \"muted\": true}",
    );
    assert_eq!(r.status, 400);
}

#[test]
fn events_deliver_a_state_after_a_file_edit() {
    let s = Served::start();
    let mut stream = TcpStream::connect(("127.0.0.1", s.port)).unwrap();
    stream.set_read_timeout(Some(PATIENCE)).unwrap();
    write!(stream, "GET /events HTTP/1.1\r\nHost: {}\r\n\r\n", s.host()).unwrap();
    let mut reader = BufReader::new(stream);
    let mut events = Vec::new();
    let mut next_state = |events: &mut Vec<Value>| loop {
        let mut line = String::new();
        assert!(reader.read_line(&mut line).unwrap() > 0, "the stream ended");
        if let Some(data) = line.strip_prefix("data: ") {
            let v: Value = serde_json::from_str(data).unwrap();
            events.push(v.clone());
            return v;
        }
    };
    let now = next_state(&mut events);
    let text = showcase_text().replace("k_spec: 0.4", "k_spec: 0.9");
    std::fs::write(&s.scene, text).unwrap();
    let start = Instant::now();
    loop {
        let e = next_state(&mut events);
        if e["generation"].as_u64() > now["generation"].as_u64() {
            assert_eq!(e["rebuilds"]["geometry"], now["rebuilds"]["geometry"]);
            break;
        }
        assert!(start.elapsed() < PATIENCE);
    }
}

#[test]
fn render_watch_rewrites_the_image_after_each_save() {
    let (dir, scene) = scene_dir(&showcase_text());
    let out = dir.path().join("out.png");
    let mut child = crate::util::spawn_watch(&scene, &out, &[]);
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let first = lines.next().unwrap().unwrap();
    assert!(
        first.contains("rebuilt geometry, materials, lights, camera"),
        "{first}"
    );
    let edited = showcase_text().replace("k_spec: 0.4", "k_spec: 0.9");
    std::fs::write(&scene, &edited).unwrap();
    let second = lines.next().unwrap().unwrap();
    let _ = child.kill();
    let _ = child.wait();
    assert!(
        second.contains("rebuilt materials (") && second.contains("render"),
        "{second}"
    );
    // The image written is the one `lumen render` writes for the edited scene.
    assert!(std::fs::read(&out).unwrap() == cli_png(&edited));
}

/// Floats of `/api/layer` (little-endian RGB triples) as pixels.
fn pixels_of(body: &[u8]) -> Vec<[f32; 3]> {
    let floats: Vec<f32> = body
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    floats.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect()
}

/// What tev holds equals what the page's endpoints give, for the beauty image and a layer.
fn tev_shows_the_latest_image(s: &Served, tev: &crate::tev::TevImage) {
    let exr = s.get("/api/image.exr");
    assert_eq!(exr.status, 200);
    let img = image::load_from_memory(&exr.body).unwrap().to_rgb32f();
    let want: Vec<[f32; 3]> = img.pixels().map(|p| p.0).collect();
    assert!(tev.rgb("") == want, "tev's image is not /api/image.exr");
    let layer = s.get("/api/layer?name=specular.L1");
    assert_eq!(layer.status, 200);
    assert!(tev.rgb("specular.L1.") == pixels_of(&layer.body));
}

#[test]
fn serve_sends_every_new_image_and_its_layers_to_the_display_server() {
    let mut tev = crate::tev::Listener::start();
    let s = Served::start_with(&["--display-server", &tev.addr]);
    let state = s.state();
    let layers = state["layers"].as_array().unwrap().len();
    assert_eq!(
        layers,
        1 + 10 + 3 * 3,
        "beauty, every AOV, 3 terms of each light"
    );
    tev.next_image(layers);
    assert_eq!(tev.image.name, "lumen: scene.ron");
    assert_eq!((tev.image.width, tev.image.height), (160, 90));
    assert_eq!(tev.image.order.len(), 3 * layers);
    tev_shows_the_latest_image(&s, &tev.image);
    let before = tev.image.rgb("");
    // A material edit: one new image, sent again (same size and layers: no new CreateImage).
    s.save_by_rename(&showcase_text().replace("k_spec: 0.4", "k_spec: 0.9"));
    s.wait(|st| st["generation"].as_u64() >= Some(2));
    tev.next_image(layers);
    tev_shows_the_latest_image(&s, &tev.image);
    assert!(tev.image.rgb("") != before, "the edit did not reach tev");
    assert!(
        !tev.more(Duration::from_millis(500)),
        "more than one update per image"
    );
}

#[test]
fn a_flood_of_saves_renders_only_the_latest_state() {
    let s = Served::start();
    let start = s.state()["generation"].as_u64().unwrap();
    let texts: Vec<String> = (0..30)
        .map(|i| showcase_text().replace("k_spec: 0.4", &format!("k_spec: 0.{}", 50 + i)))
        .collect();
    for t in &texts {
        std::fs::write(&s.scene, t).unwrap();
    }
    // The last text's image, as `lumen render` makes it.
    let want = cli_png(&texts[29]);
    let deadline = Instant::now() + PATIENCE;
    while s.get("/api/image.png").body != want {
        assert!(
            Instant::now() < deadline,
            "the last save's image never came"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let renders = s.state()["generation"].as_u64().unwrap() - start;
    println!("serve flood: 30 saves, {renders} images rendered");
    assert!(renders < 15, "{renders} images for 30 saves");
}

#[test]
fn clients_that_never_read_hold_up_neither_renders_nor_other_clients() {
    let s = Served::start();
    let host = s.host();
    // Streams and downloads asked for and never read, and a request never finished.
    let mut idle = Vec::new();
    for path in [
        "/events",
        "/events",
        "/api/image.exr",
        "/api/layer?name=depth",
    ] {
        let mut c = TcpStream::connect(("127.0.0.1", s.port)).unwrap();
        write!(c, "GET {path} HTTP/1.1\r\nHost: {host}\r\n\r\n").unwrap();
        idle.push(c);
    }
    let mut half = TcpStream::connect(("127.0.0.1", s.port)).unwrap();
    write!(half, "GET /api/state HTTP/1.1\r\nHost: {host}\r\n").unwrap();
    idle.push(half);
    // Twenty saves, each waited for: every one renders while those clients sit there.
    let mut generation = s.state()["generation"].as_u64().unwrap();
    for i in 0..20 {
        let text = showcase_text().replace("k_spec: 0.4", &format!("k_spec: 0.{}", 50 + i));
        s.save_by_rename(&text);
        let st = s.wait(|st| st["generation"].as_u64() > Some(generation));
        generation = st["generation"].as_u64().unwrap();
    }
    assert_eq!(s.get("/api/probe?x=10&y=10").status, 200);
    // The unfinished request is dropped after the server's 10 s timeout, freeing its slot.
    let half = idle.pop().unwrap();
    half.set_read_timeout(Some(Duration::from_secs(30)))
        .unwrap();
    let started = Instant::now();
    let closed = (&half).read(&mut [0u8; 64]);
    assert!(matches!(closed, Ok(0)), "{closed:?}");
    assert!(started.elapsed() < Duration::from_secs(25));
    drop(idle);
}

#[test]
fn malformed_and_oversized_requests_get_clear_statuses() {
    let s = Served::start();
    let send = |bytes: &[u8]| {
        let mut c = TcpStream::connect(("127.0.0.1", s.port)).unwrap();
        c.set_read_timeout(Some(PATIENCE)).unwrap();
        c.write_all(bytes).unwrap();
        let mut back = Vec::new();
        c.read_to_end(&mut back).unwrap();
        Reply::parse(&back)
    };
    assert_eq!(send(b"NOT HTTP AT ALL\r\n\r\n").status, 400);
    let host = s.host();
    let long = format!(
        "GET /api/state HTTP/1.1\r\nHost: {host}\r\nX-Pad: {}\r\n\r\n",
        "a".repeat(20_000)
    );
    assert_eq!(send(long.as_bytes()).status, 431);
    let many: String = (0..100).map(|i| format!("X-{i}: 1\r\n")).collect();
    let many = format!("GET /api/state HTTP/1.1\r\nHost: {host}\r\n{many}\r\n");
    assert_eq!(send(many.as_bytes()).status, 431);
    let chunked = format!(
        "POST /api/edit HTTP/1.1\r\nHost: {host}\r\nTransfer-Encoding: chunked\r\n\r\n0\r\n\r\n"
    );
    assert_eq!(send(chunked.as_bytes()).status, 411);
    let head = send(format!("HEAD /api/state HTTP/1.1\r\nHost: {host}\r\n\r\n").as_bytes());
    assert_eq!(head.status, 200);
    assert!(head.body.is_empty() && head.header("content-length").is_some());
    // Still serving.
    assert_eq!(s.get("/api/state").status, 200);
}

#[test]
fn a_coarse_image_comes_before_each_full_one_and_agrees_with_it_at_block_centres() {
    let s = Served::start_with(&["--preview-after", "0"]);
    let mut stream = TcpStream::connect(("127.0.0.1", s.port)).unwrap();
    stream.set_read_timeout(Some(PATIENCE)).unwrap();
    write!(stream, "GET /events HTTP/1.1\r\nHost: {}\r\n\r\n", s.host()).unwrap();
    let mut reader = BufReader::new(stream);
    // The events as (name, data), one per call.
    let mut next = || {
        let mut name = String::new();
        loop {
            let mut line = String::new();
            assert!(reader.read_line(&mut line).unwrap() > 0, "the stream ended");
            if let Some(n) = line.strip_prefix("event: ") {
                name = n.trim().to_string();
            } else if let Some(data) = line.strip_prefix("data: ") {
                let v: Value = serde_json::from_str(data).unwrap();
                return (name, v);
            }
        }
    };
    let now = next().1["generation"].as_u64().unwrap();
    s.save_by_rename(&showcase_text().replace("k_spec: 0.4", "k_spec: 0.9"));
    // The preview of generation now + 1 is announced before that generation's state.
    let (name, data) = loop {
        let e = next();
        if e.0 == "preview" || e.1["generation"].as_u64() > Some(now) {
            break e;
        }
    };
    assert_eq!(name, "preview", "the full image came first: {data}");
    assert_eq!(data["generation"].as_u64(), Some(now + 1));
    s.wait(|st| st["generation"].as_u64() == Some(now + 1));
    let coarse = s.get("/api/preview");
    assert_eq!(coarse.status, 200);
    assert_eq!(coarse.header("x-generation"), Some(&*(now + 1).to_string()));
    let full = s.get("/api/layer?name=beauty");
    let (coarse, full) = (pixels_of(&coarse.body), pixels_of(&full.body));
    assert_eq!(coarse.len(), full.len());
    // 160x90 in blocks of 4: the block of (x, y) is traced through (4 bx + 2, 4 by + 2).
    let (w, h) = (160, 90);
    let centre = |b: usize, size: usize| (4 * b + 2).min(size - 1);
    let mut differ = 0;
    for y in 0..h {
        for x in 0..w {
            let (cx, cy) = (centre(x / 4, w), centre(y / 4, h));
            assert!(coarse[y * w + x] == full[cy * w + cx], "pixel ({x}, {y})");
            differ += (coarse[y * w + x] != full[y * w + x]) as usize;
        }
    }
    assert!(differ > 0, "the coarse image is the full image");
}

#[test]
fn ray_includes_and_scripts_are_watched_too() {
    // A .ray scene whose sphere comes from an included file.
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("parts")).unwrap();
    let head = "#version HMCCS155FALL2005\n#camera 0 0 5  0 0 -1  0 1 0  40\n\
        #material -n m -- 0.1 0.1 0.1  0.8 0.5 0.3  0 0 0  0 0 0  0 0  1\n\
        #light_dir -n sun -- 1 1 1  -1 -1 -1\n";
    let main = dir.path().join("main.ray");
    std::fs::write(&main, format!("{head}#rayfile_include -f parts/ball.ray\n")).unwrap();
    let part = dir.path().join("parts/ball.ray");
    std::fs::write(
        &part,
        "#version HMCCS155FALL2005\n#sphere -m m -- 0 0 0 1\n",
    )
    .unwrap();
    let s = Served::start_on(dir, main, &[]);
    let first = s.state();
    let image = s.get("/api/image.png").body;
    std::fs::write(
        &part,
        "#version HMCCS155FALL2005\n#sphere -m m -- 0.5 0 0 1\n",
    )
    .unwrap();
    let moved = s.wait(|st| st["generation"].as_u64() > first["generation"].as_u64());
    assert_eq!(
        counts(&moved)[0],
        counts(&first)[0] + 1,
        "the include's edit is geometry"
    );
    assert!(s.get("/api/image.png").body != image);

    // A script with a parameter.
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("ring.rhai");
    let text = std::fs::read_to_string(root().join("scenes/spheres.rhai")).unwrap();
    std::fs::write(&script, &text).unwrap();
    let s = Served::start_on(dir, script.clone(), &["-D", "count=3"]);
    let first = s.state();
    assert_eq!(first["error"], Value::Null);
    let edited = text.replace("diffuse: [0.7, 0.7, 0.7]", "diffuse: [0.2, 0.7, 0.2]");
    assert_ne!(edited, text);
    std::fs::write(&script, edited).unwrap();
    let after = s.wait(|st| st["generation"].as_u64() > first["generation"].as_u64());
    assert_eq!(
        counts(&after)[0],
        counts(&first)[0],
        "a material edit rebuilt geometry"
    );
    assert_eq!(counts(&after)[1], counts(&first)[1] + 1);
}

#[test]
fn a_gltf_scene_reloads_when_a_buffer_file_it_names_is_saved() {
    let dir = tempfile::tempdir().unwrap();
    let gltf_dir = root().join("tests/gltf");
    for name in ["transform-lit.gltf", "transform-lit.bin"] {
        std::fs::copy(gltf_dir.join(name), dir.path().join(name)).unwrap();
    }
    let (scene, bin) = (
        dir.path().join("transform-lit.gltf"),
        dir.path().join("transform-lit.bin"),
    );
    // The floor's POSITION accessor, from the file's own JSON: its first byte and stride.
    let json: Value = serde_json::from_slice(&std::fs::read(&scene).unwrap()).unwrap();
    let accessor = &json["accessors"][json["meshes"][0]["primitives"][0]["attributes"]["POSITION"]
        .as_u64()
        .unwrap() as usize];
    let view = &json["bufferViews"][accessor["bufferView"].as_u64().unwrap() as usize];
    let start = (view["byteOffset"].as_u64().unwrap_or(0)
        + accessor["byteOffset"].as_u64().unwrap_or(0)) as usize;
    let stride = view["byteStride"].as_u64().unwrap_or(12) as usize;
    let s = Served::start_on(dir, scene.clone(), &[]);
    let first = s.state();
    assert_eq!(first["error"], Value::Null);
    let image = s.get("/api/image.png").body;
    // The floor shrunk to half its width: every vertex's x halved, saved by rename.
    let mut bytes = std::fs::read(&bin).unwrap();
    for k in 0..accessor["count"].as_u64().unwrap() as usize {
        let at = start + k * stride;
        let x = f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
        bytes[at..at + 4].copy_from_slice(&(x / 2.0).to_le_bytes());
    }
    let tmp = bin.with_extension("bin.swp");
    std::fs::write(&tmp, &bytes).unwrap();
    std::fs::rename(&tmp, &bin).unwrap();
    let after = s.wait(|st| st["generation"].as_u64() > first["generation"].as_u64());
    assert_eq!(after["error"], Value::Null);
    assert_eq!(
        counts(&after)[0],
        counts(&first)[0] + 1,
        "a buffer's edit is geometry"
    );
    let served = s.get("/api/image.png").body;
    assert_ne!(served, image);
    // What the page shows is what `lumen render` makes of the saved files.
    assert_eq!(served, render_png(&scene));
}
