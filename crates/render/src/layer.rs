//! The names of a render's layers: the beauty image, each AOV, and each light's share of the
//! per-light terms (`diffuse.L0`), written and read back in one place: the AOV files of
//! `lumen render --aov`, the channels sent to tev, `lumen serve`'s `/api/layer` and the Python
//! package's `render_aovs` all use them.

use std::fmt;
use std::str::FromStr;

use crate::aov::{Aov, AovSet};
use crate::frame::Frame;

/// One layer of a render.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LayerName {
    /// The image itself: `beauty`.
    Beauty,
    /// A term image: `diffuse`, `normal`, ...
    Aov(Aov),
    /// One light's share of a per-light term: `diffuse.L0`.
    Light {
        /// The term (diffuse, specular or transmission).
        aov: Aov,
        /// The light's index in file order.
        light: usize,
    },
}

/// A layer name that lumen does not know.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("no layer {0:?}")]
pub struct UnknownLayer(pub String);

impl fmt::Display for LayerName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LayerName::Beauty => f.write_str("beauty"),
            LayerName::Aov(aov) => f.write_str(aov.name()),
            LayerName::Light { aov, light } => write!(f, "{}.L{light}", aov.name()),
        }
    }
}

impl FromStr for LayerName {
    type Err = UnknownLayer;
    fn from_str(s: &str) -> Result<LayerName, UnknownLayer> {
        let unknown = || UnknownLayer(s.to_string());
        if s == "beauty" {
            return Ok(LayerName::Beauty);
        }
        if let Some((term, light)) = s.split_once(".L") {
            let aov: Aov = term.parse().map_err(|_| unknown())?;
            let light = light.parse().map_err(|_| unknown())?;
            return match aov.is_light_term() {
                true => Ok(LayerName::Light { aov, light }),
                false => Err(unknown()),
            };
        }
        s.parse().map(LayerName::Aov).map_err(|_| unknown())
    }
}

impl LayerName {
    /// Every layer of a render of `lights` lights, in the order the page lists them: the
    /// beauty image, each AOV, then per light its diffuse, specular and transmission.
    pub fn all(lights: usize) -> Vec<LayerName> {
        let mut names = vec![LayerName::Beauty];
        names.extend(Aov::ALL.map(LayerName::Aov));
        names.extend((0..lights).flat_map(Self::of_light));
        names
    }

    /// The layers asked for as `aovs` (with `per_light`, each per-light term followed by its
    /// share of each of `lights` lights), in the order of the files `--aov` writes.
    pub fn requested(aovs: &[Aov], per_light: bool, lights: usize) -> Vec<LayerName> {
        let mut names = Vec::new();
        for &aov in aovs {
            names.push(LayerName::Aov(aov));
            if per_light && aov.is_light_term() {
                names.extend((0..lights).map(|light| LayerName::Light { aov, light }));
            }
        }
        names
    }

    /// The per-light layers of light `light`: its diffuse, specular and transmission.
    fn of_light(light: usize) -> impl Iterator<Item = LayerName> {
        Aov::ALL
            .into_iter()
            .filter(|a| a.is_light_term())
            .map(move |aov| LayerName::Light { aov, light })
    }
}

impl AovSet {
    /// The values of layer `name` (as the EXR files have them), if the set has it: not the
    /// beauty image (which has its own samples), nor per-light layers of a set rendered
    /// without them or of a light it does not have.
    pub fn layer(&self, name: LayerName) -> Option<Frame> {
        match name {
            LayerName::Beauty => None,
            LayerName::Aov(aov) => Some(self.values(aov)),
            LayerName::Light { aov, light } => self.light_values(aov, light),
        }
    }

    /// A picture of layer `name` to look at (as the PNG files have it): see
    /// [`AovSet::preview`]; per-light layers are their values.
    pub fn layer_preview(&self, name: LayerName) -> Option<Frame> {
        match name {
            LayerName::Aov(aov) => Some(self.preview(aov)),
            other => self.layer(other),
        }
    }

    /// Layer `name` as the debugger shows it (the page and the notebook): its values, but
    /// for the clip layer, which is its marking (red: clipped, magenta: not finite).
    pub fn shown_layer(&self, name: LayerName) -> Option<Frame> {
        match name {
            LayerName::Aov(Aov::Clip) => Some(self.preview(Aov::Clip)),
            other => self.layer(other),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_odd_ones_are_refused() {
        for name in LayerName::all(2) {
            assert_eq!(name.to_string().parse::<LayerName>(), Ok(name));
        }
        assert_eq!(
            "specular.L12".parse::<LayerName>(),
            Ok(LayerName::Light {
                aov: Aov::Specular,
                light: 12
            })
        );
        for bad in [
            "normal.L0",
            "diffuse.Lx",
            "diffuse.L",
            "glow",
            "Beauty",
            "L0",
        ] {
            assert_eq!(
                bad.parse::<LayerName>(),
                Err(UnknownLayer(bad.to_string())),
                "{bad}"
            );
        }
    }

    #[test]
    fn the_lists_follow_the_page_and_the_files() {
        let all: Vec<String> = LayerName::all(1).iter().map(|n| n.to_string()).collect();
        assert_eq!(all.len(), 1 + 10 + 3);
        assert_eq!(all[0], "beauty");
        assert_eq!(all[1], "emission");
        assert_eq!(all[10], "clip");
        assert_eq!(all[11..], ["diffuse.L0", "specular.L0", "transmission.L0"]);
        let asked = LayerName::requested(&[Aov::Normal, Aov::Specular], true, 2);
        let asked: Vec<String> = asked.iter().map(|n| n.to_string()).collect();
        assert_eq!(asked, ["normal", "specular", "specular.L0", "specular.L1"]);
        assert_eq!(LayerName::requested(&[Aov::Specular], false, 2).len(), 1);
    }
}
