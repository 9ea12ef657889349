//! `--display-server HOST:PORT`: the image and its AOVs shown in a running tev, as pbrt-v4 and
//! Mitsuba do, through `lumen-tev` (which knows nothing of frames or AOVs: this glue does).
//!
//! One tev image per scene, named `lumen: FILE`; the beauty image is its `R`, `G`, `B`
//! channels and each AOV `NAME.R`, `NAME.G`, `NAME.B` (tev lists channel groups by the part
//! before the last dot). A re-render of the same size and layers only updates the pixels.

use lumen_render::aov::AovSet;
use lumen_render::{Frame, LayerName};
use lumen_tev::{Client, Rect, TevError};

/// The channel names of a layer: `R`, `G`, `B` for the beauty image, `NAME.R`, ... otherwise.
pub fn channels(layer: &str) -> [String; 3] {
    if layer == "beauty" {
        ["R", "G", "B"].map(String::from)
    } else {
        ["R", "G", "B"].map(|c| format!("{layer}.{c}"))
    }
}

/// A connection to tev that shows one image and updates it on every render.
pub struct Display {
    addr: String,
    client: Option<Client>,
    // Size and channels of the image tev has, to know when to create it anew.
    shown: Option<(String, u32, u32, Vec<String>)>,
}

impl Display {
    /// Connects to tev at `addr` now, so that a wrong address fails before a long render.
    pub fn connect(addr: &str) -> Result<Display, TevError> {
        Ok(Display {
            addr: addr.to_string(),
            client: Some(Client::connect(addr)?),
            shown: None,
        })
    }

    /// Shows `layers` (name and frame, all of one size) as image `name`. If tev went away
    /// since the last image, one new connection is tried.
    pub fn show(&mut self, name: &str, layers: &[(&str, &Frame)]) -> Result<(), TevError> {
        match self.try_show(name, layers) {
            Ok(()) => Ok(()),
            Err(TevError::Io { .. }) => {
                self.client = Some(Client::connect(&self.addr)?);
                self.shown = None;
                self.try_show(name, layers)
            }
            Err(e) => Err(e),
        }
    }

    fn try_show(&mut self, name: &str, layers: &[(&str, &Frame)]) -> Result<(), TevError> {
        let Some(&(_, first)) = layers.first() else {
            return Ok(());
        };
        let (w, h) = (first.width, first.height);
        let all: Vec<String> = layers.iter().flat_map(|(l, _)| channels(l)).collect();
        let client = match &mut self.client {
            Some(c) => c,
            None => self.client.insert(Client::connect(&self.addr)?),
        };
        let key = (name.to_string(), w, h, all.clone());
        if self.shown.as_ref() != Some(&key) {
            let names: Vec<&str> = all.iter().map(String::as_str).collect();
            client.create_image(name, w, h, &names, true)?;
            self.shown = Some(key);
        }
        for (layer, frame) in layers {
            let ch = channels(layer);
            let ch: Vec<&str> = ch.iter().map(String::as_str).collect();
            let rect = Rect::whole(frame.width, frame.height);
            if let Err(e) = client.update_image(name, &ch, rect, &frame.to_rgb32f(), false) {
                self.client = None;
                return Err(e);
            }
        }
        Ok(())
    }
}

/// The tev image name for a scene path: `lumen: showcase.ron`.
pub fn image_name(scene: &std::path::Path) -> String {
    let file = scene
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_else(|| scene.display().to_string());
    format!("lumen: {file}")
}

/// Every layer of `set` by the page's names: each AOV's values, then each light's terms as
/// `TERM.LN`; what `serve --display-server` sends beside the beauty image.
pub fn all_layers(set: &AovSet) -> Vec<(String, Frame)> {
    LayerName::all(set.light_count)
        .into_iter()
        .filter_map(|name| Some((name.to_string(), set.layer(name)?)))
        .collect()
}
