//! `lumen render --display-server`: what lumen sends to a TCP listener, decoded as tev would
//! (the layouts of tev's `IpcPacket`), must be the image and AOVs `lumen render` writes as EXR.

use std::collections::HashMap;
use std::io::Read;
use std::net::TcpListener;
use std::path::Path;
use std::thread;

use crate::util::{render_cli, scene};

/// The image tev would hold after these packets: size and channels by name.
#[derive(Default)]
struct TevImage {
    name: String,
    width: usize,
    height: usize,
    channels: HashMap<String, Vec<f32>>,
    order: Vec<String>,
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

/// Applies tev's CreateImage (4) and UpdateImage v3 (6) packets; any other type fails.
fn decode(mut bytes: &[u8]) -> TevImage {
    let mut img = TevImage::default();
    while !bytes.is_empty() {
        let len = u32::from_le_bytes(bytes[..4].try_into().unwrap()) as usize;
        let mut r = Reader(&bytes[4..len]);
        bytes = &bytes[len..];
        let kind = r.take(1)[0];
        let _grab_focus = r.take(1)[0];
        let name = r.str();
        match kind {
            4 => {
                img.name = name;
                img.width = r.i32() as usize;
                img.height = r.i32() as usize;
                let n = r.i32() as usize;
                img.order = (0..n).map(|_| r.str()).collect();
                for c in &img.order {
                    img.channels
                        .insert(c.clone(), vec![f32::NAN; img.width * img.height]);
                }
            }
            6 => {
                assert_eq!(name, img.name);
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
                    let chan = img.channels.get_mut(name).expect("a created channel");
                    for py in 0..h {
                        for px in 0..w {
                            let i = offsets[c] as usize + (py * w + px) * strides[c] as usize;
                            chan[(y + py) * img.width + x + px] = data[i];
                        }
                    }
                }
            }
            k => panic!("unexpected packet type {k}"),
        }
    }
    img
}

fn read_exr(path: &Path) -> image::Rgb32FImage {
    image::open(path).unwrap().to_rgb32f()
}

#[test]
fn render_sends_the_image_and_aovs_to_a_display_server() {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap().to_string();
    let reader = thread::spawn(move || {
        let (mut s, _) = listener.accept().unwrap();
        let mut bytes = Vec::new();
        s.read_to_end(&mut bytes).unwrap();
        bytes
    });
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
    let img = decode(&reader.join().unwrap());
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
