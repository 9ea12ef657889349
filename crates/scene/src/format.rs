//! The RON scene file as plain serde types, mirroring the file field by field.
//!
//! These types say what a scene file *contains*, not whether it makes sense: a value read
//! with [`from_str`] may still hold a negative radius or an unknown material name. Turn it
//! into a checked [`SceneDesc`](crate::SceneDesc) with [`crate::parse`] or [`crate::load`].
//! Tools that write scenes build these values and save them with [`to_string`].
//!
//! Fields the contract gives a default for are optional (`#[serde(default)]`) and are left
//! out when written if they hold the default; every other field is required. Unknown
//! fields are errors everywhere.

use std::fmt;
use std::sync::Arc;

use serde::de::{MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A vector or colour as the file writes it: `(x, y, z)` or `(r, g, b)`, kept in f64 so that
/// the decimal text's value survives far from the origin.
pub type Triple = (f64, f64, f64);

/// The whole file: `Scene(camera: ..., objects: [...], ...)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// The pinhole camera (required).
    pub camera: Camera,
    /// Colour of rays that hit nothing; default black.
    #[serde(default, skip_serializing_if = "is_default")]
    pub background: Triple,
    /// Ambient light intensity `(ar, ag, ab)`; default `(0, 0, 0)`.
    #[serde(default, skip_serializing_if = "is_default")]
    pub ambient: Triple,
    /// Named materials, in file order; default empty.
    #[serde(default, skip_serializing_if = "Materials::is_empty")]
    pub materials: Materials,
    /// The lights; default none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub lights: Vec<Light>,
    /// The objects (required, may be empty).
    pub objects: Vec<Object>,
}

/// The camera: `(eye: ..., look_at: ..., fov_y: ..., width: ..., height: ...)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Camera {
    /// Where the camera is.
    pub eye: Triple,
    /// The point it looks at.
    pub look_at: Triple,
    /// Which way is up; default `(0, 1, 0)`.
    #[serde(default = "default_up", skip_serializing_if = "is_default_up")]
    pub up: Triple,
    /// Vertical field of view in degrees, `0 < fov_y < 180`.
    pub fov_y: f64,
    /// Image width in pixels, `1..=16384`.
    #[serde(deserialize_with = "pixels")]
    pub width: u32,
    /// Image height in pixels, `1..=16384`.
    #[serde(deserialize_with = "pixels")]
    pub height: u32,
}

/// A material; every field is optional.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Material {
    /// `me`: light given off by the surface itself.
    #[serde(skip_serializing_if = "is_default")]
    pub emission: Triple,
    /// `ma`: response to ambient light.
    #[serde(skip_serializing_if = "is_default")]
    pub ambient: Triple,
    /// `md`: diffuse response.
    #[serde(skip_serializing_if = "is_default")]
    pub diffuse: Triple,
    /// `ms`: specular response.
    #[serde(skip_serializing_if = "is_default")]
    pub specular: Triple,
    /// Shininess; the specular exponent is `128 * k_spec`, `>= 0`.
    #[serde(skip_serializing_if = "is_default")]
    pub k_spec: f64,
    /// Transmission coefficient, `0..=1`.
    #[serde(skip_serializing_if = "is_default")]
    pub k_trans: f64,
}

/// The `materials: { "name": (...), ... }` map, keeping the file's order (and any
/// duplicate keys, which validation rejects).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Materials(pub Vec<(String, Material)>);

impl Materials {
    /// True when there are no materials.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

/// A light: `Directional(...)`, `Point(...)` or `Spot(...)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Light {
    /// A light at infinity.
    Directional {
        /// Optional name for tools and messages.
        #[serde(default, with = "name", skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// Direction the light falls (any non-zero length).
        direction: Triple,
        /// Intensity `(lr, lg, lb)`, each `>= 0`.
        color: Triple,
    },
    /// A light at a point.
    Point {
        /// Optional name for tools and messages.
        #[serde(default, with = "name", skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// Where the light is.
        position: Triple,
        /// Intensity `(lr, lg, lb)`, each `>= 0`.
        color: Triple,
        /// `(ca, la, ga)`, each `>= 0`, not all 0; default `(1, 0, 0)`.
        #[serde(
            default = "default_attenuation",
            skip_serializing_if = "is_default_attenuation"
        )]
        attenuation: Triple,
    },
    /// A light at a point, limited to a cone.
    Spot {
        /// Optional name for tools and messages.
        #[serde(default, with = "name", skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// Where the light is.
        position: Triple,
        /// The cone's axis `lo` (any non-zero length).
        direction: Triple,
        /// Intensity `(lr, lg, lb)`, each `>= 0`.
        color: Triple,
        /// `(ca, la, ga)`, each `>= 0`, not all 0; default `(1, 0, 0)`.
        #[serde(
            default = "default_attenuation",
            skip_serializing_if = "is_default_attenuation"
        )]
        attenuation: Triple,
        /// Cutoff angle `CO` in degrees, `0..=90`.
        cutoff: f64,
        /// Drop-off `DO >= 0`; the spot exponent is `128 * DO`; default 0.
        #[serde(default, skip_serializing_if = "is_default")]
        drop_off: f64,
    },
}

/// An object: `Sphere(...)`, `Plane(...)`, `Triangle(...)` or `Mesh(...)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Object {
    /// A sphere.
    Sphere {
        /// Optional name for tools and messages.
        #[serde(default, with = "name", skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// Centre.
        center: Triple,
        /// Radius, `> 0`.
        radius: f64,
        /// Key of `materials`.
        material: String,
        /// General affine placement after everything else (see [`Matrix`]); default none.
        #[serde(default, with = "plain", skip_serializing_if = "Option::is_none")]
        matrix: Option<Matrix>,
    },
    /// An infinite plane.
    Plane {
        /// Optional name for tools and messages.
        #[serde(default, with = "name", skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// A point on the plane.
        point: Triple,
        /// Normal (any non-zero length).
        normal: Triple,
        /// Key of `materials`.
        material: String,
        /// General affine placement after everything else (see [`Matrix`]); default none.
        #[serde(default, with = "plain", skip_serializing_if = "Option::is_none")]
        matrix: Option<Matrix>,
    },
    /// A single triangle.
    Triangle {
        /// Optional name for tools and messages.
        #[serde(default, with = "name", skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// First vertex.
        a: Triple,
        /// Second vertex.
        b: Triple,
        /// Third vertex.
        c: Triple,
        /// Key of `materials`.
        material: String,
        /// General affine placement after everything else (see [`Matrix`]); default none.
        #[serde(default, with = "plain", skip_serializing_if = "Option::is_none")]
        matrix: Option<Matrix>,
    },
    /// A triangle mesh: a Wavefront OBJ file (`path`) or one held in the scene (`data`).
    Mesh {
        /// Optional name for tools and messages.
        #[serde(default, with = "name", skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// Path of the OBJ file, relative to the scene file's folder; empty when the mesh is
        /// given as `data` (exactly one of the two).
        #[serde(default, skip_serializing_if = "String::is_empty")]
        path: String,
        /// The mesh itself, when it comes from memory rather than a file (glTF, Python, a
        /// builder): `data: (positions: [...], faces: [...])`. Shared, not copied, by every
        /// object placing it.
        #[serde(default, with = "plain", skip_serializing_if = "Option::is_none")]
        data: Option<Arc<MeshData>>,
        /// Key of `materials`.
        material: String,
        /// Placement of the mesh; default identity.
        #[serde(default, skip_serializing_if = "is_default")]
        transform: Transform,
        /// General affine placement after everything else (see [`Matrix`]); default none.
        #[serde(default, with = "plain", skip_serializing_if = "Option::is_none")]
        matrix: Option<Matrix>,
    },
}

/// A mesh held in the scene: `(positions: [(x, y, z), ...], faces: [(0, 1, 2), ...])`, with
/// optional per-vertex `normals` (index-aligned with `positions`). Positions are f64 as given,
/// so a mesh written in large coordinates keeps its shape (it is recentred as an OBJ file is).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshData {
    /// Vertex positions.
    pub positions: Vec<Triple>,
    /// Per-vertex normals, one per position, or none (faces then use their flat normal).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub normals: Vec<Triple>,
    /// Triangles, three indices into `positions` each (counter-clockwise seen from the front).
    pub faces: Vec<(u32, u32, u32)>,
}

/// One row of a [`Matrix`]: `(a, b, c, translation)`.
pub type Row = (f64, f64, f64, f64);

/// A general affine transform, written as the top three rows of a 4x4 matrix (the last
/// row is `(0, 0, 0, 1)`): `matrix: ((1, 0, 0, 0), (0, 2, 0, 0), (0, 0, 1, -5))` maps
/// `(x, y, z)` to `(x, 2y, z - 5)`. Normals follow by the inverse transpose; a sphere
/// under a non-uniform scale is an ellipsoid. It must be finite and invertible.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Matrix(pub [Row; 3]);

impl Matrix {
    /// The matrix of `affine`.
    pub fn from_affine(affine: glam::DAffine3) -> Self {
        let m = affine.matrix3;
        let t = affine.translation;
        Matrix([
            (m.x_axis.x, m.y_axis.x, m.z_axis.x, t.x),
            (m.x_axis.y, m.y_axis.y, m.z_axis.y, t.y),
            (m.x_axis.z, m.y_axis.z, m.z_axis.z, t.z),
        ])
    }

    /// The affine map this matrix writes.
    pub fn to_affine(&self) -> glam::DAffine3 {
        let [r0, r1, r2] = self.0;
        glam::DAffine3::from_cols(
            glam::DVec3::new(r0.0, r1.0, r2.0),
            glam::DVec3::new(r0.1, r1.1, r2.1),
            glam::DVec3::new(r0.2, r1.2, r2.2),
            glam::DVec3::new(r0.3, r1.3, r2.3),
        )
    }
}

/// A mesh placement: vertex `p` goes to `translate + Rz·Ry·Rx·(scale·p)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Transform {
    /// Offset; default `(0, 0, 0)`.
    #[serde(skip_serializing_if = "is_default")]
    pub translate: Triple,
    /// Rotations about the world x, y, z axes in degrees, x first; default `(0, 0, 0)`.
    #[serde(skip_serializing_if = "is_default")]
    pub rotate: Triple,
    /// Uniform scale, `> 0`; default 1.
    #[serde(skip_serializing_if = "is_one")]
    pub scale: f64,
}

impl Default for Transform {
    fn default() -> Self {
        Transform {
            translate: (0.0, 0.0, 0.0),
            rotate: (0.0, 0.0, 0.0),
            scale: 1.0,
        }
    }
}

impl Light {
    /// The light's `name`, if it has one.
    pub fn name(&self) -> Option<&str> {
        match self {
            Light::Directional { name, .. }
            | Light::Point { name, .. }
            | Light::Spot { name, .. } => name.as_deref(),
        }
    }

    /// The variant name as the file writes it (`"Point"`, ...).
    pub fn kind(&self) -> &'static str {
        match self {
            Light::Directional { .. } => "Directional",
            Light::Point { .. } => "Point",
            Light::Spot { .. } => "Spot",
        }
    }
}

impl Object {
    /// The object's `name`, if it has one.
    pub fn name(&self) -> Option<&str> {
        match self {
            Object::Sphere { name, .. }
            | Object::Plane { name, .. }
            | Object::Triangle { name, .. }
            | Object::Mesh { name, .. } => name.as_deref(),
        }
    }

    /// The variant name as the file writes it (`"Sphere"`, ...).
    pub fn kind(&self) -> &'static str {
        match self {
            Object::Sphere { .. } => "Sphere",
            Object::Plane { .. } => "Plane",
            Object::Triangle { .. } => "Triangle",
            Object::Mesh { .. } => "Mesh",
        }
    }

    /// The object's `name`, to change it.
    pub fn name_mut(&mut self) -> &mut Option<String> {
        match self {
            Object::Sphere { name, .. }
            | Object::Plane { name, .. }
            | Object::Triangle { name, .. }
            | Object::Mesh { name, .. } => name,
        }
    }

    /// The object's general affine transform, if it has one.
    pub fn matrix(&self) -> Option<&Matrix> {
        match self {
            Object::Sphere { matrix, .. }
            | Object::Plane { matrix, .. }
            | Object::Triangle { matrix, .. }
            | Object::Mesh { matrix, .. } => matrix.as_ref(),
        }
    }

    /// Sets the object's general affine transform.
    pub fn set_matrix(&mut self, m: Matrix) {
        match self {
            Object::Sphere { matrix, .. }
            | Object::Plane { matrix, .. }
            | Object::Triangle { matrix, .. }
            | Object::Mesh { matrix, .. } => *matrix = Some(m),
        }
    }

    /// The key of `materials` the object uses.
    pub fn material(&self) -> &str {
        match self {
            Object::Sphere { material, .. }
            | Object::Plane { material, .. }
            | Object::Triangle { material, .. }
            | Object::Mesh { material, .. } => material,
        }
    }
}

/// Reads a scene file's text into the format types (syntax and types only, no validation).
///
/// Errors carry ron's line and column; [`crate::parse`] turns them into a [`crate::SceneError`].
pub fn from_str(text: &str) -> Result<Scene, SyntaxError> {
    ron::Options::default().from_str(text)
}

/// Why a text is not the RON format (with its line and column).
pub use ron::error::SpannedError as SyntaxError;

/// Writes a scene as pretty RON with the struct name `Scene(...)` on top, readable by
/// [`from_str`] and [`crate::parse`].
pub fn to_string(scene: &Scene) -> Result<String, ron::Error> {
    // Struct names make the top value `Scene(...)`, as the contract writes it.
    let pretty = ron::ser::PrettyConfig::default().struct_names(true);
    ron::Options::default().to_string_pretty(scene, pretty)
}

fn is_default<T: Default + PartialEq>(value: &T) -> bool {
    *value == T::default()
}

fn is_one(value: &f64) -> bool {
    *value == 1.0
}

fn default_up() -> Triple {
    (0.0, 1.0, 0.0)
}

fn is_default_up(value: &Triple) -> bool {
    *value == default_up()
}

fn default_attenuation() -> Triple {
    (1.0, 0.0, 0.0)
}

fn is_default_attenuation(value: &Triple) -> bool {
    *value == default_attenuation()
}

/// A pixel count: accepts any number so that `640.0` or `-1` get a clear message.
fn pixels<'de, D: Deserializer<'de>>(deserializer: D) -> Result<u32, D::Error> {
    struct Pixels;
    impl Visitor<'_> for Pixels {
        type Value = u32;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("a whole number of pixels")
        }
        fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<u32, E> {
            // Out-of-range counts become u32::MAX, which validation reports as too large.
            Ok(u32::try_from(v).unwrap_or(u32::MAX))
        }
        fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<u32, E> {
            match u64::try_from(v) {
                Ok(v) => self.visit_u64(v),
                Err(_) => Err(E::custom(format!(
                    "expected a whole number of pixels, got {v}"
                ))),
            }
        }
        fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<u32, E> {
            if v.fract() == 0.0 && v >= 0.0 {
                // Whole and non-negative: `as` saturates at u32::MAX.
                Ok(v as u32)
            } else {
                Err(E::custom(format!(
                    "expected a whole number of pixels, got {v}"
                )))
            }
        }
    }
    deserializer.deserialize_any(Pixels)
}

impl Serialize for Materials {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (key, material) in &self.0 {
            map.serialize_entry(key, material)?;
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for Materials {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Entries;
        impl<'de> Visitor<'de> for Entries {
            type Value = Materials;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a map from material names to materials")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Materials, A::Error> {
                let mut entries = Vec::new();
                while let Some(entry) = map.next_entry::<String, Material>()? {
                    entries.push(entry);
                }
                Ok(Materials(entries))
            }
        }
        deserializer.deserialize_map(Entries)
    }
}

/// `name: "..."` written as a plain string, read into an `Option<String>`.
mod name {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(
        name: &Option<String>,
        serializer: S,
    ) -> Result<S::Ok, S::Error> {
        match name {
            Some(name) => serializer.serialize_str(name),
            None => serializer.serialize_none(),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<Option<String>, D::Error> {
        String::deserialize(deserializer).map(Some)
    }
}

/// An optional value written plainly (`matrix: (...)`, not `matrix: Some((...))`).
mod plain {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer, T: Serialize>(
        value: &Option<T>,
        serializer: S,
    ) -> Result<S::Ok, S::Error> {
        match value {
            Some(value) => value.serialize(serializer),
            None => serializer.serialize_none(),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>, T: Deserialize<'de>>(
        deserializer: D,
    ) -> Result<Option<T>, D::Error> {
        T::deserialize(deserializer).map(Some)
    }
}
