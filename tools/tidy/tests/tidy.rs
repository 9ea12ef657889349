//! The map holds itself: this checkout's crate graph (`cargo metadata`) against the `layers`
//! block of ARCHITECTURE.md, and the size limits on its Rust sources (`git ls-files`).

use std::collections::BTreeSet;
use std::path::PathBuf;
use std::process::Command;

use lumen_tidy::{layers, size};

/// Rules the workspace breaks today, each with the change that removes it. The test fails when
/// this list is not exactly what is broken: a new violation fails it, and so does a fixed one
/// left here (delete its line then).
const KNOWN: &[&str] = &[];

fn root() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

fn run(program: &str, args: &[&str]) -> Vec<u8> {
    let out = Command::new(program)
        .args(args)
        .current_dir(root())
        .output()
        .unwrap_or_else(|e| panic!("{program}: {e}"));
    assert!(
        out.status.success(),
        "{program} {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// The workspace's packages as `cargo metadata` gives them.
fn metadata() -> serde_json::Value {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let json = run(&cargo, &["metadata", "--format-version", "1", "--no-deps"]);
    serde_json::from_slice(&json).unwrap()
}

#[test]
fn every_dependency_keeps_to_the_layers_of_architecture_md() {
    let map = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let rules =
        layers::Rules::from_markdown(&map).unwrap_or_else(|e| panic!("ARCHITECTURE.md: {e}"));
    let metadata = metadata();
    let (packages, deps) = layers::from_metadata(&metadata);
    assert!(
        packages.len() > 10 && packages.contains("lumen"),
        "{packages:?}"
    );
    let lock = std::fs::read_to_string(root().join("Cargo.lock")).unwrap();
    let known: BTreeSet<String> = lock
        .lines()
        .filter_map(|l| l.strip_prefix("name = \""))
        .map(|l| l.trim_end_matches('"').to_string())
        .collect();

    let broken: BTreeSet<String> = rules
        .check(&packages, &deps, &known)
        .iter()
        .map(|v| v.to_string())
        .collect();
    let expected: BTreeSet<String> = KNOWN.iter().map(|s| s.to_string()).collect();
    let new: Vec<&String> = broken.difference(&expected).collect();
    let fixed: Vec<&String> = expected.difference(&broken).collect();
    assert!(
        new.is_empty() && fixed.is_empty(),
        "against ARCHITECTURE.md's layers:\n{}{}",
        new.iter().map(|v| format!("  {v}\n")).collect::<String>(),
        fixed
            .iter()
            .map(|v| format!("  fixed, so delete it from KNOWN in tools/tidy/tests/tidy.rs: {v}\n"))
            .collect::<String>(),
    );
}

/// Integration tests gathered into one binary per package (a `tests/tests.rs` of modules):
/// each further binary is one more link of the whole dependency graph in every test run.
#[test]
fn every_package_links_at_most_one_integration_test_binary() {
    let metadata = metadata();
    let is_test = |t: &&serde_json::Value| {
        t["kind"]
            .as_array()
            .is_some_and(|k| k.contains(&"test".into()))
    };
    let many: Vec<String> = metadata["packages"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|p| {
            let tests: Vec<&str> = p["targets"]
                .as_array()?
                .iter()
                .filter(is_test)
                .filter_map(|t| t["name"].as_str())
                .collect();
            (tests.len() > 1).then(|| {
                format!(
                    "{}: {}",
                    p["name"].as_str().unwrap_or("?"),
                    tests.join(", ")
                )
            })
        })
        .collect();
    assert!(
        many.is_empty(),
        "packages with several integration-test binaries (gather them in tests/tests.rs): {many:?}"
    );
}

#[test]
fn no_file_over_900_lines_and_no_function_over_150_outside_tests() {
    let listed = run("git", &["ls-files", "-z", "*.rs"]);
    let paths: Vec<String> = String::from_utf8(listed)
        .unwrap()
        .split('\0')
        .filter(|p| !p.is_empty())
        .map(String::from)
        .collect();
    assert!(paths.len() > 100, "only {} Rust files listed", paths.len());
    let texts: Vec<(String, String)> = paths
        .into_iter()
        .map(|p| {
            let text =
                std::fs::read_to_string(root().join(&p)).unwrap_or_else(|e| panic!("{p}: {e}"));
            (p, text)
        })
        .collect();
    let report = size::check(texts.iter().map(|(p, t)| (p.as_str(), t.as_str())));
    println!(
        "size: longest file {} ({} lines outside tests), longest function {} ({} lines)",
        report.longest_file.1, report.longest_file.0, report.longest_fn.1, report.longest_fn.0
    );
    assert!(
        report.violations.is_empty(),
        "size:\n  {}",
        report.violations.join("\n  ")
    );
}
