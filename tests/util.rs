//! Helpers of the end-to-end tests: running the binary, and the test kit's helpers they use.

use std::path::Path;
use std::process::{Command, Output};

pub use lumen_testkit::{
    capture, fuzz_corpus, render, root, scene, set_precision, tmp, world_of, SHIPPED_RON,
};

/// Runs the real `lumen` binary.
pub fn lumen(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lumen"))
        .args(args)
        .output()
        .expect("the lumen binary runs")
}

/// Starts `lumen render SCENE -o OUT --watch` with `extra` arguments, stdout piped.
pub fn spawn_watch(scene: &Path, out: &Path, extra: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_lumen"))
        .args(["render", scene.to_str().unwrap(), "-o"])
        .args([out.to_str().unwrap(), "--watch"])
        .args(extra)
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("the lumen binary starts")
}

/// Runs `lumen render SCENE -o OUT` with `extra` arguments.
pub fn render_cli(scene: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    lumen(&args)
}
