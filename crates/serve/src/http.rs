//! The HTTP API: request checks (Host, Origin, sizes, queries) and the routes.

use std::sync::Arc;

use lumen_render::aov::{Aov, AovSet};
use lumen_render::output::{encode, OutputFormat};
use lumen_render::{Frame, LayerName};

use crate::live::{lock, Shared};
use crate::view;
use crate::wire::Request;
use lumen_render::probe::json::probe_json;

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
    match crate::edit_json::edit(&value).and_then(|edit| shared.edit(&edit)) {
        Ok(state) => Answer::json(202, state),
        Err(e) => Answer::text(400, e),
    }
}

fn get(shared: &Shared, path: &str, query: &str) -> Result<Answer, Answer> {
    Ok(match path {
        "/api/probe" => probe(shared, query)?,
        "/api/arrows" => arrows(shared, query)?,
        "/api/layer" => layer(shared, query)?,
        "/api/preview" => preview(shared)?,
        "/api/image.png" => image(shared, OutputFormat::Png)?,
        "/api/image.exr" => image(shared, OutputFormat::Exr)?,
        "/api/scene.glb" => {
            let session = lock(&shared.session);
            let bytes = lumen_gltf::write(session.desc(), lumen_gltf::WriteFormat::Glb)
                .map_err(|e| Answer::text(500, format!("cannot write glTF: {e}")))?;
            Answer::new(200, "model/gltf-binary", bytes)
        }
        "/api/export.ron" => {
            let scene = lock(&shared.session).edited_scene();
            let text = lumen_scene::format::to_string(&scene)
                .map_err(|e| Answer::text(500, format!("cannot write RON: {e}")))?;
            Answer::new(200, "text/plain; charset=utf-8", text).header(
                "Content-Disposition",
                "inline; filename=\"scene.ron\"".into(),
            )
        }
        _ => return Err(Answer::text(404, format!("no {path}"))),
    })
}

/// The value of `name` in a query string (`a=1&b=2`); no endpoint needs escapes.
pub fn query_value<'q>(query: &'q str, name: &str) -> Option<&'q str> {
    query
        .split('&')
        .filter_map(|kv| kv.split_once('='))
        .find(|(k, _)| *k == name)
        .map(|(_, v)| v)
}

/// The pixel `x`, `y` of the query, inside a `width` x `height` image.
pub fn pixel(query: &str, width: u32, height: u32) -> Result<(u32, u32), Answer> {
    let coord = |name: &str, limit: u32| -> Result<u32, Answer> {
        let v = query_value(query, name)
            .ok_or_else(|| Answer::text(400, format!("the query needs {name}=N")))?;
        let n: u32 = v
            .parse()
            .map_err(|_| Answer::text(400, format!("{name}={v:?} is not a pixel index")))?;
        if n >= limit {
            return Err(Answer::text(
                400,
                format!("{name}={n} is outside the {width}x{height} image"),
            ));
        }
        Ok(n)
    };
    Ok((coord("x", width)?, coord("y", height)?))
}

fn probe(shared: &Shared, query: &str) -> Result<Answer, Answer> {
    let session = lock(&shared.session);
    let world = session.world();
    let view = view(world).ok_or_else(|| Answer::text(503, "no image rendered yet"))?;
    let cam = &view.camera.camera;
    let (x, y) = pixel(query, cam.width(), cam.height())?;
    let p = lumen_render::probe(&view, x, y);
    let mut text = probe_json(world, view.lights, &p);
    // `lumen probe --json` prints it with a line end.
    text.push('\n');
    Ok(Answer::json(200, text))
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
    let session = lock(&shared.session);
    let view = view(session.world()).ok_or_else(|| Answer::text(503, "no image rendered yet"))?;
    let cam = &view.camera.camera;
    let (x, y) = pixel(query, cam.width(), cam.height())?;
    let segment =
        |s: Option<[(f32, f32); 2]>| s.map(|[a, b]| serde_json::json!([[a.0, a.1], [b.0, b.1]]));
    let body = match lumen_render::overlay::pixel_arrows(&view, x, y, length) {
        None => serde_json::json!({"x": x, "y": y, "n": null, "flipped": false, "lights": []}),
        Some(a) => serde_json::json!({
            "x": x,
            "y": y,
            "n": segment(a.n),
            "flipped": a.flipped,
            "lights": a.lights.iter().map(|l| serde_json::json!({
                "index": l.index,
                "ld": segment(l.ld),
                "dr": segment(l.dr),
                "occluded": l.occluded,
            })).collect::<Vec<_>>(),
        }),
    };
    Ok(Answer::json(200, body.to_string()))
}

fn latest(shared: &Shared) -> Result<(u64, Arc<Frame>), Answer> {
    let p = lock(&shared.published);
    let frame = p
        .frame
        .clone()
        .ok_or_else(|| Answer::text(503, "no image rendered yet"))?;
    Ok((p.summary.generation, frame))
}

fn image(shared: &Shared, format: OutputFormat) -> Result<Answer, Answer> {
    let (generation, frame) = latest(shared)?;
    let fail = |e: image::ImageError| Answer::text(500, format!("cannot encode: {e}"));
    let (bytes, kind) = match format {
        OutputFormat::Png => {
            let mut cache = lock(&shared.png);
            let bytes = match &*cache {
                Some((g, b)) if *g == generation => Arc::clone(b),
                _ => {
                    let b = Arc::new(encode(&frame, OutputFormat::Png).map_err(fail)?);
                    *cache = Some((generation, Arc::clone(&b)));
                    b
                }
            };
            ((*bytes).clone(), "image/png")
        }
        OutputFormat::Exr => (encode(&frame, format).map_err(fail)?, "image/x-exr"),
    };
    Ok(Answer::new(200, kind, bytes).header("X-Generation", generation.to_string()))
}

/// The latest coarse image, as a layer; its generation is that of the full image to come.
fn preview(shared: &Shared) -> Result<Answer, Answer> {
    let (generation, frame) = lock(&shared.preview)
        .clone()
        .ok_or_else(|| Answer::text(404, "no coarse image made yet"))?;
    Ok(layer_answer(&frame, generation))
}

fn layer(shared: &Shared, query: &str) -> Result<Answer, Answer> {
    let name = query_value(query, "name")
        .ok_or_else(|| Answer::text(400, "the query needs name=LAYER"))?;
    let (generation, frame) = latest(shared)?;
    let values = if name == "beauty" {
        (*frame).clone()
    } else {
        let set = aovs(shared, generation)?;
        layer_of(&set, name).ok_or_else(|| Answer::text(400, format!("no layer {name:?}")))?
    };
    Ok(layer_answer(&values, generation))
}

/// A frame as little-endian f32 RGB with its size and generation in headers.
fn layer_answer(values: &Frame, generation: u64) -> Answer {
    let body: Vec<u8> = values
        .pixels
        .iter()
        .flat_map(|p| p.to_array())
        .flat_map(f32::to_le_bytes)
        .collect();
    Answer::new(200, "application/octet-stream", body)
        .header("X-Width", values.width.to_string())
        .header("X-Height", values.height.to_string())
        .header("X-Generation", generation.to_string())
}

/// The AOVs of the latest image, or 503 before the first.
fn aovs(shared: &Shared, generation: u64) -> Result<Arc<AovSet>, Answer> {
    shared
        .aovs(generation)
        .ok_or_else(|| Answer::text(503, "no image rendered yet"))
}

fn layer_of(set: &AovSet, name: &str) -> Option<Frame> {
    match name.parse().ok()? {
        // The clip layer is the marking itself (red: clipped, magenta: not finite).
        LayerName::Aov(Aov::Clip) => Some(set.preview(Aov::Clip)),
        name => set.layer(name),
    }
}
