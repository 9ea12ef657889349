//! The reader: the asset's JSON and buffers, then the default scene's node tree, depth
//! first, into lumen's scene format.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{DAffine3, DMat3, DQuat, DVec3};
use lumen_scene::format::{Material, Materials, Matrix, MeshData, Object, Scene, Transform};

use crate::camera::{self, Placed};
use crate::container::{self, Bytes, Source};
use crate::mesh::{self, Budget, Primitive};
use crate::{extras, lights, materials};
use crate::{ErrorKind, Gltf, GltfError, Options, Report, MAX_GLTF_BYTES, MAX_JSON_BYTES};

/// Deepest node hierarchy followed.
const MAX_DEPTH: usize = 1000;

/// Extensions that lumen cannot read at all, with what they are, for the message.
const KNOWN_UNSUPPORTED: &[(&str, &str)] = &[
    ("KHR_draco_mesh_compression", "Draco mesh compression"),
    ("EXT_meshopt_compression", "meshoptimizer compression"),
    ("KHR_meshopt_compression", "meshoptimizer compression"),
    ("KHR_mesh_quantization", "quantized vertex data"),
];

pub(crate) fn read(
    bytes: &[u8],
    file: &Path,
    base: Option<&Path>,
    options: &Options,
) -> Result<Gltf, GltfError> {
    let parts = container::split(bytes, file)?;
    if parts.json.len() as u64 > MAX_JSON_BYTES {
        let message = format!(
            "the JSON part has {} bytes, more than the limit of {MAX_JSON_BYTES}",
            parts.json.len()
        );
        return Err(GltfError::new(ErrorKind::TooLarge, file, message));
    }
    let json_error = |m: String| GltfError::new(ErrorKind::Json, file, m);
    let root = gltf::json::Root::from_slice(parts.json)
        .map_err(|e| json_error(format!("not glTF 2.0 JSON: {e}")))?;
    refuse_required(&root, file)?;
    position_indices(&root).map_err(json_error)?;
    let doc = gltf::Document::from_json(root).map_err(|e| json_error(invalid(e)))?;
    let mut files = Vec::new();
    if base.is_some() {
        files.push(file.to_path_buf());
    }
    let buffers = load_buffers(&doc, parts.bin, base, file, &mut files)?;
    let mut reader = Reader {
        file,
        options,
        lumen: extras::is_lumen(&doc),
        reports: Vec::new(),
        materials: Vec::new(),
        material_names: HashMap::new(),
        taken: HashSet::new(),
        primitives: HashMap::new(),
        budget: Budget::new(),
    };
    let scene = reader.scene(&doc, &buffers)?;
    Ok(Gltf {
        scene,
        files,
        reports: reader.reports,
    })
}

fn refuse_required(root: &gltf::json::Root, file: &Path) -> Result<(), GltfError> {
    for ext in &root.extensions_required {
        if gltf::json::extensions::ENABLED_EXTENSIONS.contains(&ext.as_str()) {
            continue;
        }
        let what = KNOWN_UNSUPPORTED
            .iter()
            .find(|(name, _)| name == ext)
            .map_or(String::new(), |(_, what)| format!(" ({what})"));
        let message =
            format!("the file requires the extension {ext}{what}, which lumen does not support");
        return Err(GltfError::new(ErrorKind::Unsupported, file, message));
    }
    Ok(())
}

/// Every primitive's `POSITION` names an accessor that exists: the gltf crate's validation
/// indexes `accessors` with it unchecked (and panics) before it checks references.
fn position_indices(root: &gltf::json::Root) -> Result<(), String> {
    let positions = gltf::json::validation::Checked::Valid(gltf::json::mesh::Semantic::Positions);
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            if let Some(index) = primitive.attributes.get(&positions) {
                if index.value() >= root.accessors.len() {
                    return Err(format!(
                        "meshes[{m}] primitives[{p}]: POSITION names accessors[{}], but there are {}",
                        index.value(),
                        root.accessors.len()
                    ));
                }
            }
        }
    }
    Ok(())
}

/// The first few of the validator's complaints, `path: problem`.
fn invalid(e: gltf::Error) -> String {
    match e {
        gltf::Error::Validation(errors) => {
            let shown: Vec<String> = errors
                .iter()
                .take(3)
                .map(|(path, problem)| format!("{path}: {problem}"))
                .collect();
            let more = match errors.len() {
                n if n > 3 => format!(" (and {} more)", n - 3),
                _ => String::new(),
            };
            format!("invalid glTF: {}{more}", shown.join("; "))
        }
        other => format!("invalid glTF: {other}"),
    }
}

fn load_buffers<'a>(
    doc: &gltf::Document,
    bin: Option<&'a [u8]>,
    base: Option<&Path>,
    file: &Path,
    files: &mut Vec<PathBuf>,
) -> Result<Vec<Bytes<'a>>, GltfError> {
    let mut out = Vec::new();
    let mut total = 0u64;
    for buffer in doc.buffers() {
        let who = crate::item("buffers", buffer.index(), buffer.name());
        let fail = |kind, m: String| GltfError::new(kind, file, format!("{who}: {m}"));
        let data: Bytes = match buffer.source() {
            gltf::buffer::Source::Bin => Bytes::Borrowed(bin.ok_or_else(|| {
                fail(
                    ErrorKind::Container,
                    "has no uri and the file has no GLB BIN chunk".into(),
                )
            })?),
            gltf::buffer::Source::Uri(uri) => {
                match container::resolve(uri, base).map_err(|m| fail(ErrorKind::Container, m))? {
                    Source::Data(bytes) => Bytes::Owned(bytes),
                    Source::File(path) => {
                        let bytes = container::read_file(&path, file)
                            .map_err(|e| fail(e.kind, e.message))?;
                        if !files.contains(&path) {
                            files.push(path);
                        }
                        bytes
                    }
                }
            }
        };
        if data.len() < buffer.length() {
            let message = format!(
                "byteLength is {} but only {} bytes are there",
                buffer.length(),
                data.len()
            );
            return Err(fail(ErrorKind::Data, message));
        }
        total += data.len() as u64;
        if total > MAX_GLTF_BYTES {
            let message = format!("the buffers exceed the limit of {MAX_GLTF_BYTES} bytes");
            return Err(fail(ErrorKind::TooLarge, message));
        }
        out.push(data);
    }
    Ok(out)
}

struct Reader<'f> {
    file: &'f Path,
    options: &'f Options,
    /// Written by lumen: its extras are read.
    lumen: bool,
    reports: Vec<Report>,
    materials: Vec<(String, Material)>,
    /// lumen's name of each glTF material used (`None`: the default material).
    material_names: HashMap<Option<usize>, String>,
    taken: HashSet<String>,
    /// Each `(mesh, primitive)` read once, however many nodes place it.
    primitives: HashMap<(usize, usize), Option<Arc<MeshData>>>,
    budget: Budget,
}

impl Reader<'_> {
    fn report(&mut self, item: String, message: String) -> Result<(), GltfError> {
        let report = Report {
            file: self.file.to_path_buf(),
            item,
            message,
        };
        if self.options.strict {
            let message = format!(
                "{}: {} (refused with --strict)",
                report.item, report.message
            );
            return Err(GltfError::new(ErrorKind::Strict, self.file, message));
        }
        self.reports.push(report);
        Ok(())
    }

    fn error(&self, kind: ErrorKind, message: String) -> GltfError {
        GltfError::new(kind, self.file, message)
    }

    fn scene(&mut self, doc: &gltf::Document, buffers: &[Bytes]) -> Result<Scene, GltfError> {
        let roots: Vec<gltf::Node> = match doc.default_scene().or_else(|| doc.scenes().next()) {
            Some(scene) => scene.nodes().collect(),
            None => {
                let children: HashSet<usize> = doc
                    .nodes()
                    .flat_map(|n| n.children().map(|c| c.index()).collect::<Vec<_>>())
                    .collect();
                let roots: Vec<_> = doc
                    .nodes()
                    .filter(|n| !children.contains(&n.index()))
                    .collect();
                if !roots.is_empty() {
                    let m = "the file has no scene: its root nodes are drawn".to_string();
                    self.report("scenes".into(), m)?;
                }
                roots
            }
        };
        if doc.animations().next().is_some() {
            let m = "animations are outside lumen's model (the nodes are drawn as placed)";
            self.report("animations".into(), m.into())?;
        }
        let mut cameras = Vec::new();
        let mut lights = Vec::new();
        let mut objects = Vec::new();
        let mut visited = vec![false; doc.nodes().len()];
        let mut stack: Vec<(gltf::Node, DAffine3, usize)> = roots
            .into_iter()
            .rev()
            .map(|n| (n, DAffine3::IDENTITY, 0))
            .collect();
        while let Some((node, parent, depth)) = stack.pop() {
            let who = node_name(&node);
            if std::mem::replace(&mut visited[node.index()], true) {
                let m = format!("{who} is reached twice (a node has at most one parent)");
                return Err(self.error(ErrorKind::Json, m));
            }
            if depth > MAX_DEPTH {
                let m = format!("{who} is nested more than {MAX_DEPTH} deep");
                return Err(self.error(ErrorKind::TooLarge, m));
            }
            let world = parent * local(&node);
            if !(world.matrix3.is_finite() && world.translation.is_finite()) {
                let m = format!("{who}: its world transform is not finite");
                return Err(self.error(ErrorKind::Data, m));
            }
            if let Some(c) = node.camera() {
                cameras.push(Placed {
                    camera: c,
                    node: node.clone(),
                    world,
                });
            }
            if let Some(light) = node.light() {
                let (l, notes) = lights::convert(
                    &light,
                    &world,
                    node.name(),
                    self.options.light_scale,
                    self.lumen,
                );
                for note in notes {
                    self.report(light_name(&light), note)?;
                }
                lights.push(l);
            }
            if let Some(m) = node.mesh() {
                self.place(&node, &m, &world, buffers, &mut objects)?;
            }
            for child in node.children().collect::<Vec<_>>().into_iter().rev() {
                stack.push((child, world, depth + 1));
            }
        }
        let camera = match camera::choose(
            &cameras,
            self.options.camera.as_ref(),
            self.lumen,
            self.file,
        )? {
            Some(c) => c,
            None => {
                let c = camera::framing(bounds(&objects));
                let m = format!(
                    "the default scene has no camera: one framing its bounds is used (fov_y {}°, {}x{})",
                    c.fov_y, c.width, c.height
                );
                self.report("cameras".into(), m)?;
                c
            }
        };
        let (ambient, background) = match doc.default_scene().or_else(|| doc.scenes().next()) {
            Some(s) if self.lumen => (
                extras::get(s.extras(), "ambient").unwrap_or_default(),
                extras::get(s.extras(), "background").unwrap_or_default(),
            ),
            _ => Default::default(),
        };
        Ok(Scene {
            camera,
            background,
            ambient,
            materials: Materials(std::mem::take(&mut self.materials)),
            lights,
            objects,
        })
    }

    /// The objects a node's mesh places: one per triangle primitive.
    fn place(
        &mut self,
        node: &gltf::Node,
        mesh: &gltf::Mesh,
        world: &DAffine3,
        buffers: &[Bytes],
        objects: &mut Vec<Object>,
    ) -> Result<(), GltfError> {
        if node.skin().is_some() {
            let m = "skins are outside lumen's model (the mesh is drawn in its bind pose)";
            self.report(node_name(node), m.into())?;
        }
        let det = world.matrix3.determinant();
        let size = world
            .matrix3
            .to_cols_array()
            .iter()
            .fold(0.0_f64, |a, b| a.max(b.abs()));
        if det.is_nan() || det.abs() <= 1e-12 * size.powi(3) {
            let m = "its transform is singular (a zero scale): its mesh is skipped";
            return self.report(node_name(node), m.into());
        }
        let count = mesh.primitives().len();
        let base = node.name().or(mesh.name()).map(str::to_string);
        for p in mesh.primitives() {
            let Some(data) = self.primitive(mesh, &p, buffers)? else {
                continue;
            };
            let material = self.material(&p.material())?;
            let name = match (&base, count) {
                (Some(b), 1) => Some(b.clone()),
                (Some(b), _) => Some(format!("{b}[{}]", p.index())),
                (None, _) => None,
            };
            objects.push(Object::Mesh {
                name,
                path: String::new(),
                data: Some(data),
                material,
                transform: Transform::default(),
                matrix: (*world != DAffine3::IDENTITY).then(|| Matrix::from_affine(*world)),
            });
        }
        Ok(())
    }

    fn primitive(
        &mut self,
        mesh: &gltf::Mesh,
        p: &gltf::Primitive,
        buffers: &[Bytes],
    ) -> Result<Option<Arc<MeshData>>, GltfError> {
        let key = (mesh.index(), p.index());
        if let Some(done) = self.primitives.get(&key) {
            return Ok(done.clone());
        }
        let who = format!(
            "{} primitives[{}]",
            crate::item("meshes", mesh.index(), mesh.name()),
            p.index()
        );
        if p.morph_targets().next().is_some() {
            let m = "morph targets are outside lumen's model (the base shape is drawn)";
            self.report(who.clone(), m.into())?;
        }
        let data = match mesh::primitive(p, buffers, &mut self.budget, &who) {
            Ok(Primitive::Mesh(data, note)) => {
                if let Some(note) = note {
                    self.report(who, note)?;
                }
                Some(data)
            }
            Ok(Primitive::Skipped(m)) => {
                self.report(who, m)?;
                None
            }
            Err(refused) => return Err(self.error(refused.kind, refused.message)),
        };
        self.primitives.insert(key, data.clone());
        Ok(data)
    }

    /// lumen's name of a glTF material, converting it on first use.
    fn material(&mut self, m: &gltf::Material) -> Result<String, GltfError> {
        if let Some(name) = self.material_names.get(&m.index()) {
            return Ok(name.clone());
        }
        let fallback = match m.index() {
            Some(i) => format!("material_{i}"),
            None => "default".to_string(),
        };
        let mut name = match m.name() {
            Some(n) if !n.is_empty() && !self.taken.contains(n) => n.to_string(),
            _ => fallback,
        };
        while self.taken.contains(&name) {
            name.push('_');
        }
        let (material, skipped) = materials::convert(m, self.lumen);
        if !skipped.is_empty() {
            let who = match m.index() {
                Some(i) => crate::item("materials", i, m.name()),
                None => "the default material".to_string(),
            };
            self.report(who, skipped.join("; "))?;
        }
        self.taken.insert(name.clone());
        self.material_names.insert(m.index(), name.clone());
        self.materials.push((name.clone(), material));
        Ok(name)
    }
}

/// A node's own transform in f64: its matrix, or `T · R · S`.
fn local(node: &gltf::Node) -> DAffine3 {
    match node.transform() {
        gltf::scene::Transform::Matrix { matrix } => {
            let col = |c: [f32; 4]| DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64);
            DAffine3 {
                matrix3: DMat3::from_cols(col(matrix[0]), col(matrix[1]), col(matrix[2])),
                translation: col(matrix[3]),
            }
        }
        gltf::scene::Transform::Decomposed {
            translation,
            rotation,
            scale,
        } => {
            let r = DQuat::from_array(rotation.map(f64::from)).normalize();
            DAffine3::from_scale_rotation_translation(
                DVec3::from_array(scale.map(f64::from)),
                r,
                DVec3::from_array(translation.map(f64::from)),
            )
        }
    }
}

fn node_name(node: &gltf::Node) -> String {
    crate::item("nodes", node.index(), node.name())
}

fn light_name(light: &gltf::khr_lights_punctual::Light) -> String {
    crate::item("lights", light.index(), light.name())
}

/// The world box of every placed mesh vertex.
fn bounds(objects: &[Object]) -> Option<(DVec3, DVec3)> {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for o in objects {
        let Object::Mesh {
            data: Some(data),
            matrix,
            ..
        } = o
        else {
            continue;
        };
        let m = matrix.map_or(DAffine3::IDENTITY, |m| m.to_affine());
        for &p in &data.positions {
            let q = m.transform_point3(DVec3::from(p));
            lo = lo.min(q);
            hi = hi.max(q);
        }
    }
    (lo.x <= hi.x).then_some((lo, hi))
}
