//! What a live view shows of the scene besides the image, as serde types: the checked scene
//! with its lights projected to the screen ([`SceneSummary`], with the latest update in
//! [`Summary`]: serve's `/api/state`), and the edited values of the file's materials, lights
//! and camera ([`MaterialValues`], [`LightValues`], [`CameraValues`]: Python's dicts).

use glam::DVec3;
use lumen_geometry::double::PinholeCamera;
use lumen_render::{LayerName, RebuildCounts};
use lumen_scene::format::{self, Triple};
use lumen_scene::Shape;
use lumen_shading::double::{Light, Material};
use serde::Serialize;

use crate::{Session, Timing};

/// The state of a live view: the latest update, its error, and the scene.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Summary {
    /// Full images rendered so far.
    pub generation: u64,
    /// Rebuild counts since the start.
    pub rebuilds: Rebuilds,
    /// The steps of the latest update.
    pub timings: Vec<Step>,
    /// The latest load's, edit's or render's error.
    pub error: Option<String>,
    /// The scene as the user named it.
    pub scene: String,
    /// Size, camera, lights, objects, materials, layers and whether there are edits.
    #[serde(flatten)]
    pub info: SceneSummary,
}

/// Rebuilds of each kind of render data since the start.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Rebuilds {
    /// Of the intersection data (BVH).
    pub geometry: u32,
    /// Of the material table.
    pub materials: u32,
    /// Of the light list.
    pub lights: u32,
    /// Of the camera.
    pub camera: u32,
}

impl From<RebuildCounts> for Rebuilds {
    fn from(r: RebuildCounts) -> Rebuilds {
        Rebuilds {
            geometry: r.geometry,
            materials: r.materials,
            lights: r.lights,
            camera: r.camera,
        }
    }
}

/// One timed step of an update.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Step {
    /// `load`, `sync`, `geometry`, `materials`, `lights`, `camera` or `render`.
    pub step: &'static str,
    /// Milliseconds.
    pub ms: f64,
}

/// The steps of an update as [`Step`]s.
pub fn steps(timings: &[Timing]) -> Vec<Step> {
    timings
        .iter()
        .map(|&(step, ms)| Step { step, ms })
        .collect()
}

/// The scene-dependent part of the state, from the checked scene (edits applied).
#[derive(Clone, Debug, Default, Serialize)]
pub struct SceneSummary {
    /// Image width in pixels (with the size overrides).
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// The camera.
    pub camera: CameraView,
    /// The lights in file order.
    pub lights: Vec<LightSummary>,
    /// The objects in file order (the order of the glTF writer's object nodes).
    pub objects: Vec<ObjectSummary>,
    /// The materials in file order.
    pub materials: Vec<MaterialSummary>,
    /// The layers there are: beauty, every AOV, and per light its terms.
    pub layers: Vec<String>,
    /// Whether any in-memory edit is applied.
    pub edited: bool,
}

/// Where the camera is and where it looks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct CameraView {
    /// The eye.
    pub eye: [f64; 3],
    /// The point looked at.
    pub look_at: [f64; 3],
    /// Which way is up.
    pub up: [f64; 3],
    /// Vertical field of view in degrees.
    pub fov_y: f64,
}

/// A checked light, with what the page's gizmos need.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LightSummary {
    /// Its index in file order.
    pub index: usize,
    /// Its name, if it has one.
    pub name: Option<String>,
    /// `directional`, `point` or `spot`.
    pub kind: &'static str,
    /// Muted by an edit.
    pub muted: bool,
    /// The one light an edit soloed.
    pub solo: bool,
    /// Where it is (not for directional lights).
    pub position: Option<[f64; 3]>,
    /// The unit direction it shines (not for point lights).
    pub direction: Option<[f64; 3]>,
    /// Its position in image pixels, if it is in front of the camera.
    pub screen: Option<[f64; 2]>,
    /// Its intensity (black when muted).
    pub color: [f64; 3],
    /// The falloff `(ca, la, ga)` of point and spot lights.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub attenuation: Option<[f64; 3]>,
    /// A spot's cutoff angle in degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cutoff: Option<f64>,
    /// A spot's drop-off.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub drop_off: Option<f64>,
}

/// An object, for the 3D view's hover read-out.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ObjectSummary {
    /// Its index in file order.
    pub index: usize,
    /// Its name, if it has one.
    pub name: Option<String>,
    /// `sphere`, `plane`, `triangle` or `mesh`.
    pub kind: &'static str,
    /// Its material's name.
    pub material: String,
}

/// A material and its name.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MaterialSummary {
    /// The name.
    pub name: String,
    /// Every field.
    #[serde(flatten)]
    pub values: MaterialValues,
}

/// Every field of a material, defaults included.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct MaterialValues {
    /// Light given off by the surface itself.
    pub emission: [f64; 3],
    /// Response to ambient light.
    pub ambient: [f64; 3],
    /// Diffuse response.
    pub diffuse: [f64; 3],
    /// Specular response.
    pub specular: [f64; 3],
    /// Shininess.
    pub k_spec: f64,
    /// Transmission coefficient.
    pub k_trans: f64,
}

impl From<&Material> for MaterialValues {
    fn from(m: &Material) -> MaterialValues {
        MaterialValues {
            emission: m.emission.to_array(),
            ambient: m.ambient.to_array(),
            diffuse: m.diffuse.to_array(),
            specular: m.specular.to_array(),
            k_spec: m.k_spec,
            k_trans: m.k_trans,
        }
    }
}

impl From<&format::Material> for MaterialValues {
    fn from(m: &format::Material) -> MaterialValues {
        MaterialValues {
            emission: arr(m.emission),
            ambient: arr(m.ambient),
            diffuse: arr(m.diffuse),
            specular: arr(m.specular),
            k_spec: m.k_spec,
            k_trans: m.k_trans,
        }
    }
}

impl SceneSummary {
    /// The summary of the scene `session` holds now.
    pub fn of(session: &Session) -> SceneSummary {
        let desc = session.desc();
        let c = desc.camera;
        let camera = PinholeCamera::new(c.eye, c.look_at, c.up, c.fov_y, c.width, c.height).ok();
        let screen = |p: DVec3| {
            camera
                .as_ref()
                .and_then(|cam| cam.project(p))
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .map(|(x, y)| [x, y])
        };
        let edits = session.edits();
        let lights = desc.lights.iter().enumerate().map(|(i, l)| {
            let (position, direction) = match l.light {
                Light::Directional(d) => (None, Some(d.direction)),
                Light::Point(p) => (Some(p.position), None),
                Light::Spot(s) => (Some(s.position), Some(s.direction)),
            };
            let attenuation = match l.light {
                Light::Directional(_) => None,
                Light::Point(p) => Some(p.attenuation),
                Light::Spot(s) => Some(s.attenuation),
            };
            let spot = match l.light {
                Light::Spot(s) => Some(s),
                _ => None,
            };
            LightSummary {
                index: i,
                name: l.name.clone(),
                kind: light_kind(&l.light),
                muted: edits.muted(i),
                solo: edits.solo() == Some(i),
                position: position.map(|p| p.to_array()),
                direction: direction.map(|d| d.to_array()),
                screen: position.and_then(screen),
                color: l.light.color().to_array(),
                attenuation: attenuation.map(|a| [a.constant, a.linear, a.quadratic]),
                cutoff: spot.map(|s| s.cutoff_degrees()),
                drop_off: spot.map(|s| s.drop_off()),
            }
        });
        let objects = desc.objects.iter().enumerate().map(|(i, o)| ObjectSummary {
            index: i,
            name: o.name.clone(),
            kind: shape_kind(&o.shape),
            material: o.material.name.clone(),
        });
        let materials = desc.materials.iter().map(|(name, m)| MaterialSummary {
            name: name.clone(),
            values: m.into(),
        });
        SceneSummary {
            width: c.width,
            height: c.height,
            camera: CameraView {
                eye: c.eye.to_array(),
                look_at: c.look_at.to_array(),
                up: c.up.to_array(),
                fov_y: c.fov_y,
            },
            lights: lights.collect(),
            objects: objects.collect(),
            materials: materials.collect(),
            layers: layer_names(desc.lights.len()),
            edited: !edits.is_empty(),
        }
    }
}

/// The names of the layers of a scene with `lights` lights: the beauty image, every AOV,
/// and per light its terms.
pub fn layer_names(lights: usize) -> Vec<String> {
    let names = LayerName::all(lights);
    names.iter().map(ToString::to_string).collect()
}

fn shape_kind(shape: &Shape) -> &'static str {
    match shape {
        Shape::Sphere(_) => "sphere",
        Shape::Plane(_) => "plane",
        Shape::Triangle(_) => "triangle",
        Shape::Mesh(_) => "mesh",
    }
}

/// The kind of a checked light as the API names it.
pub fn light_kind(light: &Light) -> &'static str {
    match light {
        Light::Directional(_) => "directional",
        Light::Point(_) => "point",
        Light::Spot(_) => "spot",
    }
}

fn arr(t: Triple) -> [f64; 3] {
    [t.0, t.1, t.2]
}

/// Every field of a light as the file (with the edits) gives it, by its kind.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LightValues {
    /// `Directional`, `Point` or `Spot`, as the file writes it.
    pub kind: &'static str,
    /// Its name, if it has one.
    pub name: Option<String>,
    /// Where it is (point and spot lights).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position: Option<[f64; 3]>,
    /// The direction it shines, as written (directional and spot lights).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub direction: Option<[f64; 3]>,
    /// Its own intensity, muted or not.
    pub color: [f64; 3],
    /// The falloff (point and spot lights).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub attenuation: Option<[f64; 3]>,
    /// The cutoff angle in degrees (spot lights).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cutoff: Option<f64>,
    /// The drop-off (spot lights).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub drop_off: Option<f64>,
    /// Muted by an edit.
    pub muted: bool,
    /// The one light an edit soloed.
    pub soloed: bool,
}

/// Every field of the camera as the file (with the edits) gives it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CameraValues {
    /// Where the camera is and where it looks.
    #[serde(flatten)]
    pub view: CameraView,
    /// The file's image width (the size overrides aside).
    pub width: u32,
    /// The file's image height.
    pub height: u32,
}

/// The edited values of every light, in file order.
pub fn light_values(session: &Session) -> Vec<LightValues> {
    let edited = session.edited_values();
    let edits = session.edits();
    let one = |(i, l): (usize, &format::Light)| {
        let mut v = LightValues {
            kind: l.kind(),
            name: l.name().map(str::to_string),
            position: None,
            direction: None,
            color: [0.0; 3],
            attenuation: None,
            cutoff: None,
            drop_off: None,
            muted: edits.muted(i),
            soloed: edits.solo() == Some(i),
        };
        match *l {
            format::Light::Directional {
                direction, color, ..
            } => (v.direction, v.color) = (Some(arr(direction)), arr(color)),
            format::Light::Point {
                position,
                color,
                attenuation,
                ..
            } => {
                (v.position, v.color) = (Some(arr(position)), arr(color));
                v.attenuation = Some(arr(attenuation));
            }
            format::Light::Spot {
                position,
                direction,
                color,
                attenuation,
                cutoff,
                drop_off,
                ..
            } => {
                (v.position, v.direction) = (Some(arr(position)), Some(arr(direction)));
                (v.color, v.attenuation) = (arr(color), Some(arr(attenuation)));
                (v.cutoff, v.drop_off) = (Some(cutoff), Some(drop_off));
            }
        }
        v
    };
    edited.lights.iter().enumerate().map(one).collect()
}

/// The edited values of material `name`, if the scene has it.
pub fn material_values(session: &Session, name: &str) -> Option<MaterialValues> {
    let edited = session.edited_values();
    let found = edited.materials.0.iter().find(|(n, _)| n == name);
    found.map(|(_, m)| m.into())
}

/// The edited values of the camera.
pub fn camera_values(session: &Session) -> CameraValues {
    let c = session.edited_values().camera;
    CameraValues {
        view: CameraView {
            eye: arr(c.eye),
            look_at: arr(c.look_at),
            up: arr(c.up),
            fov_y: c.fov_y,
        },
        width: c.width,
        height: c.height,
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use lumen_render::RenderOptions;
    use lumen_scene::Loaded;

    use super::*;
    use crate::edit::{Edit, LightRef};

    // A 90 degree camera at z = 5 looking down -z on a 100x50 image: a point at depth d, right
    // by a and up by b lands at x = (1 + a / (2d)) * 50, y = (1 - b / d) * 25.
    const SCENE: &str = r#"Scene(
        camera: (eye: (0.0, 0.0, 5.0), look_at: (0.0, 0.0, 0.0), fov_y: 90.0, width: 100, height: 50),
        materials: { "m": (diffuse: (0.7, 0.5, 0.3), k_spec: 0.25) },
        lights: [
            Point(name: "p", position: (1.0, 0.5, 0.0), color: (1.0, 0.5, 0.25), attenuation: (1.0, 0.5, 0.0)),
            Spot(position: (0.0, 0.0, 10.0), direction: (0.0, 0.0, -3.0), color: (1.0, 1.0, 1.0), cutoff: 30.0),
            Directional(direction: (0.0, -2.0, 0.0), color: (0.5, 0.5, 0.5)),
        ],
        objects: [ Sphere(name: "ball", center: (0.0, 0.0, 0.0), radius: 0.5, material: "m") ],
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
        Session::new(loaded, origin, RenderOptions::default(), (Some(200), None))
    }

    #[test]
    fn lights_are_projected_to_the_screen_and_only_in_front_of_the_camera() {
        let s = SceneSummary::of(&session());
        assert_eq!((s.width, s.height), (200, 50));
        // The 200 px override doubles the aspect: x = (1 + 1 / (4 * 5)) * 100.
        let [x, y] = s.lights[0].screen.unwrap();
        assert!(
            (x - 105.0).abs() < 1e-9 && (y - 22.5).abs() < 1e-9,
            "{x} {y}"
        );
        assert_eq!(s.lights[0].attenuation, Some([1.0, 0.5, 0.0]));
        assert_eq!(s.lights[0].cutoff, None);
        // Behind the eye: no screen position; the direction is unit length once checked.
        assert_eq!(s.lights[1].screen, None);
        assert_eq!(s.lights[1].direction, Some([0.0, 0.0, -1.0]));
        assert!((s.lights[1].cutoff.unwrap() - 30.0).abs() < 1e-9);
        assert_eq!((s.lights[2].position, s.lights[2].screen), (None, None));
        assert_eq!(s.lights[2].kind, "directional");
        assert_eq!(s.layers.len(), LayerName::all(3).len());
        assert_eq!(s.objects[0].material, "m");
        assert_eq!(s.materials[0].values.diffuse, [0.7, 0.5, 0.3]);
    }

    #[test]
    fn a_muted_light_is_dark_in_the_summary_and_keeps_its_values() {
        let mut session = session();
        let mute = Edit::Mute {
            light: LightRef::Index(0),
            muted: true,
        };
        session.try_edit(&mute).unwrap();
        let s = SceneSummary::of(&session);
        assert!(s.edited && s.lights[0].muted);
        assert_eq!(s.lights[0].color, [0.0; 3]);
        let values = light_values(&session);
        assert_eq!(values[0].color, [1.0, 0.5, 0.25]);
        assert!(values[0].muted && !values[0].soloed);
        // As written: the file's direction, not the unit one.
        assert_eq!(values[2].direction, Some([0.0, -2.0, 0.0]));
        assert_eq!((values[2].kind, values[2].position), ("Directional", None));
        let camera = camera_values(&session);
        assert_eq!((camera.width, camera.height), (100, 50));
        assert_eq!(material_values(&session, "m").unwrap().k_spec, 0.25);
        assert_eq!(material_values(&session, "n"), None);
    }
}
