//! `serve-latency`: how long `lumen serve` takes from a save of the scene file to the new
//! state's Server-Sent Event (the full image is published at that moment) and to the new PNG
//! in hand, and to the coarse image's event where one comes first (after slow renders), for a
//! material, a light and a geometry edit, on the showcase (640x360) and on the 1M-triangle
//! blob (960x540). Medians of several saves; prints a Markdown table.
//!
//! ```sh
//! cargo build --release && cargo run --release -p lumen-bench --bin serve-latency -- --runs 7
//! ```

use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use serde_json::Value;

const USAGE: &str =
    "usage: serve-latency [--lumen PATH] [--runs N] [--dir DIR] [--scenes showcase,blob_1m]";

struct Args {
    lumen: PathBuf,
    runs: usize,
    dir: PathBuf,
    scenes: Vec<String>,
}

fn parse_args() -> Result<Args, String> {
    let mut args = Args {
        lumen: PathBuf::from("target/release/lumen"),
        runs: 7,
        dir: std::env::temp_dir().join("lumen-serve-latency"),
        scenes: vec!["showcase".into(), "blob_1m".into()],
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        let mut value = || it.next().ok_or(format!("{a} needs a value\n{USAGE}"));
        match a.as_str() {
            "--lumen" => args.lumen = PathBuf::from(value()?),
            "--runs" => args.runs = value()?.parse().map_err(|e| format!("--runs: {e}"))?,
            "--dir" => args.dir = PathBuf::from(value()?),
            "--scenes" => args.scenes = value()?.split(',').map(str::to_string).collect(),
            _ => return Err(USAGE.into()),
        }
    }
    Ok(args)
}

/// One edit: the two texts a save alternates between, so that every save changes something.
struct Edit {
    kind: &'static str,
    from: &'static str,
    to: &'static str,
}

/// A scene to measure: its file's text and its edits.
struct Case {
    name: &'static str,
    image: &'static str,
    text: String,
    edits: Vec<Edit>,
}

fn showcase(dir: &Path) -> Result<Case, String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let text =
        std::fs::read_to_string(root.join("scenes/showcase.ron")).map_err(|e| e.to_string())?;
    std::fs::create_dir_all(dir.join("meshes")).map_err(|e| e.to_string())?;
    std::fs::copy(
        root.join("scenes/meshes/blob.obj"),
        dir.join("meshes/blob.obj"),
    )
    .map_err(|e| e.to_string())?;
    Ok(Case {
        name: "showcase",
        image: "640x360",
        text,
        edits: vec![
            Edit {
                kind: "material",
                from: "diffuse: (0.1, 0.25, 0.8)",
                to: "diffuse: (0.8, 0.25, 0.1)",
            },
            Edit {
                kind: "light",
                from: "color: (1.6, 1.5, 1.3)",
                to: "color: (0.4, 1.5, 0.3)",
            },
            Edit {
                kind: "geometry",
                from: "center: (0.25, 0.45, 1.3)",
                to: "center: (0.45, 0.45, 1.3)",
            },
        ],
    })
}

/// The blob scene of `lumen-bench` (1M triangles, seed 12345) at 960x540.
fn blob(dir: &Path) -> Result<Case, String> {
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    let mesh = dir.join("blob_n289_s12345.obj");
    if !mesh.exists() {
        let (positions, faces) = lumen_tools::blob::blob(289, 12345, 0.12);
        lumen_tools::blob::write_obj(&mesh, &positions, &faces).map_err(|e| e.to_string())?;
    }
    let ground = dir.join("ground.obj");
    std::fs::write(ground, lumen_tools::blob::GROUND_OBJ).map_err(|e| e.to_string())?;
    let text = lumen_tools::blob::scene_ron("blob_n289_s12345.obj", 960, 540);
    Ok(Case {
        name: "blob_1m",
        image: "960x540",
        text,
        edits: vec![
            Edit {
                kind: "material",
                from: "diffuse: (0.64, 0.28, 0.2)",
                to: "diffuse: (0.2, 0.28, 0.64)",
            },
            Edit {
                kind: "light",
                from: "color: (0.9, 0.85, 0.8)",
                to: "color: (0.3, 0.85, 0.3)",
            },
            Edit {
                kind: "geometry",
                from: "translate: (0, 1.1, 0)",
                to: "translate: (0, 1.2, 0)",
            },
        ],
    })
}

mod served;
use served::Served as Server;

impl Server {
    /// Waits for the first state with an image at or past `generation`; also gives when
    /// (ms after `start`) a coarse image of that generation was announced, if one was.
    fn state_at(
        &mut self,
        generation: u64,
        start: Instant,
    ) -> Result<(Value, Option<f64>), String> {
        let mut coarse = None;
        loop {
            let (name, v) = self.next_event()?;
            let at = v["generation"].as_u64().unwrap_or(0) >= generation;
            match name.as_str() {
                "preview" if at && coarse.is_none() => {
                    coarse = Some(start.elapsed().as_secs_f64() * 1e3);
                }
                "state" if at => return Ok((v, coarse)),
                _ => {}
            }
        }
    }

    fn png(&self) -> Result<usize, String> {
        let mut s = TcpStream::connect(("127.0.0.1", self.port)).map_err(|e| e.to_string())?;
        write!(
            s,
            "GET /api/image.png HTTP/1.1\r\nHost: 127.0.0.1:{}\r\nConnection: close\r\n\r\n",
            self.port
        )
        .map_err(|e| e.to_string())?;
        let mut bytes = Vec::new();
        s.read_to_end(&mut bytes).map_err(|e| e.to_string())?;
        Ok(bytes.len())
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

/// The server-side steps of a state, `step ms` each.
fn steps(state: &Value) -> String {
    state["timings"]
        .as_array()
        .map(|t| {
            t.iter()
                .map(|s| {
                    format!(
                        "{} {:.0}",
                        s["step"].as_str().unwrap_or("?"),
                        s["ms"].as_f64().unwrap_or(0.0)
                    )
                })
                .collect::<Vec<_>>()
                .join(", ")
        })
        .unwrap_or_default()
}

fn measure(args: &Args, case: &Case) -> Result<(), String> {
    let dir = args.dir.join(case.name);
    let scene = dir.join("scene.ron");
    std::fs::write(&scene, &case.text).map_err(|e| e.to_string())?;
    let mut server = Server::start(&args.lumen, &scene)?;
    let first = server.state_at(1, Instant::now())?.0;
    let mut generation = first["generation"].as_u64().unwrap_or(1);
    let mut text = case.text.clone();
    for edit in &case.edits {
        let (mut to_event, mut to_png, mut last) = (Vec::new(), Vec::new(), Value::Null);
        let mut to_coarse = Vec::new();
        for run in 0..args.runs {
            let (a, b) = if run % 2 == 0 {
                (edit.from, edit.to)
            } else {
                (edit.to, edit.from)
            };
            text = text.replace(a, b);
            // Saved as editors do: a new file renamed over the old one.
            let tmp = dir.join("scene.ron.tmp");
            std::fs::write(&tmp, &text).map_err(|e| e.to_string())?;
            let start = Instant::now();
            std::fs::rename(&tmp, &scene).map_err(|e| e.to_string())?;
            let (state, coarse) = server.state_at(generation + 1, start)?;
            last = state;
            to_event.push(start.elapsed().as_secs_f64() * 1e3);
            to_coarse.extend(coarse);
            server.png()?;
            to_png.push(start.elapsed().as_secs_f64() * 1e3);
            generation = last["generation"].as_u64().unwrap_or(generation + 1);
            // Let the machine settle between saves (and the debouncer forget this one).
            std::thread::sleep(Duration::from_millis(300));
        }
        // A coarse image is shown only after slow renders: a median of those that came.
        let coarse = match to_coarse.len() {
            0 => "–".to_string(),
            n => format!("{:.0} ({n} of {})", median(to_coarse), args.runs),
        };
        println!(
            "| {} | {} | {} | {} | {:.0} | {:.0} | {} | {} |",
            case.name,
            case.image,
            edit.kind,
            coarse,
            median(to_event),
            median(to_png),
            steps(&last),
            std::fs::read_to_string("/proc/loadavg")
                .unwrap_or_default()
                .split(' ')
                .next()
                .unwrap_or("?"),
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("serve-latency: {e}");
            return ExitCode::FAILURE;
        }
    };
    println!("| scene | image | edit | save -> coarse image ms | save -> SSE state ms | save -> PNG in hand ms | server steps of the last save (ms) | load avg |");
    println!("|---|---|---|---|---|---|---|---|");
    for name in &args.scenes {
        let dir = args.dir.join(name);
        let case = match name.as_str() {
            "showcase" => showcase(&dir),
            "blob_1m" => blob(&dir),
            other => Err(format!("unknown scene {other}\n{USAGE}")),
        };
        if let Err(e) = case.and_then(|c| measure(&args, &c)) {
            eprintln!("serve-latency: {name}: {e}");
            return ExitCode::FAILURE;
        }
    }
    ExitCode::SUCCESS
}
