//! The encoder against tev's own Python client: the same calls, sent to a TCP listener by
//! `tevclient` (PyPI) and by `lumen_tev::Client`, must give the same bytes.
//!
//! The Python with `tevclient` is `$LUMEN_TEV_PYTHON` (default `python3`); `.ci/run` installs
//! it in a venv. Without it the test says so and passes, except under `CI=true`, where a
//! missing reference is a failure.

use std::path::Path;
use std::process::Command;

use lumen_testkit_base::capture;
use lumen_tev::{Client, Rect};

fn value(x: u32, y: u32, c: u32) -> f32 {
    ((x * 7 + y * 13 + c * 5) % 17) as f32 / 4.0 - 1.0
}

fn python() -> Option<String> {
    let python = std::env::var("LUMEN_TEV_PYTHON").unwrap_or_else(|_| "python3".into());
    let ok = Command::new(&python)
        .args(["-c", "import tevclient"])
        .output()
        .is_ok_and(|o| o.status.success());
    if ok {
        return Some(python);
    }
    let msg = format!("{python} cannot import tevclient (pip install tevclient)");
    assert!(std::env::var("CI").as_deref() != Ok("true"), "{msg}");
    eprintln!("skipped: {msg}");
    None
}

#[test]
fn bytes_equal_tevclient() {
    let Some(python) = python() else { return };
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/tevclient_reference.py");
    let theirs = capture(|addr| {
        let out = Command::new(&python)
            .arg(&script)
            .arg(addr.port().to_string())
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    });

    let (w, h) = (300, 200);
    let mut image = Vec::new();
    for y in 0..h {
        for x in 0..w {
            image.extend((0..3).map(|c| value(x, y, c)));
        }
    }
    let single: Vec<f32> = (0..5)
        .flat_map(|y| (0..3).map(move |x| value(x, y, 9)))
        .collect();
    let ours = capture(|addr| {
        let mut tev = Client::connect(&addr.to_string()).unwrap();
        let name = "lumen: test";
        tev.create_image(name, w, h, &["R", "G", "B", "depth.Y"], true)
            .unwrap();
        tev.update_image(name, &["R", "G", "B"], Rect::whole(w, h), &image, false)
            .unwrap();
        let rect = Rect {
            x: 10,
            y: 20,
            width: 3,
            height: 5,
        };
        tev.update_image(name, &["depth.Y"], rect, &single, true)
            .unwrap();
        tev.reload_image(name, false).unwrap();
        tev.open_image("/tmp/a b.exr", "diffuse", true).unwrap();
        tev.close_image(name).unwrap();
    });
    // 300x200 in 128-pixel tiles is 3x2 tiles: the split must match tevclient's too.
    assert!(theirs.len() > (w * h * 3 * 4) as usize);
    assert_eq!(ours.len(), theirs.len());
    let first = ours.iter().zip(&theirs).position(|(a, b)| a != b);
    assert_eq!(
        first, None,
        "bytes differ from tevclient's at offset {first:?}"
    );
}
