//! What the server shows: the last full image and the state JSON of `/api/state`.

use std::sync::Arc;

use lumen_render::Frame;
use lumen_session::summary::{SceneSummary, Summary};
use lumen_session::Session;
use serde_json::Value;

/// The published state: the latest full image and everything `/api/state` says.
#[derive(Clone, Debug, Default)]
pub struct Published {
    /// The latest full image.
    pub frame: Option<Arc<Frame>>,
    /// Its generation, the update's rebuilds, timings and error, and the scene.
    pub summary: Summary,
}

/// The scene-dependent part of the state as JSON: size, lights, materials, layers, edits.
pub fn scene_info(session: &Session) -> Value {
    // Through `Value`, whose maps sort their keys, as the API has always written them.
    serde_json::to_value(SceneSummary::of(session)).unwrap_or(Value::Null)
}

impl Published {
    /// The state JSON.
    pub fn to_json(&self) -> Value {
        serde_json::to_value(&self.summary).unwrap_or(Value::Null)
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use lumen_render::RenderOptions;
    use lumen_scene::Loaded;
    use lumen_session::Session;

    use super::scene_info;

    const SCENE: &str = r#"Scene(
        camera: (eye: (0.0, 1.0, 5.0), look_at: (0.0, 0.5, 0.0), up: (0.0, 1.0, 0.0), fov_y: 40.0, width: 96, height: 64),
        materials: { "m": (diffuse: (0.7, 0.5, 0.3)) },
        lights: [
            Spot(name: "s", position: (0.0, 4.0, 0.0), direction: (0.0, -2.0, 0.0), color: (1.0, 0.5, 0.25),
                 attenuation: (1.0, 0.5, 0.25), cutoff: 30.0, drop_off: 0.25),
            Directional(direction: (0.0, -1.0, 0.0), color: (1.0, 1.0, 1.0)),
        ],
        objects: [
            Sphere(name: "ball", center: (0.0, 0.5, 0.0), radius: 0.5, material: "m"),
            Plane(point: (0.0, 0.0, 0.0), normal: (0.0, 1.0, 0.0), material: "m"),
        ],
    )"#;

    fn session() -> Session {
        let origin = Path::new("scene.ron");
        let loaded = Loaded {
            scene: lumen_scene::format::from_str(SCENE).unwrap(),
            desc: lumen_scene::parse(SCENE, origin).unwrap(),
            files: vec![origin.to_path_buf()],
            meshes: Default::default(),
            warnings: Vec::new(),
        };
        Session::new(loaded, origin, RenderOptions::default(), (None, None))
    }

    #[test]
    fn the_state_gives_the_camera_objects_and_what_the_gizmos_need() {
        let info = scene_info(&session());
        let camera = &info["camera"];
        assert_eq!(camera["eye"], serde_json::json!([0.0, 1.0, 5.0]));
        assert_eq!(camera["look_at"], serde_json::json!([0.0, 0.5, 0.0]));
        assert_eq!(camera["up"], serde_json::json!([0.0, 1.0, 0.0]));
        assert_eq!(camera["fov_y"], 40.0);
        let spot = &info["lights"][0];
        assert_eq!(spot["color"], serde_json::json!([1.0, 0.5, 0.25]));
        assert_eq!(spot["attenuation"], serde_json::json!([1.0, 0.5, 0.25]));
        assert!((spot["cutoff"].as_f64().unwrap() - 30.0).abs() < 1e-9);
        assert!((spot["drop_off"].as_f64().unwrap() - 0.25).abs() < 1e-12);
        // Directions are unit length once checked.
        assert_eq!(spot["direction"], serde_json::json!([0.0, -1.0, 0.0]));
        let sun = &info["lights"][1];
        assert!(sun.get("attenuation").is_none() && sun.get("cutoff").is_none());
        let objects = info["objects"].as_array().unwrap();
        assert_eq!(objects.len(), 2);
        assert_eq!(objects[0]["name"], "ball");
        assert_eq!(objects[0]["kind"], "sphere");
        assert_eq!(objects[0]["material"], "m");
        assert_eq!(objects[1]["name"], serde_json::Value::Null);
        assert_eq!(objects[1]["kind"], "plane");
    }
}
