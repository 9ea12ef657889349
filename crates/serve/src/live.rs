//! What the server's connections share: the live session ([`lumen_session::live`], which
//! watches, reloads and renders), the SSE clients it tells, the caches of the latest image's
//! encodings, and the display thread for tev.

use std::sync::Arc;

use lumen_render::aov::{render_aovs, AovSet};
use lumen_render::{Frame, RenderOptions};
use lumen_session::edit::Edit;
use lumen_session::live::{lock, Event, Listener, Live, Signal};
use lumen_session::summary::Summary;

use crate::sse::Hub;

/// Everything the server's threads share.
pub struct Shared {
    /// The session, its loader and render threads, and what they publish.
    pub live: Live,
    /// The SSE clients.
    pub hub: Arc<Hub>,
    /// The AOVs of the latest image, rendered on the first `/api/layer` request for it.
    pub layers: std::sync::Mutex<Option<(u64, Arc<AovSet>)>>,
    /// The PNG of the latest image, encoded on the first request for it.
    pub png: std::sync::Mutex<Option<(u64, Arc<Vec<u8>>)>>,
    /// "A new image was published": taken by the display thread, if there is one.
    pub shown: Arc<Signal>,
}

/// Called with each new image and its AOVs, on a thread of its own (so that a slow viewer
/// never holds up the page): `lumen serve --display-server` sends them to tev with it.
pub type DisplayHook = Box<dyn FnMut(&Frame, &AovSet) + Send>;

/// How often the display thread looks at the quit flag.
const TICK: std::time::Duration = std::time::Duration::from_millis(200);

/// The state JSON on one line, as `/api/state` and SSE send it.
pub fn state_json(summary: &Summary) -> String {
    // Through `Value`, whose maps sort their keys, as the API has always written them.
    let value = serde_json::to_value(summary).unwrap_or(serde_json::Value::Null);
    value.to_string()
}

/// The listener that tells the SSE clients (and the display thread) what the session
/// published.
pub fn listener(hub: &Arc<Hub>, shown: &Arc<Signal>) -> Listener {
    let (hub, shown) = (Arc::clone(hub), Arc::clone(shown));
    Box::new(move |event| match event {
        Event::State(summary) => hub.publish("state", &state_json(summary)),
        Event::Image { .. } => shown.raise(),
        Event::Preview { generation } => {
            hub.publish("preview", &format!("{{\"generation\":{generation}}}"));
        }
        Event::Error(_) => {}
    })
}

impl Shared {
    /// The state JSON on one line.
    pub fn state_line(&self) -> String {
        state_json(&self.live.published().summary)
    }

    /// Applies an in-page edit; answers the new state JSON, or the reason it was refused.
    pub fn edit(&self, edit: &Edit) -> Result<String, String> {
        self.live.edit(edit)?;
        Ok(self.state_line())
    }

    /// The latest full image and its generation.
    pub fn latest(&self) -> Option<(u64, Arc<Frame>)> {
        let p = self.live.published();
        p.frame.clone().map(|f| (p.summary.generation, f))
    }

    /// The AOVs of the world's current render data, cached for `generation`; `None` before
    /// the first image.
    pub fn aovs(&self, generation: u64) -> Option<Arc<AovSet>> {
        let mut cache = lock(&self.layers);
        if let Some((g, set)) = &*cache {
            if *g == generation {
                return Some(Arc::clone(set));
            }
        }
        let session = self.live.session();
        let view = crate::view(session.world())?;
        let set = Arc::new(render_aovs(&view, &RenderOptions::default(), true));
        *cache = Some((generation, Arc::clone(&set)));
        Some(set)
    }

    /// The display thread: hands every new image (the newest, when several came meanwhile)
    /// and its AOVs to `hook`, until the session stops.
    pub fn display_thread(&self, mut hook: DisplayHook) {
        let mut shown = 0;
        while !self.live.is_stopped() {
            match self.latest() {
                Some((generation, frame)) if generation != shown => {
                    if let Some(set) = self.aovs(generation) {
                        hook(&frame, &set);
                    }
                    shown = generation;
                }
                _ => {
                    self.shown.take(TICK);
                }
            }
        }
    }
}
