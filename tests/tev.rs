//! `lumen render --display-server`: what lumen sends to a TCP listener, decoded as tev would
//! (the layouts of tev's `IpcPacket`), must be the image and AOVs `lumen render` writes as EXR.

use std::collections::HashMap;
use std::io::{BufRead, BufReader, Read};
use std::net::TcpListener;
use std::path::Path;
use std::sync::mpsc;
use std::thread;
use std::time::Duration;

use crate::util::{capture, render_cli, scene};

/// The image tev would hold after these packets: size and channels by name.
#[derive(Default)]
pub struct TevImage {
    /// The image's name.
    pub name: String,
    /// Its size.
    pub width: usize,
    /// Its size.
    pub height: usize,
    /// The pixels of each channel, by name.
    pub channels: HashMap<String, Vec<f32>>,
    /// The channel names in the order CreateImage gave them.
    pub order: Vec<String>,
}

struct Reader<'a>(&'a [u8]);

impl Reader<'_> {
    fn take(&mut self, n: usize) -> &[u8] {
        let (a, b) = self.0.split_at(n);
        self.0 = b;
        a
    }
    fn i32(&mut self) -> i32 {
        i32::from_le_bytes(self.take(4).try_into().unwrap())
    }
    fn i64(&mut self) -> i64 {
        i64::from_le_bytes(self.take(8).try_into().unwrap())
    }
    fn f32(&mut self) -> f32 {
        f32::from_le_bytes(self.take(4).try_into().unwrap())
    }
    fn str(&mut self) -> String {
        let end = self.0.iter().position(|&b| b == 0).unwrap();
        let s = String::from_utf8(self.take(end).to_vec()).unwrap();
        self.take(1);
        s
    }
}

impl TevImage {
    /// Applies one of tev's CreateImage (4) and UpdateImage v3 (6) packets (without its
    /// length); any other type fails. Returns how many channel values it set.
    pub fn apply(&mut self, packet: &[u8]) -> usize {
        let mut r = Reader(packet);
        let kind = r.take(1)[0];
        let _grab_focus = r.take(1)[0];
        let name = r.str();
        match kind {
            4 => {
                self.name = name;
                self.width = r.i32() as usize;
                self.height = r.i32() as usize;
                let n = r.i32() as usize;
                self.order = (0..n).map(|_| r.str()).collect();
                self.channels.clear();
                for c in &self.order {
                    let fresh = vec![f32::NAN; self.width * self.height];
                    self.channels.insert(c.clone(), fresh);
                }
                0
            }
            6 => self.update(&name, r),
            k => panic!("unexpected packet type {k}"),
        }
    }

    fn update(&mut self, name: &str, mut r: Reader<'_>) -> usize {
        assert_eq!(name, self.name);
        let n = r.i32() as usize;
        let names: Vec<String> = (0..n).map(|_| r.str()).collect();
        let (x, y, w, h) = (
            r.i32() as usize,
            r.i32() as usize,
            r.i32() as usize,
            r.i32() as usize,
        );
        let offsets: Vec<i64> = (0..n).map(|_| r.i64()).collect();
        let strides: Vec<i64> = (0..n).map(|_| r.i64()).collect();
        let data: Vec<f32> = (0..r.0.len() / 4).map(|_| r.f32()).collect();
        for (c, name) in names.iter().enumerate() {
            let chan = self.channels.get_mut(name).expect("a created channel");
            for py in 0..h {
                for px in 0..w {
                    let i = offsets[c] as usize + (py * w + px) * strides[c] as usize;
                    chan[(y + py) * self.width + x + px] = data[i];
                }
            }
        }
        n * w * h
    }

    /// The three channels of a layer (`""` for the beauty image, else `"NAME."`) as pixels.
    pub fn rgb(&self, prefix: &str) -> Vec<[f32; 3]> {
        let [r, g, b] = ["R", "G", "B"].map(|c| &self.channels[&format!("{prefix}{c}")]);
        (0..r.len()).map(|i| [r[i], g[i], b[i]]).collect()
    }
}

/// The image tev would hold after all of `bytes` (length-prefixed packets).
fn decode(mut bytes: &[u8]) -> TevImage {
    let mut img = TevImage::default();
    while !bytes.is_empty() {
        let len = u32::from_le_bytes(bytes[..4].try_into().unwrap()) as usize;
        img.apply(&bytes[4..len]);
        bytes = &bytes[len..];
    }
    img
}

/// A stand-in tev display: accepts one connection and hands its packets over as they come.
pub struct Listener {
    /// `HOST:PORT` to pass to `--display-server`.
    pub addr: String,
    packets: mpsc::Receiver<Vec<u8>>,
    /// The image as the packets so far made it.
    pub image: TevImage,
}

impl Listener {
    /// Listens on a free loopback port.
    pub fn start() -> Listener {
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        let addr = listener.local_addr().unwrap().to_string();
        let (tx, packets) = mpsc::channel();
        thread::spawn(move || {
            let (mut s, _) = listener.accept().unwrap();
            let mut len = [0u8; 4];
            while s.read_exact(&mut len).is_ok() {
                let mut packet = vec![0; u32::from_le_bytes(len) as usize - 4];
                if s.read_exact(&mut packet).is_err() || tx.send(packet).is_err() {
                    break;
                }
            }
        });
        Listener {
            addr,
            packets,
            image: TevImage::default(),
        }
    }

    /// Applies packets until every value of `layers` RGB layers was set once (one image with
    /// its AOVs, sent tile by tile).
    pub fn next_image(&mut self, layers: usize) {
        let mut set = 0;
        while set == 0 || set < layers * 3 * self.image.width * self.image.height {
            let packet = self
                .packets
                .recv_timeout(Duration::from_secs(60))
                .expect("tev packets in time");
            set += self.image.apply(&packet);
        }
    }

    /// Whether a packet is waiting (or comes within `wait`).
    pub fn more(&self, wait: Duration) -> bool {
        self.packets.recv_timeout(wait).is_ok()
    }
}

fn read_exr(path: &Path) -> image::Rgb32FImage {
    image::open(path).unwrap().to_rgb32f()
}

#[test]
fn render_sends_the_image_and_aovs_to_a_display_server() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.exr");
    // 300x170: not a multiple of the 128-pixel tiles in either direction.
    let args = [
        "-q",
        "--width",
        "300",
        "--height",
        "170",
        "--aov",
        "diffuse,normal",
    ];
    let bytes = capture(|addr| {
        let addr = addr.to_string();
        let run = render_cli(
            &scene("showcase.ron"),
            &out,
            &[&args[..], &["--display-server", &addr]].concat(),
        );
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
    });
    let img = decode(&bytes);
    assert_eq!(img.name, "lumen: showcase.ron");
    assert_eq!((img.width, img.height), (300, 170));
    let want = [
        "R",
        "G",
        "B",
        "diffuse.R",
        "diffuse.G",
        "diffuse.B",
        "normal.R",
        "normal.G",
        "normal.B",
    ];
    assert_eq!(img.order, want);
    for (prefix, file) in [
        ("", "out.exr"),
        ("diffuse.", "out.diffuse.exr"),
        ("normal.", "out.normal.exr"),
    ] {
        let exr = read_exr(&dir.path().join(file));
        for (c, ch) in ["R", "G", "B"].iter().enumerate() {
            let got = &img.channels[&format!("{prefix}{ch}")];
            let expected: Vec<f32> = exr.pixels().map(|p| p.0[c]).collect();
            // Bit for bit, NaN included (every pixel was filled by some tile).
            let same = got
                .iter()
                .zip(&expected)
                .all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(same, "{file} channel {ch} differs from what tev received");
        }
    }
}

#[test]
fn render_with_no_display_server_listening_fails_before_rendering() {
    // A port just closed: nothing listens there.
    let addr = TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .to_string();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.png");
    let run = render_cli(
        &scene("showcase.ron"),
        &out,
        &["-q", "--display-server", &addr],
    );
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains(&format!("lumen: error: tev at {addr}")),
        "{err}"
    );
    assert!(!out.exists(), "rendered although tev was not there");
}

#[test]
fn render_watch_sends_every_render_to_the_display_server() {
    let mut tev = Listener::start();
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("scene.ron");
    let out = dir.path().join("out.exr");
    let text = std::fs::read_to_string(crate::util::scene("spot.ron")).unwrap();
    std::fs::write(&scene, &text).unwrap();
    let extra = ["--aov", "diffuse", "--display-server", &tev.addr];
    let mut child = crate::util::spawn_watch(&scene, &out, &extra);
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let mut check = |tev: &mut Listener| {
        // The line comes once the files are written; tev had them just before.
        lines.next().unwrap().unwrap();
        tev.next_image(2);
        assert_eq!(tev.image.order.len(), 6);
        for (prefix, file) in [("", "out.exr"), ("diffuse.", "out.diffuse.exr")] {
            let exr = read_exr(&dir.path().join(file));
            let want: Vec<[f32; 3]> = exr.pixels().map(|p| p.0).collect();
            let got = tev.image.rgb(prefix);
            assert!(got == want, "tev's {prefix:?} layer is not {file}");
        }
        tev.image.rgb("")
    };
    let first = check(&mut tev);
    let edited = text.replace("diffuse: (0.9, 0.9, 0.9)", "diffuse: (0.2, 0.5, 0.8)");
    assert_ne!(edited, text);
    std::fs::write(&scene, &edited).unwrap();
    let second = check(&mut tev);
    let _ = child.kill();
    let _ = child.wait();
    assert!(first != second, "the edit did not reach tev");
}

#[test]
fn serve_with_no_display_server_listening_fails_at_once() {
    let addr = TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .to_string();
    let scene = crate::util::scene("spot.ron");
    let run = crate::util::lumen(&[
        "serve",
        scene.to_str().unwrap(),
        "--port",
        "0",
        "--display-server",
        &addr,
    ]);
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains(&format!("lumen: error: tev at {addr}")),
        "{err}"
    );
    assert!(run.stdout.is_empty(), "it listened: {:?}", run.stdout);
}
