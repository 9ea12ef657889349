//! The writer: a checked lumen scene as glTF 2.0 with `KHR_lights_punctual`, every object a
//! named node in scene order, then the lights, then the camera; lumen's exact values in
//! `extras.lumen` (see the crate's `extras` module) where glTF cannot say them.

use std::collections::HashMap;
use std::sync::Arc;

use glam::{DAffine3, DVec3};
use lumen_scene::format;
use lumen_scene::{SceneDesc, Shape};
use lumen_shading::double::{Light, Material};
use serde_json::{json, Map, Value};

use crate::container::{encode_base64, CHUNK_BIN, CHUNK_JSON, GLB_MAGIC};
use crate::extras::GENERATOR;
use crate::materials::roughness_of;

mod buffer;
mod shapes;

use buffer::Buffer;
use shapes::Tessellated;

/// Slices around the axis and stacks from pole to pole of a written sphere.
pub const SPHERE_SEGMENTS: (u32, u32) = (64, 32);

/// A written plane is a square of half side `PLANE_EXTENT · max(1, |eye − look_at|)`,
/// centred on the point of the plane nearest the camera's eye.
pub const PLANE_EXTENT: f64 = 100.0;

/// Which file to write.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WriteFormat {
    /// Binary glTF, one `.glb` file.
    Glb,
    /// A `.gltf` JSON file holding its buffer as a `data:` URI (one file, nothing beside it).
    Gltf,
}

impl WriteFormat {
    /// The format a file name asks for: `.glb` or `.gltf` (any case).
    pub fn from_path(path: &std::path::Path) -> Option<WriteFormat> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "glb" => Some(WriteFormat::Glb),
            "gltf" => Some(WriteFormat::Gltf),
            _ => None,
        }
    }
}

/// Why a scene could not be written.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// The buffer would pass glTF's 4 GiB limit of a GLB chunk.
    #[error("the scene's geometry needs {0} bytes, more than a GLB file holds")]
    TooLarge(usize),
    /// The JSON could not be written.
    #[error("cannot write the glTF JSON: {0}")]
    Json(#[from] serde_json::Error),
}

/// Writes `scene` as glTF bytes in `format`.
pub fn write(scene: &SceneDesc, format: WriteFormat) -> Result<Vec<u8>, WriteError> {
    let mut w = Writer::default();
    let scale = (scene.camera.eye - scene.camera.look_at).length().max(1.0);
    for (name, m) in &scene.materials {
        w.materials.push(material(name, m));
        w.material_index.insert(name.clone(), w.materials.len() - 1);
    }
    let mut roots = Vec::new();
    for (index, o) in scene.objects.iter().enumerate() {
        let name = o.name.clone().unwrap_or_else(|| format!("object {index}"));
        roots.push(w.object(o, name, scene.camera.eye, scale));
    }
    for (index, l) in scene.lights.iter().enumerate() {
        roots.push(w.light(&l.light, l.name.as_deref(), index));
    }
    roots.push(w.camera(&scene.camera));
    let extras = json!({ "lumen": {
        "ambient": scene.ambient.to_array(), "background": scene.background.to_array(),
    }});
    let mut root = json!({
        "asset": { "version": "2.0", "generator": format!("{GENERATOR} {}", env!("CARGO_PKG_VERSION")) },
        "scene": 0,
        "scenes": [{ "name": "lumen scene", "nodes": roots, "extras": extras }],
        "nodes": w.nodes,
        "cameras": w.cameras,
    });
    let mut used = Vec::new();
    if !w.lights.is_empty() {
        root["extensions"] = json!({ "KHR_lights_punctual": { "lights": w.lights } });
        used.push("KHR_lights_punctual");
    }
    for ext in [
        "KHR_materials_specular",
        "KHR_materials_transmission",
        "KHR_materials_emissive_strength",
    ] {
        if w.materials
            .iter()
            .any(|m| m["extensions"].get(ext).is_some())
        {
            used.push(ext);
        }
    }
    if !used.is_empty() {
        root["extensionsUsed"] = json!(used);
    }
    let set = |root: &mut Value, key: &str, v: Vec<Value>| {
        if !v.is_empty() {
            root[key] = Value::Array(v);
        }
    };
    set(&mut root, "materials", w.materials);
    set(&mut root, "meshes", w.meshes);
    let bytes = std::mem::take(&mut w.buffer.bytes);
    if bytes.len() > u32::MAX as usize - 64 {
        return Err(WriteError::TooLarge(bytes.len()));
    }
    set(&mut root, "accessors", w.buffer.accessors);
    set(&mut root, "bufferViews", w.buffer.views);
    match format {
        WriteFormat::Gltf => {
            if !bytes.is_empty() {
                let uri = format!(
                    "data:application/octet-stream;base64,{}",
                    encode_base64(&bytes)
                );
                root["buffers"] = json!([{ "byteLength": bytes.len(), "uri": uri }]);
            }
            let mut text = serde_json::to_vec_pretty(&root)?;
            text.push(b'\n');
            Ok(text)
        }
        WriteFormat::Glb => {
            if !bytes.is_empty() {
                root["buffers"] = json!([{ "byteLength": bytes.len() }]);
            }
            Ok(glb(serde_json::to_vec(&root)?, bytes))
        }
    }
}

/// The GLB container: header, JSON chunk padded with spaces, BIN chunk padded with zeros.
fn glb(mut json: Vec<u8>, mut bin: Vec<u8>) -> Vec<u8> {
    json.resize(json.len().div_ceil(4) * 4, b' ');
    bin.resize(bin.len().div_ceil(4) * 4, 0);
    let bin_chunk = if bin.is_empty() { 0 } else { 8 + bin.len() };
    let total = 12 + 8 + json.len() + bin_chunk;
    let mut out = Vec::with_capacity(total);
    out.extend(GLB_MAGIC);
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((json.len() as u32).to_le_bytes());
    out.extend(CHUNK_JSON.to_le_bytes());
    out.extend(json);
    if !bin.is_empty() {
        out.extend((bin.len() as u32).to_le_bytes());
        out.extend(CHUNK_BIN.to_le_bytes());
        out.extend(bin);
    }
    out
}

#[derive(Default)]
struct Writer {
    buffer: Buffer,
    nodes: Vec<Value>,
    meshes: Vec<Value>,
    materials: Vec<Value>,
    material_index: HashMap<String, usize>,
    cameras: Vec<Value>,
    lights: Vec<Value>,
    /// The accessors of each shared lumen mesh (by address), written once.
    shared: HashMap<*const lumen_geometry::TriangleMesh, Value>,
}

impl Writer {
    /// A node for object `o`, with a mesh of its own (or a shared one); its index.
    fn object(
        &mut self,
        o: &lumen_scene::ObjectDesc,
        name: String,
        eye: DVec3,
        scale: f64,
    ) -> usize {
        let extra = o.transform.map_or(DAffine3::IDENTITY, |a| a.0);
        let (attributes, world) = match &o.shape {
            // A mesh keeps its own coordinates under its node's transform (shared between
            // the objects placing it), unless that transform is a shear glTF cannot say.
            Shape::Mesh(mesh) => {
                let world = extra * o.placement.unwrap_or_default().to_affine();
                match shapes::trs(&world) {
                    Some(_) => (self.shared_attributes(mesh), world),
                    None => (
                        self.attributes(shapes::bake(tessellated(mesh), &world)),
                        DAffine3::IDENTITY,
                    ),
                }
            }
            shape => {
                let local = shape_mesh(shape, eye, PLANE_EXTENT * scale);
                match shapes::trs(&extra) {
                    Some(_) => (self.attributes(local), extra),
                    None => (
                        self.attributes(shapes::bake(local, &extra)),
                        DAffine3::IDENTITY,
                    ),
                }
            }
        };
        let material = self.material_index.get(&o.material.name).copied();
        let mut primitive = attributes;
        if let Some(m) = material {
            primitive["material"] = json!(m);
        }
        self.meshes
            .push(json!({ "name": name, "primitives": [primitive] }));
        let mut node = json!({ "name": name, "mesh": self.meshes.len() - 1 });
        place(&mut node, &world);
        self.nodes.push(node);
        self.nodes.len() - 1
    }

    fn shared_attributes(&mut self, mesh: &Arc<lumen_geometry::TriangleMesh>) -> Value {
        let key = Arc::as_ptr(mesh);
        if let Some(done) = self.shared.get(&key) {
            return done.clone();
        }
        let attributes = self.attributes(tessellated(mesh));
        self.shared.insert(key, attributes.clone());
        attributes
    }

    /// A primitive's `attributes` and `indices` for `mesh` (written to the buffer).
    fn attributes(&mut self, mesh: Tessellated) -> Value {
        let position = self.buffer.vec3(&mesh.positions, true);
        let mut attributes = json!({ "POSITION": position });
        let unit = |n: &[f32; 3]| {
            let v = glam::Vec3::from(*n);
            v.is_finite() && (v.length() - 1.0).abs() < 1e-4
        };
        if let Some(normals) = mesh.normals.filter(|n| n.iter().all(unit)) {
            attributes["NORMAL"] = json!(self.buffer.vec3(&normals, false));
        }
        let indices = self.buffer.indices(&mesh.faces);
        json!({ "attributes": attributes, "indices": indices, "mode": 4 })
    }

    fn light(&mut self, light: &Light, label: Option<&str>, index: usize) -> usize {
        let name = label.map_or_else(|| format!("light {index}"), str::to_string);
        let pi = std::f64::consts::PI;
        let color = light.color();
        let (position, direction) = match light {
            Light::Directional(l) => (None, Some(l.direction)),
            Light::Point(l) => (Some(l.position), None),
            Light::Spot(l) => (Some(l.position), Some(l.direction)),
        };
        let peak = color.max_element();
        let (rgb, intensity) = if peak > 0.0 {
            (color / peak, peak * pi)
        } else {
            (DVec3::ONE, 0.0)
        };
        let mut value = json!({ "name": name, "color": rgb.to_array(), "intensity": intensity });
        match light {
            Light::Directional(_) => value["type"] = json!("directional"),
            Light::Point(_) => value["type"] = json!("point"),
            Light::Spot(l) => {
                let outer = l.cos_cutoff.clamp(-1.0, 1.0).acos().clamp(1e-6, pi / 2.0);
                let inner = crate::lights::inner_for(outer.to_degrees(), l.drop_off());
                value["type"] = json!("spot");
                value["spot"] =
                    json!({ "innerConeAngle": inner.to_radians(), "outerConeAngle": outer });
            }
        }
        value["extras"] = json!({ "lumen": { "light": format_light(light, label) } });
        self.lights.push(value);
        let forward = direction.unwrap_or(DVec3::NEG_Z);
        let rotation = shapes::looking(
            forward,
            if forward.cross(DVec3::Y).length() > 1e-6 {
                DVec3::Y
            } else {
                DVec3::Z
            },
        );
        let mut node = json!({
            "name": name,
            "extensions": { "KHR_lights_punctual": { "light": self.lights.len() - 1 } },
            "rotation": rotation.to_array(),
        });
        if let Some(p) = position {
            node["translation"] = json!(p.to_array());
        }
        self.nodes.push(node);
        self.nodes.len() - 1
    }

    fn camera(&mut self, c: &lumen_scene::Camera) -> usize {
        self.cameras.push(json!({
            "name": "camera",
            "type": "perspective",
            "perspective": {
                "yfov": c.fov_y.to_radians(),
                "aspectRatio": c.width as f64 / c.height as f64,
                "znear": 1e-3 * (c.eye - c.look_at).length().max(1e-3),
            },
        }));
        let rotation = shapes::looking(c.look_at - c.eye, c.up);
        let exact = format::Camera {
            eye: c.eye.into(),
            look_at: c.look_at.into(),
            up: c.up.into(),
            fov_y: c.fov_y,
            width: c.width,
            height: c.height,
        };
        self.nodes.push(json!({
            "name": "camera",
            "camera": self.cameras.len() - 1,
            "translation": c.eye.to_array(),
            "rotation": rotation.to_array(),
            "extras": { "lumen": { "camera": exact } },
        }));
        self.nodes.len() - 1
    }
}

/// The triangles of a shape in its own coordinates (a plane: the square it is written as).
fn shape_mesh(shape: &Shape, eye: DVec3, half: f64) -> Tessellated {
    match shape {
        Shape::Sphere(s) => shapes::sphere(s.center, s.radius, SPHERE_SEGMENTS),
        Shape::Plane(p) => shapes::plane(p.point, p.normal, eye, half),
        Shape::Triangle(t) => Tessellated {
            positions: t.v.iter().map(|p| p.as_vec3().to_array()).collect(),
            normals: t.normals.map(|n| {
                n.iter()
                    .map(|v| v.normalize().as_vec3().to_array())
                    .collect()
            }),
            faces: vec![[0, 1, 2]],
        },
        Shape::Mesh(mesh) => tessellated(mesh),
    }
}

/// Sets a node's `translation`, `rotation` and `scale` from `world` (left out when identity).
fn place(node: &mut Value, world: &DAffine3) {
    if *world == DAffine3::IDENTITY {
        return;
    }
    if let Some((t, r, s)) = shapes::trs(world) {
        node["translation"] = json!(t);
        node["rotation"] = json!(r);
        node["scale"] = json!(s);
    }
}

fn tessellated(mesh: &lumen_geometry::TriangleMesh) -> Tessellated {
    Tessellated {
        positions: mesh.positions.iter().map(|p| p.to_array()).collect(),
        normals: mesh
            .normals
            .as_ref()
            .map(|n| n.iter().map(|v| v.normalize_or_zero().to_array()).collect()),
        faces: mesh.indices.clone(),
    }
}

/// A lumen material as a glTF one: `baseColor = diffuse` (metallic 0), the specular colour
/// as `KHR_materials_specular`'s colour over the default F0 0.04, `k_spec` as the roughness
/// [`roughness_of`] gives, emission (with `KHR_materials_emissive_strength` past 1),
/// `k_trans` as `KHR_materials_transmission`; the exact values in `extras.lumen.material`.
fn material(name: &str, m: &Material) -> Value {
    let clamp01 = |v: DVec3| v.clamp(DVec3::ZERO, DVec3::ONE).to_array();
    let mut pbr = Map::new();
    pbr.insert(
        "baseColorFactor".into(),
        json!([
            m.diffuse.x.clamp(0.0, 1.0),
            m.diffuse.y.clamp(0.0, 1.0),
            m.diffuse.z.clamp(0.0, 1.0),
            1.0
        ]),
    );
    pbr.insert("metallicFactor".into(), json!(0.0));
    pbr.insert("roughnessFactor".into(), json!(roughness_of(m.k_spec)));
    let mut value = json!({ "name": name, "pbrMetallicRoughness": pbr, "doubleSided": true });
    let mut extensions = Map::new();
    let strength = m.emission.max_element();
    if strength > 0.0 {
        let factor = if strength > 1.0 {
            m.emission / strength
        } else {
            m.emission
        };
        value["emissiveFactor"] = json!(clamp01(factor));
        if strength > 1.0 {
            extensions.insert(
                "KHR_materials_emissive_strength".into(),
                json!({ "emissiveStrength": strength }),
            );
        }
    }
    extensions.insert(
        "KHR_materials_specular".into(),
        json!({ "specularFactor": 1.0, "specularColorFactor": (m.specular.max(DVec3::ZERO) / 0.04).to_array() }),
    );
    if m.k_trans > 0.0 {
        extensions.insert(
            "KHR_materials_transmission".into(),
            json!({ "transmissionFactor": m.k_trans }),
        );
    }
    value["extensions"] = Value::Object(extensions);
    let exact = format::Material {
        emission: m.emission.into(),
        ambient: m.ambient.into(),
        diffuse: m.diffuse.into(),
        specular: m.specular.into(),
        k_spec: m.k_spec,
        k_trans: m.k_trans,
    };
    value["extras"] = json!({ "lumen": { "material": exact } });
    value
}

/// A checked light back in the scene format's terms, for lumen's extras.
fn format_light(light: &Light, name: Option<&str>) -> format::Light {
    let name = name.map(str::to_string);
    let att = |a: lumen_shading::double::Attenuation| (a.constant, a.linear, a.quadratic);
    match light {
        Light::Directional(l) => format::Light::Directional {
            name,
            direction: l.direction.into(),
            color: l.color.into(),
        },
        Light::Point(l) => format::Light::Point {
            name,
            position: l.position.into(),
            color: l.color.into(),
            attenuation: att(l.attenuation),
        },
        Light::Spot(l) => format::Light::Spot {
            name,
            position: l.position.into(),
            direction: l.direction.into(),
            color: l.color.into(),
            attenuation: att(l.attenuation),
            cutoff: l.cutoff_degrees(),
            drop_off: l.drop_off(),
        },
    }
}
