//! Stamps the `lumen` binary's `--version` with the commit it was built from.
//!
//! `LUMEN_VERSION` is `0.1.0 (abc1234)`, or `0.1.0 (abc1234, modified)` when the tracked
//! files the binary is built from ([`SOURCES`]) differ from that commit, where the build runs
//! in a git checkout with `git` on the path; otherwise (a crates.io download, no git) it is
//! the plain package version.
//!
//! It runs again only when those files or the commit change: not for tests, docs or
//! `tests/browser/node_modules` (each rerun relinks the release binary, minutes with LTO),
//! nor for git's index, which `git status` rewrites.
use std::process::Command;

/// What the binary is built from: a change here is a "modified" build.
const SOURCES: [&str; 4] = ["crates", "Cargo.toml", "Cargo.lock", "build.rs"];

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    let text = String::from_utf8(out.stdout).ok()?;
    out.status.success().then(|| text.trim().to_string())
}

fn main() {
    let version = env!("CARGO_PKG_VERSION");
    let stamped = git(&["rev-parse", "--short=10", "HEAD"]).map(|commit| {
        // `git diff --quiet` exits 1 when tracked files differ from HEAD.
        let clean = Command::new("git")
            .args(["diff", "--quiet", "HEAD", "--"])
            .args(SOURCES)
            .status()
            .is_ok_and(|s| s.success());
        if clean {
            format!("{version} ({commit})")
        } else {
            format!("{version} ({commit}, modified)")
        }
    });
    println!(
        "cargo:rustc-env=LUMEN_VERSION={}",
        stamped.as_deref().unwrap_or(version)
    );
    // Run again when HEAD moves (a commit, a checkout) or the sources change. A path that
    // does not exist (no packed-refs yet) would make every build rerun this: left out. (When
    // refs are packed the loose ref goes missing, which reruns this once, naming packed-refs.)
    let mut watched = vec![git(&["rev-parse", "--git-path", "HEAD"])];
    watched.push(git(&["rev-parse", "--git-path", "packed-refs"]));
    if let Some(reference) = git(&["symbolic-ref", "-q", "HEAD"]) {
        watched.push(git(&["rev-parse", "--git-path", &reference]));
    }
    for p in watched.into_iter().flatten() {
        if std::path::Path::new(&p).exists() {
            println!("cargo:rerun-if-changed={p}");
        }
    }
    for path in SOURCES {
        println!("cargo:rerun-if-changed={path}");
    }
}
