//! `lumen serve`'s scene: a [`lumen_serve::Backend`] over a live session, answering the HTTP
//! API in wire-ready data, and the display thread that shows each new image in tev.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use lumen_render::aov::{render_aovs, AovSet};
use lumen_render::output::{encode, OutputFormat};
use lumen_render::probe::json::probe_json;
use lumen_render::{view, Frame, RenderOptions};
use lumen_serve::{Backend, ImageFormat, Layer, Notifier, Pixel, Refusal};
use lumen_session::live::{lock, Event, Listener, Live, Signal};
use lumen_session::summary::Summary;
use serde_json::Value;

/// The live session and the caches of its latest image's encodings.
pub struct LiveBackend {
    /// The session, its loader and render threads, and what they publish.
    pub live: Live,
    /// The AOVs of the latest image, rendered on the first request for them.
    layers: Mutex<Option<(u64, Arc<AovSet>)>>,
    /// The PNG of the latest image, encoded on the first request for it.
    png: Mutex<Option<(u64, Arc<Vec<u8>>)>>,
}

/// The state JSON on one line, as `/api/state` and SSE send it.
fn state_json(summary: &Summary) -> String {
    // Through `Value`, whose maps sort their keys, as the API has always written them.
    let value = serde_json::to_value(summary).unwrap_or(Value::Null);
    value.to_string()
}

/// The listener that tells the page (and the display thread, through `shown`) what the
/// session published.
pub fn listener(notifier: Notifier, shown: Arc<Signal>) -> Listener {
    Box::new(move |event| match event {
        Event::State(summary) => notifier.state(&state_json(summary)),
        Event::Image { .. } => shown.raise(),
        Event::Preview { generation } => notifier.preview(generation),
        Event::Error(_) => {}
    })
}

fn no_image() -> Refusal {
    Refusal::new(503, "no image rendered yet")
}

impl LiveBackend {
    /// A backend over `live`.
    pub fn new(live: Live) -> LiveBackend {
        LiveBackend {
            live,
            layers: Mutex::new(None),
            png: Mutex::new(None),
        }
    }

    /// The latest full image and its generation.
    fn latest(&self) -> Option<(u64, Arc<Frame>)> {
        let p = self.live.published();
        p.frame.clone().map(|f| (p.summary.generation, f))
    }

    /// The AOVs of the world's current render data, cached for `generation`; `None` before
    /// the first image.
    fn aovs(&self, generation: u64) -> Option<Arc<AovSet>> {
        let mut cache = lock(&self.layers);
        if let Some((g, set)) = &*cache {
            if *g == generation {
                return Some(Arc::clone(set));
            }
        }
        let session = self.live.session();
        let view = view(session.world())?;
        let set = Arc::new(render_aovs(&view, &RenderOptions::default(), true));
        *cache = Some((generation, Arc::clone(&set)));
        Some(set)
    }

    /// Hands every new image (the newest, when several came meanwhile) and its AOVs to
    /// `hook`, until the session stops; `shown` is raised with each new image.
    pub fn display(&self, shown: &Signal, mut hook: impl FnMut(&Frame, &AovSet)) {
        let mut last = 0;
        while !self.live.is_stopped() {
            match self.latest() {
                Some((generation, frame)) if generation != last => {
                    if let Some(set) = self.aovs(generation) {
                        hook(&frame, &set);
                    }
                    last = generation;
                }
                _ => {
                    shown.take(Duration::from_millis(200));
                }
            }
        }
    }
}

fn layer(frame: &Frame, generation: u64) -> Layer {
    Layer {
        width: frame.width,
        height: frame.height,
        generation,
        rgb: frame.pixels.iter().map(|p| p.to_array()).collect(),
    }
}

impl Backend for LiveBackend {
    fn state(&self) -> String {
        state_json(&self.live.published().summary)
    }

    fn edit(&self, body: &Value) -> Result<String, Refusal> {
        let refuse = |e: lumen_session::edit_json::BadEdit| Refusal::new(400, e.to_string());
        let edit = lumen_session::edit_json::edit(body).map_err(refuse)?;
        self.live.edit(&edit).map_err(|e| refuse(e.into()))?;
        Ok(self.state())
    }

    fn probe(&self, at: Pixel<'_>) -> Result<String, Refusal> {
        let session = self.live.session();
        let world = session.world();
        let view = view(world).ok_or_else(no_image)?;
        let cam = &view.camera.camera;
        let (x, y) = at.within(cam.width(), cam.height())?;
        let p = lumen_render::probe(&view, x, y);
        let mut text = probe_json(world, view.lights, &p);
        // `lumen probe --json` prints it with a line end.
        text.push('\n');
        Ok(text)
    }

    fn arrows(&self, at: Pixel<'_>, length: f32) -> Result<Value, Refusal> {
        let session = self.live.session();
        let view = view(session.world()).ok_or_else(no_image)?;
        let cam = &view.camera.camera;
        let (x, y) = at.within(cam.width(), cam.height())?;
        Ok(lumen_session::arrows::arrows_json(&view, x, y, length))
    }

    fn layer(&self, name: &str) -> Result<Layer, Refusal> {
        let (generation, frame) = self.latest().ok_or_else(no_image)?;
        if name == "beauty" {
            return Ok(layer(&frame, generation));
        }
        let set = self.aovs(generation).ok_or_else(no_image)?;
        let values = name
            .parse()
            .ok()
            .and_then(|name| set.shown_layer(name))
            .ok_or_else(|| Refusal::new(400, format!("no layer {name:?}")))?;
        Ok(layer(&values, generation))
    }

    fn preview(&self) -> Result<Layer, Refusal> {
        let preview = self.live.published().preview.clone();
        let (generation, frame) =
            preview.ok_or_else(|| Refusal::new(404, "no coarse image made yet"))?;
        Ok(layer(&frame, generation))
    }

    fn image(&self, format: ImageFormat) -> Result<(u64, Vec<u8>), Refusal> {
        let (generation, frame) = self.latest().ok_or_else(no_image)?;
        let fail = |e| Refusal::new(500, format!("cannot encode: {e}"));
        let bytes = match format {
            ImageFormat::Png => {
                let mut cache = lock(&self.png);
                let bytes = match &*cache {
                    Some((g, b)) if *g == generation => Arc::clone(b),
                    _ => {
                        let b = Arc::new(encode(&frame, OutputFormat::Png).map_err(fail)?);
                        *cache = Some((generation, Arc::clone(&b)));
                        b
                    }
                };
                (*bytes).clone()
            }
            ImageFormat::Exr => encode(&frame, OutputFormat::Exr).map_err(fail)?,
        };
        Ok((generation, bytes))
    }

    fn scene_glb(&self) -> Result<Vec<u8>, Refusal> {
        let session = self.live.session();
        lumen_gltf::write(session.desc(), lumen_gltf::WriteFormat::Glb)
            .map_err(|e| Refusal::new(500, format!("cannot write glTF: {e}")))
    }

    fn export_ron(&self) -> Result<String, Refusal> {
        let scene = self.live.session().edited_scene();
        lumen_scene::format::to_string(&scene)
            .map_err(|e| Refusal::new(500, format!("cannot write RON: {e}")))
    }
}
