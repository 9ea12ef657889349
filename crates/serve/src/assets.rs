//! The page's static files, built into the binary so the page works offline and from any
//! folder: path → (content type, bytes). three.js is vendored under `assets/vendor/three`
//! (its version, source and sums in the README there).

const HTML: &str = "text/html; charset=utf-8";
const JS: &str = "text/javascript; charset=utf-8";
const CSS: &str = "text/css; charset=utf-8";
const TEXT: &str = "text/plain; charset=utf-8";

/// One file of the page: the path it is served at, its type, and its bytes.
macro_rules! file {
    ($path:literal, $kind:expr) => {
        (
            concat!("/", $path),
            $kind,
            include_bytes!(concat!("../assets/", $path)) as &[u8],
        )
    };
}

/// Every file the page may ask for.
const FILES: &[(&str, &str, &[u8])] = &[
    file!("index.html", HTML),
    file!("app.css", CSS),
    file!("page.js", JS),
    file!("http.js", JS),
    file!("app.js", JS),
    file!("markup.js", JS),
    file!("view.js", JS),
    file!("panel.js", JS),
    file!("3d/main.js", JS),
    file!("3d/camera-model.js", JS),
    file!("3d/stage.js", JS),
    file!("3d/actions.js", JS),
    file!("3d/scene.js", JS),
    file!("3d/gizmos.js", JS),
    file!("3d/vectors.js", JS),
    file!("3d/lines.js", JS),
    file!("3d/pointer.js", JS),
    file!("vendor/three/LICENSE", TEXT),
    file!("vendor/three/README.md", TEXT),
    file!("vendor/three/build/three.module.min.js", JS),
    file!("vendor/three/build/three.core.min.js", JS),
    file!("vendor/three/examples/jsm/loaders/GLTFLoader.js", JS),
    file!("vendor/three/examples/jsm/utils/BufferGeometryUtils.js", JS),
    file!("vendor/three/examples/jsm/controls/OrbitControls.js", JS),
    file!("vendor/three/examples/jsm/lines/Line2.js", JS),
    file!("vendor/three/examples/jsm/lines/LineGeometry.js", JS),
    file!("vendor/three/examples/jsm/lines/LineMaterial.js", JS),
    file!("vendor/three/examples/jsm/lines/LineSegments2.js", JS),
    file!(
        "vendor/three/examples/jsm/lines/LineSegmentsGeometry.js",
        JS
    ),
];

/// The file served at `path`, if there is one.
pub fn get(path: &str) -> Option<(&'static str, &'static [u8])> {
    let path = if path == "/" { "/index.html" } else { path };
    FILES
        .iter()
        .find(|(p, _, _)| *p == path)
        .map(|(_, kind, bytes)| (*kind, *bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_page_and_three_are_served() {
        assert_eq!(get("/").map(|f| f.0), Some(HTML));
        assert_eq!(get("/index.html"), get("/"));
        let (kind, three) = get("/vendor/three/build/three.module.min.js").unwrap();
        assert_eq!(kind, JS);
        assert!(three.len() > 100_000);
        assert!(get("/vendor/three/").is_none());
        assert!(get("/../Cargo.toml").is_none());
    }

    #[test]
    fn every_module_the_page_imports_is_in_the_table() {
        // Relative imports of the page's own modules (`from "./x.js"`) must resolve here.
        for (path, _, bytes) in FILES.iter().filter(|f| f.0.starts_with("/3d/")) {
            let text = std::str::from_utf8(bytes).unwrap();
            for import in text.split("from \"./").skip(1) {
                let name = import.split('"').next().unwrap();
                let full = format!("/3d/{name}");
                assert!(
                    get(&full).is_some(),
                    "{path} imports {full}, which is not served"
                );
            }
        }
    }

    /// The served path a relative import `spec` of the module at `path` names.
    fn resolve(path: &str, spec: &str) -> String {
        let mut parts: Vec<&str> = path.split('/').collect();
        parts.pop(); // the module's own file name
        for part in spec.split('/') {
            match part {
                "." => {}
                ".." => {
                    parts.pop();
                }
                name => parts.push(name),
            }
        }
        parts.join("/")
    }

    #[test]
    fn every_relative_import_of_every_page_module_is_served() {
        // The page is ES modules that import one another (`./`, `../`), and index.html loads
        // its entry: each must be in the table, or the page stops at a 404.
        let entry = std::str::from_utf8(get("/").unwrap().1).unwrap();
        assert!(entry.contains(r#"<script type="module" src="page.js">"#));
        let mut seen = 0;
        for (path, _, bytes) in FILES
            .iter()
            .filter(|f| f.1 == JS && !f.0.starts_with("/vendor/"))
        {
            let text = std::str::from_utf8(bytes).unwrap();
            for import in text.split(" from \"").skip(1) {
                let spec = import.split('"').next().unwrap();
                if !spec.starts_with('.') {
                    assert!(
                        spec.starts_with("three"),
                        "{path} imports {spec}: not vendored"
                    );
                    continue;
                }
                let full = resolve(path, spec);
                assert!(
                    get(&full).is_some(),
                    "{path} imports {full}, which is not served"
                );
                seen += 1;
            }
        }
        assert_eq!(resolve("/3d/stage.js", "../view.js"), "/view.js");
        assert!(seen >= 20, "only {seen} relative imports found");
    }
}
