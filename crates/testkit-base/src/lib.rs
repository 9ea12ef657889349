//! The half of lumen's test kit that depends on no lumen crate: the one small random
//! generator ([`SplitMix`]), the repository's paths ([`root`], [`scene`], [`course_scenes`],
//! [`fuzz_corpus`]) and a TCP listener that keeps what one client sends ([`capture`]).
//!
//! It is a crate of its own, apart from `lumen-testkit` (which builds worlds and renders, and
//! so depends on lumen-render and everything below it), because the low crates test themselves
//! with it: were lumen-geometry, lumen-shading or lumen-scene to dev-depend on a crate that
//! depends on them, their unit tests would link a second copy of the crate under test (whose
//! types do not match the first) and `cargo test -p lumen-geometry` would build the renderer.
//! Features would not separate the two halves: a workspace build unifies them. `tools/gen`
//! draws its scenes from the same generator, so benchmarks and tests share one sequence.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod capture;
mod rng;

use std::path::{Path, PathBuf};

pub use capture::capture;
pub use rng::SplitMix;

/// The repository root (the folder of the workspace's `Cargo.toml`), without `..` in it.
pub fn root() -> PathBuf {
    // This crate is `crates/testkit-base`.
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    here.ancestors()
        .nth(2)
        .expect("crates/testkit-base")
        .to_path_buf()
}

/// The RON scenes shipped in `scenes/` (a render test checks that this list is all of them).
pub const SHIPPED_RON: [&str; 6] = [
    "showcase.ron",
    "directional.ron",
    "point.ron",
    "spot.ron",
    "transmission.ron",
    "mesh.ron",
];

/// Every RON scene in `scenes/` and `scenes/hard/`, sorted.
pub fn ron_scenes() -> Vec<PathBuf> {
    let mut paths = Vec::new();
    for dir in ["scenes", "scenes/hard"] {
        for entry in std::fs::read_dir(root().join(dir)).expect("the scene folders") {
            let path = entry.expect("a scene folder entry").path();
            if path.extension().and_then(|e| e.to_str()) == Some("ron") {
                paths.push(path);
            }
        }
    }
    paths.sort();
    paths
}

/// A shipped scene's path (`scenes/NAME`).
pub fn scene(name: &str) -> PathBuf {
    root().join("scenes").join(name)
}

/// A fresh temporary folder, removed when dropped.
pub fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().expect("a temporary folder")
}

/// The course's `.ray` scenes (`shared/course-scenes` beside the checkout), or `None`, saying
/// so on stderr, where they are absent: the tests that read them then pass without them.
pub fn course_scenes() -> Option<PathBuf> {
    let dir = root().join("../shared/course-scenes");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("skipped: {} is absent", dir.display());
        None
    }
}

/// The files of the fuzz corpus `fuzz/corpus/NAME` with their bytes, sorted; the corpus must
/// not be empty.
pub fn fuzz_corpus(name: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = root().join("fuzz").join("corpus").join(name);
    let mut files: Vec<(PathBuf, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| {
            let path = e.unwrap().path();
            let bytes = std::fs::read(&path).unwrap();
            (path, bytes)
        })
        .collect();
    files.sort();
    assert!(!files.is_empty(), "{} is empty", dir.display());
    files
}
