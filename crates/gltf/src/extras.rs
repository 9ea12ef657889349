//! lumen's own `extras`: the exact lumen values the writer keeps beside what glTF can say
//! (`{"lumen": {"material": {...}}}` on a material, `"light"` and `"camera"` on nodes,
//! `"ambient"` and `"background"` on the scene). They are read back only from files whose
//! `asset.generator` is lumen's, so every other producer's file follows the glTF mapping.

use serde::de::DeserializeOwned;

/// The `asset.generator` lumen writes; files starting with it have lumen's extras.
pub(crate) const GENERATOR: &str = "lumen";

/// The value under `lumen.key` in `extras`, if it is there and reads as a `T`.
pub(crate) fn get<T: DeserializeOwned>(extras: &gltf::json::Extras, key: &str) -> Option<T> {
    let raw = extras.as_ref()?;
    let value: serde_json::Value = serde_json::from_str(raw.get()).ok()?;
    let inner = value.get("lumen")?.get(key)?;
    serde_json::from_value(inner.clone()).ok()
}

/// True when `doc` was written by lumen.
pub(crate) fn is_lumen(doc: &gltf::Document) -> bool {
    doc.as_json()
        .asset
        .generator
        .as_deref()
        .is_some_and(|g| g == GENERATOR || g.starts_with("lumen "))
}
