//! What the server shows: the last full image and the state JSON of `/api/state`.

use std::sync::Arc;

use glam::DVec3;
use lumen_geometry::double::PinholeCamera;
use lumen_render::{Frame, RebuildCounts};
use lumen_shading::double::Light;
use serde_json::{json, Value};

use lumen_scene::Shape;
use lumen_session::{Session, Timing};

/// The published state: the latest full image and everything `/api/state` says.
#[derive(Clone, Debug, Default)]
pub struct Published {
    /// Full images rendered so far.
    pub generation: u64,
    /// The latest full image.
    pub frame: Option<Arc<Frame>>,
    /// Rebuild counts since the start.
    pub rebuilds: RebuildCounts,
    /// The steps of the latest update.
    pub timings: Vec<Timing>,
    /// The latest load's or edit's error.
    pub error: Option<String>,
    /// The scene as the command line named it.
    pub scene: String,
    /// Lights, materials, size, layers and whether there are edits.
    pub info: Value,
}

fn arr(v: DVec3) -> Value {
    json!([v.x, v.y, v.z])
}

/// The scene-dependent part of the state: size, lights, materials, layers, edits.
pub fn scene_info(session: &Session) -> Value {
    let desc = session.desc();
    let c = desc.camera;
    let camera = PinholeCamera::new(c.eye, c.look_at, c.up, c.fov_y, c.width, c.height).ok();
    let screen = |p: DVec3| {
        camera
            .as_ref()
            .and_then(|cam| cam.project(p))
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .map(|(x, y)| json!([x, y]))
    };
    let lights: Vec<Value> = desc
        .lights
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let (position, direction) = match l.light {
                Light::Directional(d) => (None, Some(d.direction)),
                Light::Point(p) => (Some(p.position), None),
                Light::Spot(s) => (Some(s.position), Some(s.direction)),
            };
            let mut light = json!({
                "index": i,
                "name": l.name,
                "kind": l.light.kind_name(),
                "muted": session.edits().muted(i),
                "solo": session.edits().solo() == Some(i),
                "position": position.map(arr),
                "direction": direction.map(arr),
                "screen": position.and_then(screen),
                "color": arr(l.light.color()),
            });
            // What the 3D view's gizmos need besides: the falloff and the spot's cone.
            if let Light::Point(lumen_shading::double::PointLight { attenuation: a, .. })
            | Light::Spot(lumen_shading::double::SpotLight { attenuation: a, .. }) = l.light
            {
                light["attenuation"] = json!([a.constant, a.linear, a.quadratic]);
            }
            if let Light::Spot(s) = l.light {
                light["cutoff"] = json!(s.cutoff_degrees());
                light["drop_off"] = json!(s.drop_off());
            }
            light
        })
        .collect();
    // Objects in scene order (the order of /api/scene.glb's object nodes): for the 3D view's
    // hover read-out.
    let objects: Vec<Value> = desc
        .objects
        .iter()
        .enumerate()
        .map(|(i, o)| {
            json!({
                "index": i,
                "name": o.name,
                "kind": shape_kind(&o.shape),
                "material": o.material.name,
            })
        })
        .collect();
    let materials: Vec<Value> = desc
        .materials
        .iter()
        .map(|(name, m)| {
            json!({
                "name": name,
                "emission": arr(m.emission),
                "ambient": arr(m.ambient),
                "diffuse": arr(m.diffuse),
                "specular": arr(m.specular),
                "k_spec": m.k_spec,
                "k_trans": m.k_trans,
            })
        })
        .collect();
    json!({
        "width": c.width,
        "height": c.height,
        "camera": {
            "eye": arr(c.eye),
            "look_at": arr(c.look_at),
            "up": arr(c.up),
            "fov_y": c.fov_y,
        },
        "lights": lights,
        "objects": objects,
        "materials": materials,
        "layers": layer_names(desc.lights.len()),
        "edited": !session.edits().is_empty(),
    })
}

fn shape_kind(shape: &Shape) -> &'static str {
    match shape {
        Shape::Sphere(_) => "sphere",
        Shape::Plane(_) => "plane",
        Shape::Triangle(_) => "triangle",
        Shape::Mesh(_) => "mesh",
    }
}

/// The layers `/api/layer` serves: the beauty image, every AOV, and per light its terms.
pub fn layer_names(lights: usize) -> Vec<String> {
    let names = lumen_render::LayerName::all(lights);
    names.iter().map(ToString::to_string).collect()
}

impl Published {
    /// The state JSON.
    pub fn to_json(&self) -> Value {
        let timings: Vec<Value> = self
            .timings
            .iter()
            .map(|(step, ms)| json!({"step": step, "ms": ms}))
            .collect();
        let mut v = json!({
            "generation": self.generation,
            "rebuilds": {
                "geometry": self.rebuilds.geometry,
                "materials": self.rebuilds.materials,
                "lights": self.rebuilds.lights,
                "camera": self.rebuilds.camera,
            },
            "timings": timings,
            "error": self.error,
            "scene": self.scene,
        });
        if let (Some(out), Some(info)) = (v.as_object_mut(), self.info.as_object()) {
            for (k, x) in info {
                out.insert(k.clone(), x.clone());
            }
        }
        v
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
