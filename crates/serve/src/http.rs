//! The HTTP API: request checks (Host, Origin, sizes, queries) and the routes.

use crate::backend::{ImageFormat, Layer, Pixel, Refusal, Shared};
use crate::query::query_value;
use crate::wire::Request;

/// Largest request body accepted (an edit is a few dozen bytes).
pub const MAX_BODY: usize = 64 << 10;

/// A finished answer.
pub struct Answer {
    status: u16,
    content_type: &'static str,
    body: Vec<u8>,
    headers: Vec<(&'static str, String)>,
}

impl Answer {
    fn new(status: u16, content_type: &'static str, body: impl Into<Vec<u8>>) -> Answer {
        Answer {
            status,
            content_type,
            body: body.into(),
            headers: Vec::new(),
        }
    }

    /// A plain-text error or message.
    pub fn text(status: u16, message: impl Into<String>) -> Answer {
        let mut body = message.into();
        body.push('\n');
        Answer::new(status, "text/plain; charset=utf-8", body)
    }

    fn json(status: u16, body: String) -> Answer {
        Answer::new(status, "application/json", body)
    }

    fn header(mut self, name: &'static str, value: String) -> Answer {
        self.headers.push((name, value));
        self
    }

    /// The response: the headers every answer carries, then its own.
    pub fn into_response(self) -> hyper::Response<http_body_util::Full<hyper::body::Bytes>> {
        let mut headers = vec![
            ("Content-Type", self.content_type),
            ("Cache-Control", "no-store"),
            ("X-Content-Type-Options", "nosniff"),
        ];
        headers.extend(self.headers.iter().map(|(k, v)| (*k, v.as_str())));
        crate::wire::response(self.status, &headers, self.body)
    }

    /// The status.
    pub fn status(&self) -> u16 {
        self.status
    }
}

/// The hosts a request may name: loopback names and addresses with the server's port (and
/// the address given to `--bind`, if it is a specific one).
pub struct Hosts {
    allowed: Vec<String>,
}

impl Hosts {
    /// The allowed `Host` values for a server on `bind`:`port`.
    pub fn new(bind: std::net::IpAddr, port: u16) -> Hosts {
        let mut allowed = vec![
            format!("127.0.0.1:{port}"),
            format!("localhost:{port}"),
            format!("[::1]:{port}"),
        ];
        if !bind.is_unspecified() && !bind.is_loopback() {
            allowed.push(std::net::SocketAddr::new(bind, port).to_string());
        }
        Hosts { allowed }
    }

    fn allows(&self, host: &str) -> bool {
        self.allowed.iter().any(|a| a.eq_ignore_ascii_case(host))
    }
}

/// What to do with a request, decided without the world: answer at once, stream events,
/// or answer on a thread that may wait for the world (a render holds it).
pub enum Plan {
    /// The answer, made without waiting for anything.
    Now(Answer),
    /// Subscribe to the Server-Sent Events.
    Events,
    /// Call [`answer`] where blocking is allowed.
    Blocking,
}

/// Checks `request` (Host, Origin, method) and says how it is to be answered.
pub fn plan(shared: &Shared, hosts: &Hosts, request: &Request) -> Plan {
    // DNS rebinding: a page on another name that resolves here must not reach the API.
    let Some(host) = request.header("Host") else {
        return Plan::Now(Answer::text(403, "a Host header is required"));
    };
    if !hosts.allows(host) {
        return Plan::Now(Answer::text(
            403,
            format!("Host {host:?} is not this server"),
        ));
    }
    let (path, _) = split(request.target());
    match request.method() {
        "POST" => {
            // CSRF: a form or script on another origin must not change the scene.
            if request.header("Origin") != Some(format!("http://{host}").as_str()) {
                return Plan::Now(Answer::text(
                    403,
                    "a change must come from the page's own origin",
                ));
            }
            if path != "/api/edit" {
                return Plan::Now(Answer::text(404, format!("no POST {path}")));
            }
            Plan::Blocking
        }
        "GET" | "HEAD" => {
            if path == "/events" {
                return Plan::Events;
            }
            if let Some((content_type, bytes)) = crate::assets::get(path) {
                return Plan::Now(Answer::new(200, content_type, bytes));
            }
            if path == "/api/state" {
                // `published` is never held across a render.
                return Plan::Now(Answer::json(200, shared.state_line()));
            }
            Plan::Blocking
        }
        _ => Plan::Now(Answer::text(405, "only GET and POST")),
    }
}

/// Answers a request that [`plan`] passed as [`Plan::Blocking`]: it may wait for the world.
pub fn answer(shared: &Shared, request: &Request) -> Answer {
    let (path, query) = split(request.target());
    if request.method() == "POST" {
        // (The body was read whole, within MAX_BODY.)
        return post_edit(shared, request.body());
    }
    get(shared, path, query).unwrap_or_else(|e| e)
}

fn split(target: &str) -> (&str, &str) {
    target.split_once('?').unwrap_or((target, ""))
}

fn post_edit(shared: &Shared, body: &[u8]) -> Answer {
    let value: serde_json::Value = match serde_json::from_slice(body) {
        Ok(v) => v,
        Err(e) => return Answer::text(400, format!("the body is not JSON: {e}")),
    };
    match shared.backend.edit(&value) {
        Ok(state) => Answer::json(202, state),
        Err(e) => Answer::text(400, e.message),
    }
}

fn get(shared: &Shared, path: &str, query: &str) -> Result<Answer, Answer> {
    let backend = &shared.backend;
    Ok(match path {
        "/api/probe" => Answer::json(200, backend.probe(Pixel::new(query))?),
        "/api/arrows" => arrows(shared, query)?,
        "/api/layer" => {
            let name = query_value(query, "name")
                .ok_or_else(|| Answer::text(400, "the query needs name=LAYER"))?;
            layer_answer(backend.layer(name)?)
        }
        "/api/preview" => layer_answer(backend.preview()?),
        "/api/image.png" => image(shared, ImageFormat::Png)?,
        "/api/image.exr" => image(shared, ImageFormat::Exr)?,
        "/api/scene.glb" => Answer::new(200, "model/gltf-binary", backend.scene_glb()?),
        "/api/export.ron" => Answer::new(200, "text/plain; charset=utf-8", backend.export_ron()?)
            .header(
                "Content-Disposition",
                "inline; filename=\"scene.ron\"".into(),
            ),
        _ => return Err(Answer::text(404, format!("no {path}"))),
    })
}

impl From<Refusal> for Answer {
    fn from(r: Refusal) -> Answer {
        Answer::text(r.status, r.message)
    }
}

fn arrows(shared: &Shared, query: &str) -> Result<Answer, Answer> {
    let length = match query_value(query, "length") {
        None => 40.0,
        Some(v) => match v.parse::<f32>() {
            Ok(l) if l.is_finite() && l > 0.0 && l <= 10_000.0 => l,
            _ => {
                return Err(Answer::text(
                    400,
                    format!("length={v:?}: use pixels in (0, 10000]"),
                ))
            }
        },
    };
    let body = shared.backend.arrows(Pixel::new(query), length)?;
    Ok(Answer::json(200, body.to_string()))
}

fn image(shared: &Shared, format: ImageFormat) -> Result<Answer, Answer> {
    let (generation, bytes) = shared.backend.image(format)?;
    let kind = match format {
        ImageFormat::Png => "image/png",
        ImageFormat::Exr => "image/x-exr",
    };
    Ok(Answer::new(200, kind, bytes).header("X-Generation", generation.to_string()))
}

/// A layer as little-endian f32 RGB with its size and generation in headers.
fn layer_answer(layer: Layer) -> Answer {
    let body: Vec<u8> = layer
        .rgb
        .iter()
        .flatten()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    Answer::new(200, "application/octet-stream", body)
        .header("X-Width", layer.width.to_string())
        .header("X-Height", layer.height.to_string())
        .header("X-Generation", layer.generation.to_string())
}
