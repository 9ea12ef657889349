//! The modules of `lumen serve`'s page, built into the native module so that the notebook
//! inspector (`lumen_rt.Inspector`) runs the same files as the page, from one source
//! (`crates/serve/assets`), with nothing fetched from the network.

use pyo3::prelude::*;
use pyo3::types::PyBytes;

/// One file: its path under `crates/serve/assets` and its bytes.
macro_rules! file {
    ($path:literal) => {
        (
            $path,
            include_bytes!(concat!("../../../serve/assets/", $path)) as &[u8],
        )
    };
}

/// What the inspector loads: the app, its style and three.js, as the page's import map names
/// them (`three` and `three/addons/` are the vendored build). The page's own entry
/// (`page.js`) and its HTTP transport are not needed: the widget brings its own.
const FILES: &[(&str, &[u8])] = &[
    file!("app.css"),
    file!("app.js"),
    file!("markup.js"),
    file!("view.js"),
    file!("panel.js"),
    file!("3d/main.js"),
    file!("3d/camera-model.js"),
    file!("3d/stage.js"),
    file!("3d/actions.js"),
    file!("3d/scene.js"),
    file!("3d/gizmos.js"),
    file!("3d/vectors.js"),
    file!("3d/lines.js"),
    file!("3d/pointer.js"),
    file!("vendor/three/build/three.module.min.js"),
    file!("vendor/three/build/three.core.min.js"),
    file!("vendor/three/examples/jsm/loaders/GLTFLoader.js"),
    file!("vendor/three/examples/jsm/utils/BufferGeometryUtils.js"),
    file!("vendor/three/examples/jsm/controls/OrbitControls.js"),
    file!("vendor/three/examples/jsm/lines/Line2.js"),
    file!("vendor/three/examples/jsm/lines/LineGeometry.js"),
    file!("vendor/three/examples/jsm/lines/LineMaterial.js"),
    file!("vendor/three/examples/jsm/lines/LineSegments2.js"),
    file!("vendor/three/examples/jsm/lines/LineSegmentsGeometry.js"),
];

/// The page's files as `(path, bytes)` pairs, in the order above.
#[pyfunction]
pub fn page_files(py: Python<'_>) -> Vec<(&'static str, Bound<'_, PyBytes>)> {
    FILES
        .iter()
        .map(|(path, bytes)| (*path, PyBytes::new(py, bytes)))
        .collect()
}
