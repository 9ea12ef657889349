//! What the server asks of the scene, answered in wire-ready data: the [`Backend`] the binary
//! implements (with a live session), and the [`Notifier`] through which it tells the page.

use std::sync::Arc;

use serde_json::Value;

use crate::query::query_value;
use crate::sse::Hub;

/// A request the backend refuses: the HTTP status and the plain-text message.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Refusal {
    /// The status (400: the request is wrong, 503: no image yet, 500: the backend failed).
    pub status: u16,
    /// Why, in words.
    pub message: String,
}

impl Refusal {
    /// A refusal with `status` and `message`.
    pub fn new(status: u16, message: impl Into<String>) -> Refusal {
        Refusal {
            status,
            message: message.into(),
        }
    }
}

/// An image as linear f32 RGB, row by row, with the generation of the image it belongs to.
#[derive(Clone, Debug, PartialEq)]
pub struct Layer {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The generation of the full image (that of the one to come, for a preview).
    pub generation: u64,
    /// `width * height` RGB triples.
    pub rgb: Vec<[f32; 3]>,
}

/// The encodings `/api/image.*` serves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageFormat {
    /// PNG (8 bits, sRGB).
    Png,
    /// OpenEXR (f32, linear).
    Exr,
}

/// The pixel a query names (`x=N&y=N`), checked against the image the backend holds.
#[derive(Clone, Copy, Debug)]
pub struct Pixel<'q> {
    query: &'q str,
}

impl<'q> Pixel<'q> {
    /// The pixel of `query`.
    pub fn new(query: &'q str) -> Pixel<'q> {
        Pixel { query }
    }

    /// The pixel's `x`, `y`, inside a `width` x `height` image.
    pub fn within(&self, width: u32, height: u32) -> Result<(u32, u32), Refusal> {
        let query = self.query;
        let coord = |name: &str, limit: u32| -> Result<u32, Refusal> {
            let v = query_value(query, name)
                .ok_or_else(|| Refusal::new(400, format!("the query needs {name}=N")))?;
            let n: u32 = v
                .parse()
                .map_err(|_| Refusal::new(400, format!("{name}={v:?} is not a pixel index")))?;
            if n >= limit {
                return Err(Refusal::new(
                    400,
                    format!("{name}={n} is outside the {width}x{height} image"),
                ));
            }
            Ok(n)
        };
        Ok((coord("x", width)?, coord("y", height)?))
    }
}

/// The scene behind the server. Each call may wait for a render to finish; every answer is
/// what goes on the wire.
pub trait Backend: Send + Sync + 'static {
    /// The state JSON on one line (`/api/state`, the first SSE event).
    fn state(&self) -> String;
    /// Applies the edit `body` describes; the new state JSON, or why it was refused.
    fn edit(&self, body: &Value) -> Result<String, Refusal>;
    /// The probe JSON of a pixel, with its line end.
    fn probe(&self, at: Pixel<'_>) -> Result<String, Refusal>;
    /// The arrows of a pixel, `length` pixels long, as JSON.
    fn arrows(&self, at: Pixel<'_>, length: f32) -> Result<Value, Refusal>;
    /// A layer of the latest image by name (`beauty`, `diffuse.L0`, ...).
    fn layer(&self, name: &str) -> Result<Layer, Refusal>;
    /// The latest coarse image.
    fn preview(&self) -> Result<Layer, Refusal>;
    /// The latest image, encoded, with its generation.
    fn image(&self, format: ImageFormat) -> Result<(u64, Vec<u8>), Refusal>;
    /// The scene with its edits as glTF binary.
    fn scene_glb(&self) -> Result<Vec<u8>, Refusal>;
    /// The scene with its edits as RON.
    fn export_ron(&self) -> Result<String, Refusal>;
}

/// Tells the page's open event streams what the backend published; cheap to clone.
#[derive(Clone, Default)]
pub struct Notifier {
    pub(crate) hub: Arc<Hub>,
}

impl Notifier {
    /// A new state (its JSON on one line).
    pub fn state(&self, json: &str) {
        self.hub.publish("state", json);
    }

    /// A coarse image of the state being rendered, whose full image will be `generation`.
    pub fn preview(&self, generation: u64) {
        let data = format!("{{\"generation\":{generation}}}");
        self.hub.publish("preview", &data);
    }
}

/// What the connections share.
pub struct Shared {
    /// The scene.
    pub backend: Arc<dyn Backend>,
    /// The SSE clients.
    pub hub: Arc<Hub>,
}

impl Shared {
    /// The state JSON on one line.
    pub fn state_line(&self) -> String {
        self.backend.state()
    }
}
