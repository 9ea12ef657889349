//! Stamps the `lumen` binary's `--version` with the commit it was built from.
//!
//! `LUMEN_VERSION` is `0.1.0 (abc1234)`, or `0.1.0 (abc1234, modified)` when tracked files
//! differ from that commit, where the build runs in a git checkout with `git` on the path;
//! otherwise (a crates.io download, no git) it is the plain package version.
use std::process::Command;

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
    // Run again when HEAD moves (a commit, a checkout) or the index or sources change.
    for path in ["HEAD", "index", "packed-refs"] {
        if let Some(p) = git(&["rev-parse", "--git-path", path]) {
            println!("cargo:rerun-if-changed={p}");
        }
    }
    if let Some(reference) = git(&["symbolic-ref", "-q", "HEAD"]) {
        if let Some(p) = git(&["rev-parse", "--git-path", &reference]) {
            println!("cargo:rerun-if-changed={p}");
        }
    }
    for path in ["crates", "tests", "Cargo.toml", "build.rs"] {
        println!("cargo:rerun-if-changed={path}");
    }
}
