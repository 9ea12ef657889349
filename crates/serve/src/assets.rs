//! The page's static files, built into the binary so the page works offline and from any
//! folder: path → (content type, bytes).

/// The file served at `path`, if there is one.
pub fn get(path: &str) -> Option<(&'static str, &'static [u8])> {
    const JS: &str = "text/javascript; charset=utf-8";
    Some(match path {
        "/" | "/index.html" => (
            "text/html; charset=utf-8",
            include_bytes!("../assets/index.html"),
        ),
        "/app.js" => (JS, include_bytes!("../assets/app.js")),
        "/view.js" => (JS, include_bytes!("../assets/view.js")),
        "/panel.js" => (JS, include_bytes!("../assets/panel.js")),
        "/app.css" => (
            "text/css; charset=utf-8",
            include_bytes!("../assets/app.css"),
        ),
        _ => return None,
    })
}
