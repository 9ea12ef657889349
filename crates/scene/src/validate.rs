//! From the file's format types to a checked [`SceneDesc`]: every rule of the contract.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::DVec3 as Vec3;
use lumen_geometry::double::{Plane, Sphere, Triangle};
use lumen_geometry::TriangleMesh;
use lumen_shading::double::{
    Attenuation, DirectionalLight, Light, Material, PointLight, SpotLight,
};

use crate::components::{Affine, Camera, Placement, Shape, SurfaceMaterial};
use crate::desc::{LightDesc, ObjectDesc, SceneDesc};
use crate::error::{ErrorKind, SceneError};
use crate::format::{self, Triple};
use crate::locate::{locate, Step};
use crate::meshes::MeshCache;
use crate::{obj, MAX_IMAGE_SIZE, MAX_TRIANGLES};

/// Checks `scene` (read from `text`, the file `origin`) and loads its meshes through `meshes`.
pub(crate) fn check(
    scene: &format::Scene,
    text: &str,
    origin: &Path,
    meshes: &MeshCache,
) -> Result<SceneDesc, SceneError> {
    let checker = Checker {
        text,
        origin,
        meshes,
    };
    let camera = camera(&scene.camera).map_err(|p| checker.error(&Item::field("camera"), p))?;
    let background = top_colour(&checker, scene.background, "background")?;
    let ambient = top_colour(&checker, scene.ambient, "ambient")?;
    let materials = checker.materials(&scene.materials)?;
    let lights = checker.lights(&scene.lights)?;
    let mut objects = checker.objects(&scene.objects, &materials)?;
    checker.load_meshes(&scene.objects, &mut objects)?;
    Ok(SceneDesc {
        camera,
        background,
        ambient,
        materials,
        lights,
        objects,
    })
}

/// Something wrong with one field of an item (or the whole item when `field` is empty).
struct Problem {
    kind: ErrorKind,
    /// Field path inside the item, dot-separated (`transform.scale`), or empty.
    field: &'static str,
    message: String,
}

impl Problem {
    fn new(field: &'static str, message: impl Into<String>) -> Self {
        Problem {
            kind: ErrorKind::Invalid,
            field,
            message: message.into(),
        }
    }

    fn kind(mut self, kind: ErrorKind) -> Self {
        self.kind = kind;
        self
    }
}

/// A part of the scene errors are reported against: its path in the file and its label.
struct Item {
    path: Vec<Step<'static>>,
    label: String,
}

impl Item {
    fn field(name: &'static str) -> Self {
        Item {
            path: vec![Step::Field(name)],
            label: name.to_string(),
        }
    }

    fn element(list: &'static str, index: usize, label: String) -> Self {
        Item {
            path: vec![Step::Field(list), Step::Index(index)],
            label,
        }
    }
}

struct Checker<'a> {
    text: &'a str,
    origin: &'a Path,
    meshes: &'a MeshCache,
}

impl Checker<'_> {
    fn error(&self, item: &Item, problem: Problem) -> SceneError {
        let mut path = item.path.clone();
        path.extend(
            problem
                .field
                .split('.')
                .filter(|f| !f.is_empty())
                .map(Step::Field),
        );
        let location = locate(self.text, &path);
        let mut message = item.label.clone();
        if !message.is_empty() {
            message.push_str(": ");
        }
        if !problem.field.is_empty() {
            message.push_str(problem.field);
            message.push(' ');
        }
        message.push_str(&problem.message);
        SceneError::new(problem.kind, self.origin, location, message)
    }

    fn materials(
        &self,
        materials: &format::Materials,
    ) -> Result<Vec<(String, Material)>, SceneError> {
        let mut seen: HashMap<&str, usize> = HashMap::new();
        let mut out = Vec::with_capacity(materials.0.len());
        for (i, (name, m)) in materials.0.iter().enumerate() {
            let item = Item::element("materials", i, format!("materials[{name:?}]"));
            if let Some(first) = seen.insert(name, i) {
                let message = format!("is defined twice (entries {first} and {i})");
                return Err(self.error(&item, Problem::new("", message)));
            }
            let material = material(m).map_err(|p| self.error(&item, p))?;
            out.push((name.clone(), material));
        }
        Ok(out)
    }

    fn lights(&self, lights: &[format::Light]) -> Result<Vec<LightDesc>, SceneError> {
        let mut out = Vec::with_capacity(lights.len());
        for (i, l) in lights.iter().enumerate() {
            let label = format!("lights[{i}] ({})", describe(l.kind(), l.name()));
            let item = Item::element("lights", i, label);
            let light = light(l).map_err(|p| self.error(&item, p))?;
            out.push(LightDesc {
                name: l.name().map(str::to_string),
                light,
            });
        }
        Ok(out)
    }

    /// Checks the objects; meshes get an empty placeholder until [`Self::load_meshes`].
    fn objects(
        &self,
        objects: &[format::Object],
        materials: &[(String, Material)],
    ) -> Result<Vec<ObjectDesc>, SceneError> {
        let by_name: HashMap<&str, &Material> =
            materials.iter().map(|(n, m)| (n.as_str(), m)).collect();
        let placeholder = Arc::new(empty_mesh());
        let mut out = Vec::with_capacity(objects.len());
        for (i, o) in objects.iter().enumerate() {
            let item = object_item(i, o);
            let desc =
                object(o, &by_name, materials, &placeholder).map_err(|p| self.error(&item, p))?;
            out.push(desc);
        }
        Ok(out)
    }

    /// Loads every mesh, once per distinct path, within the scene's triangle budget.
    fn load_meshes(
        &self,
        objects: &[format::Object],
        descs: &mut [ObjectDesc],
    ) -> Result<(), SceneError> {
        let base = self.origin.parent().unwrap_or(Path::new(""));
        let mut budget = MAX_TRIANGLES.saturating_sub(count_triangles(objects));
        let mut cache: HashMap<PathBuf, (Arc<TriangleMesh>, Vec3)> = HashMap::new();
        // Inline meshes by the address of their data: placed several times, converted once.
        let mut inline: HashMap<*const format::MeshData, (Arc<TriangleMesh>, Vec3)> =
            HashMap::new();
        for (i, (o, desc)) in objects.iter().zip(descs.iter_mut()).enumerate() {
            let format::Object::Mesh { path, data, .. } = o else {
                continue;
            };
            let item = object_item(i, o);
            let (mesh, origin) = if let Some(data) = data {
                let key = Arc::as_ptr(data);
                match inline.get(&key) {
                    Some((mesh, origin)) => (Arc::clone(mesh), *origin),
                    None => {
                        let converted =
                            inline_mesh(data, budget).map_err(|p| self.error(&item, p))?;
                        inline.insert(key, (Arc::clone(&converted.0), converted.1));
                        converted
                    }
                }
            } else {
                self.file_mesh(&mut cache, &base.join(path), path, budget)
                    .map_err(|p| self.error(&item, p))?
            };
            budget = take_budget(budget, mesh.indices.len()).map_err(|p| self.error(&item, p))?;
            desc.shape = Shape::Mesh(mesh);
            if let Some(placement) = &mut desc.placement {
                placement.origin = origin;
            }
        }
        self.meshes
            .keep_only(&cache.into_keys().collect::<Vec<_>>());
        Ok(())
    }

    /// The OBJ mesh at `full` (`path` as the scene writes it), read once per load.
    fn file_mesh(
        &self,
        cache: &mut HashMap<PathBuf, (Arc<TriangleMesh>, Vec3)>,
        full: &Path,
        path: &str,
        budget: usize,
    ) -> Result<(Arc<TriangleMesh>, Vec3), Problem> {
        if let Some((mesh, origin)) = cache.get(full) {
            return Ok((Arc::clone(mesh), *origin));
        }
        let (mesh, origin) = self
            .meshes
            .load(full, budget)
            .map_err(|e| mesh_problem(path, e))?;
        cache.insert(full.to_path_buf(), (Arc::clone(&mesh), origin));
        Ok((mesh, origin))
    }
}

/// An inline mesh checked as an OBJ file is (indices, finite values, normal count) and within
/// the triangle budget before anything is allocated for it.
fn inline_mesh(
    data: &format::MeshData,
    budget: usize,
) -> Result<(Arc<TriangleMesh>, Vec3), Problem> {
    take_budget(budget, data.faces.len())?;
    if !data.normals.is_empty() && data.normals.len() != data.positions.len() {
        let message = format!(
            "has {} normals for {} positions (one per position, or none)",
            data.normals.len(),
            data.positions.len()
        );
        return Err(Problem::new("data.normals", message).kind(ErrorKind::Mesh));
    }
    if let Some(i) = data
        .positions
        .iter()
        .position(|p| !Vec3::from(*p).is_finite())
    {
        let (x, y, z) = data.positions[i];
        let message = format!("has a non-finite vertex {i}: ({x}, {y}, {z})");
        return Err(Problem::new("data.positions", message).kind(ErrorKind::Mesh));
    }
    let (mesh, origin) = crate::recentre::inline(data);
    mesh.validate().map_err(|e| {
        let field = match e {
            lumen_geometry::MeshError::IndexOutOfRange { .. } => "data.faces",
            lumen_geometry::MeshError::NonFiniteNormal { .. } => "data.normals",
            _ => "data.positions",
        };
        Problem::new(field, format!("is invalid: {e}")).kind(ErrorKind::Mesh)
    })?;
    Ok((Arc::new(mesh), origin))
}

fn top_colour(checker: &Checker, v: Triple, field: &'static str) -> Result<Vec3, SceneError> {
    let item = Item {
        path: Vec::new(),
        label: String::new(),
    };
    colour(v, field).map_err(|p| checker.error(&item, p))
}

fn object_item(index: usize, o: &format::Object) -> Item {
    Item::element(
        "objects",
        index,
        format!("objects[{index}] ({})", describe(o.kind(), o.name())),
    )
}

/// `Sphere` or `Sphere "ball"`.
fn describe(kind: &str, name: Option<&str>) -> String {
    match name {
        Some(name) => format!("{kind} {name:?}"),
        None => kind.to_string(),
    }
}

fn count_triangles(objects: &[format::Object]) -> usize {
    objects
        .iter()
        .filter(|o| matches!(o, format::Object::Triangle { .. }))
        .count()
}

fn take_budget(budget: usize, triangles: usize) -> Result<usize, Problem> {
    budget.checked_sub(triangles).ok_or_else(|| {
        let message = format!("brings the scene over the limit of {MAX_TRIANGLES} triangles");
        Problem::new("", message).kind(ErrorKind::TooLarge)
    })
}

fn mesh_problem(path: &str, e: obj::ObjError) -> Problem {
    Problem::new("path", format!("{path:?} cannot be loaded: {e}")).kind(ErrorKind::Mesh)
}

fn empty_mesh() -> TriangleMesh {
    TriangleMesh {
        positions: Vec::new(),
        normals: None,
        indices: Vec::new(),
    }
}

fn camera(c: &format::Camera) -> Result<Camera, Problem> {
    let eye = finite(c.eye, "eye")?;
    let look_at = finite(c.look_at, "look_at")?;
    let up = finite(c.up, "up")?;
    let fov_y = number(c.fov_y, "fov_y")?;
    if !(fov_y > 0.0 && fov_y < 180.0) {
        let message = format!("must be between 0 and 180 degrees (both excluded), got {fov_y}");
        return Err(Problem::new("fov_y", message));
    }
    pixels(c.width, "width")?;
    pixels(c.height, "height")?;
    if eye == look_at {
        return Err(Problem::new(
            "look_at",
            format!("must differ from eye, both are {}", show(c.eye)),
        ));
    }
    let view = unit(look_at - eye).ok_or_else(|| Problem::new("look_at", "is too far from eye"))?;
    let up_unit = unit(up).ok_or_else(|| Problem::new("up", "must not be zero-length"))?;
    if up_unit.cross(view).length() < 1e-6 {
        let message = format!(
            "{} is parallel to the view direction look_at - eye = {}",
            show(c.up),
            show_vec(look_at - eye)
        );
        return Err(Problem::new("up", message));
    }
    Ok(Camera {
        eye,
        look_at,
        up,
        fov_y,
        width: c.width,
        height: c.height,
    })
}

fn pixels(n: u32, field: &'static str) -> Result<(), Problem> {
    if n == 0 {
        return Err(Problem::new(field, "must be at least 1 pixel, got 0"));
    }
    if n > MAX_IMAGE_SIZE {
        let message = format!("must be at most {MAX_IMAGE_SIZE} pixels, got {n}");
        return Err(Problem::new(field, message).kind(ErrorKind::TooLarge));
    }
    Ok(())
}

fn material(m: &format::Material) -> Result<Material, Problem> {
    let emission = colour(m.emission, "emission")?;
    let ambient = colour(m.ambient, "ambient")?;
    let diffuse = colour(m.diffuse, "diffuse")?;
    let specular = colour(m.specular, "specular")?;
    let k_spec = exponent_factor(m.k_spec, "k_spec")?;
    let k_trans = number(m.k_trans, "k_trans")?;
    if !(0.0..=1.0).contains(&k_trans) {
        return Err(Problem::new(
            "k_trans",
            format!("must be in 0..=1, got {k_trans}"),
        ));
    }
    Ok(Material {
        emission,
        ambient,
        diffuse,
        specular,
        k_spec,
        k_trans,
    })
}

fn light(l: &format::Light) -> Result<Light, Problem> {
    Ok(match l {
        format::Light::Directional {
            direction, color, ..
        } => Light::Directional(DirectionalLight {
            direction: direction_of(*direction, "direction")?,
            color: colour(*color, "color")?,
        }),
        format::Light::Point {
            position,
            color,
            attenuation: a,
            ..
        } => Light::Point(PointLight {
            position: finite(*position, "position")?,
            color: colour(*color, "color")?,
            attenuation: attenuation(*a)?,
        }),
        format::Light::Spot {
            position,
            direction,
            color,
            attenuation: a,
            cutoff,
            drop_off,
            ..
        } => Light::Spot(SpotLight::new(
            finite(*position, "position")?,
            direction_of(*direction, "direction")?,
            colour(*color, "color")?,
            attenuation(*a)?,
            cutoff_angle(*cutoff)?,
            exponent_factor(*drop_off, "drop_off")?,
        )),
    })
}

fn attenuation(a: Triple) -> Result<Attenuation, Problem> {
    let v = finite(a, "attenuation")?;
    if v.min_element() < 0.0 {
        return Err(Problem::new(
            "attenuation",
            format!("must be >= 0 in each term, got {}", show(a)),
        ));
    }
    if v == Vec3::ZERO {
        return Err(Problem::new(
            "attenuation",
            "must not be all 0, got (0, 0, 0)",
        ));
    }
    Ok(Attenuation::new(v.x, v.y, v.z))
}

fn cutoff_angle(cutoff: f64) -> Result<f64, Problem> {
    let cutoff = number(cutoff, "cutoff")?;
    if !(0.0..=90.0).contains(&cutoff) {
        return Err(Problem::new(
            "cutoff",
            format!("must be in 0..=90 degrees, got {cutoff}"),
        ));
    }
    Ok(cutoff)
}

/// `k_spec` or `drop_off`: finite, `>= 0`, and `128 ·` it still finite.
fn exponent_factor(x: f64, field: &'static str) -> Result<f64, Problem> {
    let x = number(x, field)?;
    if x < 0.0 {
        return Err(Problem::new(field, format!("must be >= 0, got {x}")));
    }
    if !((128.0 * x) as f32).is_finite() {
        return Err(Problem::new(field, format!("is too large, got {x}")));
    }
    Ok(x)
}

fn object(
    o: &format::Object,
    by_name: &HashMap<&str, &Material>,
    materials: &[(String, Material)],
    placeholder: &Arc<TriangleMesh>,
) -> Result<ObjectDesc, Problem> {
    let (shape, placement) = shape(o, placeholder)?;
    let transform = o.matrix().map(affine).transpose()?;
    let name = o.material();
    let material = by_name
        .get(name)
        .map(|m| **m)
        .ok_or_else(|| unknown_material(name, materials))?;
    Ok(ObjectDesc {
        name: o.name().map(str::to_string),
        shape,
        placement,
        transform,
        material: SurfaceMaterial {
            name: name.to_string(),
            material,
        },
    })
}

fn shape(
    o: &format::Object,
    placeholder: &Arc<TriangleMesh>,
) -> Result<(Shape, Option<Placement>), Problem> {
    Ok(match o {
        format::Object::Sphere { center, radius, .. } => {
            let center = finite(*center, "center")?;
            let radius = number(*radius, "radius")?;
            if radius <= 0.0 {
                return Err(Problem::new("radius", format!("must be > 0, got {radius}")));
            }
            (Shape::Sphere(Sphere { center, radius }), None)
        }
        format::Object::Plane { point, normal, .. } => {
            let point = finite(*point, "point")?;
            let normal = direction_of(*normal, "normal")?;
            (Shape::Plane(Plane { point, normal }), None)
        }
        format::Object::Triangle { a, b, c, .. } => {
            let v = [finite(*a, "a")?, finite(*b, "b")?, finite(*c, "c")?];
            (Shape::Triangle(Triangle { v, normals: None }), None)
        }
        format::Object::Mesh {
            path,
            data,
            transform,
            ..
        } => {
            match (path.is_empty(), data.is_some()) {
                (true, false) => {
                    return Err(Problem::new(
                        "path",
                        "must not be empty (a mesh is an OBJ file's `path` or the mesh itself as `data`)",
                    ))
                }
                (false, true) => {
                    return Err(Problem::new(
                        "data",
                        "and `path` cannot both be given: the mesh comes from one of them",
                    ))
                }
                _ => {}
            }
            let placement = placement(transform)?;
            (Shape::Mesh(Arc::clone(placeholder)), Some(placement))
        }
    })
}

/// A general affine transform: finite, invertible, and with a finite inverse.
fn affine(m: &format::Matrix) -> Result<Affine, Problem> {
    let a = m.to_affine();
    // Finite within f32's range too: the fast path rounds the map to f32.
    let finite = a.matrix3.as_mat3().is_finite() && a.translation.as_vec3().is_finite();
    if !finite {
        return Err(Problem::new("matrix", "must hold finite numbers only"));
    }
    let det = a.matrix3.determinant();
    let inverse = a.inverse();
    if det == 0.0 || !det.is_finite() || !inverse.matrix3.is_finite() {
        return Err(Problem::new(
            "matrix",
            format!("must be invertible, its 3x3 part has determinant {det}"),
        ));
    }
    Ok(Affine(a))
}

fn placement(t: &format::Transform) -> Result<Placement, Problem> {
    let translate = finite(t.translate, "transform.translate")?;
    let rotate_degrees = finite(t.rotate, "transform.rotate")?;
    let scale = number(t.scale, "transform.scale")?;
    if scale <= 0.0 {
        return Err(Problem::new(
            "transform.scale",
            format!("must be > 0, got {scale}"),
        ));
    }
    Ok(Placement {
        translate,
        rotate_degrees,
        scale,
        origin: Vec3::ZERO,
    })
}

fn unknown_material(name: &str, materials: &[(String, Material)]) -> Problem {
    let mut message = format!("{name:?} is not defined in materials");
    if materials.is_empty() {
        message.push_str(" (the scene defines none)");
    } else if let Some(close) = closest(name, materials.iter().map(|(n, _)| n.as_str())) {
        let _ = write!(message, " (did you mean {close:?}?)");
    }
    Problem::new("material", message)
}

/// The known name nearest to `name` in edit distance, if it is near enough to be a typo.
fn closest<'a>(name: &str, known: impl Iterator<Item = &'a str>) -> Option<&'a str> {
    const LONGEST: usize = 64; // longer names are not compared (the distance is quadratic)
    if name.chars().count() > LONGEST {
        return None;
    }
    // Two edits allow a swapped pair of letters even in short names (`rde` for `red`).
    let limit = (name.chars().count() / 3).max(2);
    known
        .filter(|k| k.chars().count() <= LONGEST)
        .map(|k| (edit_distance(name, k), k))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, k)| k)
}

/// Levenshtein distance in characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row.first().copied().unwrap_or(0);
        if let Some(first) = row.first_mut() {
            *first = i + 1;
        }
        for (j, cb) in b.iter().enumerate() {
            let above = row.get(j + 1).copied().unwrap_or(0);
            let left = row.get(j).copied().unwrap_or(0);
            let best = (diagonal + usize::from(ca != *cb))
                .min(above + 1)
                .min(left + 1);
            diagonal = above;
            if let Some(cell) = row.get_mut(j + 1) {
                *cell = best;
            }
        }
    }
    row.last().copied().unwrap_or(0)
}

/// A number of the scene: finite, and within the range of the f32 the fast path rounds to.
fn number(x: f64, field: &'static str) -> Result<f64, Problem> {
    if (x as f32).is_finite() {
        Ok(x)
    } else {
        Err(Problem::new(
            field,
            format!("must be a finite number, got {}", x as f32),
        ))
    }
}

/// A vector of the scene: finite, and within the range of f32 (see [`number`]).
fn finite(v: Triple, field: &'static str) -> Result<Vec3, Problem> {
    let vec = Vec3::new(v.0, v.1, v.2);
    if vec.as_vec3().is_finite() {
        Ok(vec)
    } else {
        Err(Problem::new(
            field,
            format!("must be finite, got {}", show_f32(v)),
        ))
    }
}

/// A colour or light intensity: finite and `>= 0` in every channel.
fn colour(v: Triple, field: &'static str) -> Result<Vec3, Problem> {
    let vec = finite(v, field)?;
    if vec.min_element() < 0.0 {
        return Err(Problem::new(
            field,
            format!("must be >= 0 in every channel, got {}", show(v)),
        ));
    }
    Ok(vec)
}

/// A direction: finite, not zero-length, returned unit length.
fn direction_of(v: Triple, field: &'static str) -> Result<Vec3, Problem> {
    let vec = finite(v, field)?;
    unit(vec).ok_or_else(|| Problem::new(field, "must not be zero-length, got (0, 0, 0)"))
}

/// `v` normalized, or `None` if it is zero or not finite; safe for tiny and huge vectors.
fn unit(v: Vec3) -> Option<Vec3> {
    let largest = v.abs().max_element();
    if largest > 0.0 && largest.is_finite() {
        (v / largest).try_normalize()
    } else {
        None
    }
}

/// `(x, y, z)` as the file writes it.
fn show(v: Triple) -> String {
    format!("({}, {}, {})", v.0, v.1, v.2)
}

/// `(x, y, z)` as the f32 path would hold it (out-of-range values show as `inf`).
fn show_f32(v: Triple) -> String {
    format!("({}, {}, {})", v.0 as f32, v.1 as f32, v.2 as f32)
}

fn show_vec(v: Vec3) -> String {
    show((v.x, v.y, v.z))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_counts_insertions_deletions_and_substitutions() {
        assert_eq!(edit_distance("red", "red"), 0);
        assert_eq!(edit_distance("red", "rde"), 2);
        assert_eq!(edit_distance("red", "reed"), 1);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }

    #[test]
    fn closest_suggests_only_near_names() {
        let known = ["red", "green", "glass"];
        assert_eq!(closest("gren", known.into_iter()), Some("green"));
        assert_eq!(closest("blue", known.into_iter()), None);
    }

    #[test]
    fn unit_handles_tiny_and_huge_vectors() {
        assert_eq!(unit(Vec3::new(1e-300, 0.0, 0.0)), Some(Vec3::X));
        assert_eq!(unit(Vec3::new(0.0, -3e307, 0.0)), Some(Vec3::NEG_Y));
        assert_eq!(unit(Vec3::ZERO), None);
        assert_eq!(unit(Vec3::new(f64::INFINITY, 0.0, 0.0)), None);
    }
}
