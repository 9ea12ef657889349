//! Shared by the fuzz targets: turning fuzzed text into a checked scene without touching
//! files outside `tests/bad/`.

use std::path::{Path, PathBuf};

use lumen_scene::format::{self, Object};
use lumen_scene::{SceneDesc, SceneError};

/// The fuzzed scene's name: meshes are found relative to `tests/bad/`, whose `meshes/`
/// folder holds good and bad OBJ files.
pub fn origin() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/bad/fuzz.ron")
}

/// A mesh path that stays inside `tests/bad/` (no absolute path, no `..`), so a fuzzed
/// scene never reads `/dev/zero`, a FIFO or a huge file.
fn contained(path: &str) -> bool {
    let p = Path::new(path);
    !p.is_absolute()
        && !p
            .components()
            .any(|c| matches!(c, std::path::Component::ParentDir))
}

/// Parses and checks `text` like `lumen check` does, except that mesh paths leaving
/// `tests/bad/` are replaced by a small triangle before validation.
#[allow(dead_code)] // not every target parses RON
pub fn parse(text: &str) -> Result<SceneDesc, SceneError> {
    let origin = origin();
    let Ok(mut scene) = format::from_str(text) else {
        // A syntax error: the real entry point, with its line/column finder.
        return lumen_scene::parse(text, &origin);
    };
    let mut replaced = false;
    for o in &mut scene.objects {
        if let Object::Mesh { path, .. } = o {
            if !contained(path) {
                *path = "meshes/triangle.obj".to_string();
                replaced = true;
            }
        }
    }
    if replaced {
        lumen_scene::check(&scene, &origin)
    } else {
        lumen_scene::parse(text, &origin)
    }
}
