//! In-memory edits: material, light and camera values, muted and soloed lights, added meshes.
//! They change the scene in memory only (applied on top of each load of the files), never the
//! user's files; the edited scene is checked as a file is before it replaces the old one.

use std::collections::BTreeSet;

use lumen_scene::format::{Light, Object, Scene, Triple};
use lumen_scene::SceneError;

/// Why an edit was refused (the scene is left as it was); its `Display` is the message every
/// front end shows.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EditError {
    /// A field name the group (`material`, `light`, `camera`) does not have.
    #[error("unknown {group} field {field:?} (expected one of {})", .known.join(", "))]
    UnknownField {
        /// `material`, `light` or `camera`.
        group: &'static str,
        /// The name given.
        field: String,
        /// The group's fields.
        known: &'static [&'static str],
    },
    /// A field of three numbers given one.
    #[error("{0} needs three numbers [x, y, z]")]
    NeedsTriple(String),
    /// A field of one number given three.
    #[error("{0} needs one number")]
    NeedsNumber(String),
    /// A light index past the scene's lights.
    #[error("there is no light {index} (the scene has {count})")]
    NoLight {
        /// The index given.
        index: usize,
        /// How many lights the scene has.
        count: usize,
    },
    /// A light name no light has.
    #[error("there is no light named {0:?}")]
    NoLightNamed(String),
    /// A material name the scene does not have.
    #[error("there is no material {0:?}")]
    NoMaterial(String),
    /// A light field the light's kind has not (`cutoff` of a point light, say).
    #[error("lights[{index}] is a {kind} light, which has no {field}")]
    NotOfKind {
        /// The light's index.
        index: usize,
        /// Its kind as the file writes it (`Point`).
        kind: &'static str,
        /// The field.
        field: &'static str,
    },
    /// The edited scene is invalid, as a file with those values would be.
    #[error(transparent)]
    Invalid(#[from] SceneError),
}

/// One edit, as `POST /api/edit` and the Python package's attribute setters make it.
#[derive(Clone, Debug, PartialEq)]
pub enum Edit {
    /// Set one field of a material.
    Material {
        /// The material's name.
        name: String,
        /// The field and its value.
        field: MaterialField,
    },
    /// Set one field of a light.
    Light {
        /// Which light.
        light: LightRef,
        /// The field and its value.
        field: LightField,
    },
    /// Set one field of the camera.
    Camera(CameraField),
    /// Mute or unmute a light.
    Mute {
        /// Which light.
        light: LightRef,
        /// Muted (its colour is zero) or not.
        muted: bool,
    },
    /// Light only this one (`Some`), or every unmuted light again (`None`).
    Solo(Option<LightRef>),
    /// Add an object (a mesh from memory, say) after the scene's own.
    Add(Object),
    /// Drop every edit.
    Reset,
}

/// A light by its index in file order or by its `name`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LightRef {
    /// The index in file order.
    Index(usize),
    /// The light's `name:`.
    Name(String),
}

impl From<usize> for LightRef {
    fn from(i: usize) -> Self {
        LightRef::Index(i)
    }
}

impl From<&str> for LightRef {
    fn from(name: &str) -> Self {
        LightRef::Name(name.to_string())
    }
}

impl LightRef {
    /// The index this names in `scene`, or why there is none.
    pub fn resolve(&self, scene: &Scene) -> Result<usize, EditError> {
        let count = scene.lights.len();
        match self {
            LightRef::Index(i) if *i < count => Ok(*i),
            LightRef::Index(i) => Err(EditError::NoLight { index: *i, count }),
            LightRef::Name(name) => scene
                .lights
                .iter()
                .position(|l| l.name() == Some(name.as_str()))
                .ok_or_else(|| EditError::NoLightNamed(name.clone())),
        }
    }
}

/// A material field with its new value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MaterialField {
    /// `emission`.
    Emission(Triple),
    /// `ambient`.
    Ambient(Triple),
    /// `diffuse`.
    Diffuse(Triple),
    /// `specular`.
    Specular(Triple),
    /// `k_spec`.
    KSpec(f64),
    /// `k_trans`.
    KTrans(f64),
}

/// A light field with its new value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightField {
    /// `color`, every kind.
    Color(Triple),
    /// `position`, point and spot lights.
    Position(Triple),
    /// `direction`, directional and spot lights.
    Direction(Triple),
    /// `attenuation`, point and spot lights.
    Attenuation(Triple),
    /// `cutoff`, spot lights.
    Cutoff(f64),
    /// `drop_off`, spot lights.
    DropOff(f64),
}

/// A camera field with its new value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CameraField {
    /// `eye`.
    Eye(Triple),
    /// `look_at`.
    LookAt(Triple),
    /// `up`.
    Up(Triple),
    /// `fov_y`, degrees.
    FovY(f64),
}

/// The field names of each group, as the file writes them.
pub const MATERIAL_FIELDS: [&str; 6] = [
    "emission", "ambient", "diffuse", "specular", "k_spec", "k_trans",
];
/// The light fields an edit may set.
pub const LIGHT_FIELDS: [&str; 6] = [
    "color",
    "position",
    "direction",
    "attenuation",
    "cutoff",
    "drop_off",
];
/// The camera fields an edit may set.
pub const CAMERA_FIELDS: [&str; 4] = ["eye", "look_at", "up", "fov_y"];

/// A field's value as an edit gives it: a number or a triple.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    /// One number.
    Number(f64),
    /// Three numbers.
    Triple(Triple),
}

impl Value {
    fn triple(self, field: &str) -> Result<Triple, EditError> {
        match self {
            Value::Triple(t) => Ok(t),
            Value::Number(_) => Err(EditError::NeedsTriple(field.to_string())),
        }
    }

    fn number(self, field: &str) -> Result<f64, EditError> {
        match self {
            Value::Number(x) => Ok(x),
            Value::Triple(_) => Err(EditError::NeedsNumber(field.to_string())),
        }
    }
}

impl MaterialField {
    /// The field `name` set to `value`, or why that is not a material field.
    pub fn new(name: &str, value: Value) -> Result<MaterialField, EditError> {
        Ok(match name {
            "emission" => MaterialField::Emission(value.triple(name)?),
            "ambient" => MaterialField::Ambient(value.triple(name)?),
            "diffuse" => MaterialField::Diffuse(value.triple(name)?),
            "specular" => MaterialField::Specular(value.triple(name)?),
            "k_spec" => MaterialField::KSpec(value.number(name)?),
            "k_trans" => MaterialField::KTrans(value.number(name)?),
            other => return Err(unknown("material", other, &MATERIAL_FIELDS)),
        })
    }

    /// The field's name.
    pub fn name(&self) -> &'static str {
        match self {
            MaterialField::Emission(_) => "emission",
            MaterialField::Ambient(_) => "ambient",
            MaterialField::Diffuse(_) => "diffuse",
            MaterialField::Specular(_) => "specular",
            MaterialField::KSpec(_) => "k_spec",
            MaterialField::KTrans(_) => "k_trans",
        }
    }
}

impl LightField {
    /// The field `name` set to `value`, or why that is not a light field.
    pub fn new(name: &str, value: Value) -> Result<LightField, EditError> {
        Ok(match name {
            "color" => LightField::Color(value.triple(name)?),
            "position" => LightField::Position(value.triple(name)?),
            "direction" => LightField::Direction(value.triple(name)?),
            "attenuation" => LightField::Attenuation(value.triple(name)?),
            "cutoff" => LightField::Cutoff(value.number(name)?),
            "drop_off" => LightField::DropOff(value.number(name)?),
            other => return Err(unknown("light", other, &LIGHT_FIELDS)),
        })
    }

    /// The field's name.
    pub fn name(&self) -> &'static str {
        match self {
            LightField::Color(_) => "color",
            LightField::Position(_) => "position",
            LightField::Direction(_) => "direction",
            LightField::Attenuation(_) => "attenuation",
            LightField::Cutoff(_) => "cutoff",
            LightField::DropOff(_) => "drop_off",
        }
    }
}

impl CameraField {
    /// The field `name` set to `value`, or why that is not a camera field.
    pub fn new(name: &str, value: Value) -> Result<CameraField, EditError> {
        Ok(match name {
            "eye" => CameraField::Eye(value.triple(name)?),
            "look_at" => CameraField::LookAt(value.triple(name)?),
            "up" => CameraField::Up(value.triple(name)?),
            "fov_y" => CameraField::FovY(value.number(name)?),
            other => return Err(unknown("camera", other, &CAMERA_FIELDS)),
        })
    }

    /// The field's name.
    pub fn name(&self) -> &'static str {
        match self {
            CameraField::Eye(_) => "eye",
            CameraField::LookAt(_) => "look_at",
            CameraField::Up(_) => "up",
            CameraField::FovY(_) => "fov_y",
        }
    }
}

fn unknown(group: &'static str, field: &str, known: &'static [&'static str]) -> EditError {
    EditError::UnknownField {
        group,
        field: field.to_string(),
        known,
    }
}

/// A value set by an edit, in the order the edits came.
#[derive(Clone, Debug, PartialEq)]
enum Set {
    Material(String, MaterialField),
    Light(usize, LightField),
    Camera(CameraField),
}

impl Set {
    /// Whether `self` and `other` set the same field of the same thing (the later one wins).
    fn same_target(&self, other: &Set) -> bool {
        match (self, other) {
            (Set::Material(a, f), Set::Material(b, g)) => a == b && f.name() == g.name(),
            (Set::Light(a, f), Set::Light(b, g)) => a == b && f.name() == g.name(),
            (Set::Camera(f), Set::Camera(g)) => f.name() == g.name(),
            _ => false,
        }
    }
}

/// Every in-memory edit, applied on top of the scene as loaded.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Edits {
    /// Values set, in order (each field of each thing once: the latest value).
    set: Vec<Set>,
    /// Objects added after the scene's own.
    added: Vec<Object>,
    /// Muted lights.
    muted: BTreeSet<usize>,
    /// The soloed light.
    solo: Option<usize>,
}

impl Edits {
    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        *self == Edits::default()
    }

    /// Whether light `i` is muted.
    pub fn muted(&self, i: usize) -> bool {
        self.muted.contains(&i)
    }

    /// The soloed light.
    pub fn solo(&self) -> Option<usize> {
        self.solo
    }

    /// How many objects the edits added.
    pub fn added(&self) -> usize {
        self.added.len()
    }

    /// Records `edit`; refuses names and indices `scene` does not have, and light fields the
    /// light's kind has not. Values are checked when the edited scene is ([`Edits::apply`]).
    pub fn add(&mut self, edit: &Edit, scene: &Scene) -> Result<(), EditError> {
        match edit {
            Edit::Material { name, field } => {
                if !scene.materials.0.iter().any(|(n, _)| n == name) {
                    return Err(EditError::NoMaterial(name.clone()));
                }
                self.set_value(Set::Material(name.clone(), *field));
            }
            Edit::Light { light, field } => {
                let i = light.resolve(scene)?;
                has_field(&scene.lights[i], i, field)?;
                self.set_value(Set::Light(i, *field));
            }
            Edit::Camera(field) => self.set_value(Set::Camera(*field)),
            Edit::Mute { light, muted } => {
                let i = light.resolve(scene)?;
                if *muted {
                    self.muted.insert(i);
                } else {
                    self.muted.remove(&i);
                }
            }
            Edit::Solo(s) => {
                self.solo = s.as_ref().map(|l| l.resolve(scene)).transpose()?;
            }
            Edit::Add(object) => self.added.push(object.clone()),
            Edit::Reset => *self = Edits::default(),
        }
        Ok(())
    }

    fn set_value(&mut self, value: Set) {
        self.set.retain(|s| !s.same_target(&value));
        self.set.push(value);
    }

    /// `scene` with the edits applied: values set; objects added; muted lights, and all but
    /// the soloed one, get colour zero (so every light keeps its index). A light or material
    /// the scene no longer has (after a reload) is left alone.
    pub fn apply(&self, scene: &Scene) -> Scene {
        let mut out = self.values(scene);
        for (i, light) in out.lights.iter_mut().enumerate() {
            if self.muted.contains(&i) || self.solo.is_some_and(|s| s != i) {
                *color_mut(light) = Default::default();
            }
        }
        out
    }

    /// `scene` with the values set and the objects added, every light at its own colour
    /// (muting and solo left out): what a light's fields read as while it is muted.
    pub fn values(&self, scene: &Scene) -> Scene {
        let mut out = scene.clone();
        for value in &self.set {
            match value {
                Set::Material(name, field) => {
                    for (_, m) in out.materials.0.iter_mut().filter(|(n, _)| n == name) {
                        set_material(m, field);
                    }
                }
                Set::Light(i, field) => {
                    if let Some(light) = out.lights.get_mut(*i) {
                        set_light(light, field);
                    }
                }
                Set::Camera(field) => set_camera(&mut out.camera, field),
            }
        }
        out.objects.extend(self.added.iter().cloned());
        out
    }
}

fn set_material(m: &mut lumen_scene::format::Material, field: &MaterialField) {
    match *field {
        MaterialField::Emission(v) => m.emission = v,
        MaterialField::Ambient(v) => m.ambient = v,
        MaterialField::Diffuse(v) => m.diffuse = v,
        MaterialField::Specular(v) => m.specular = v,
        MaterialField::KSpec(v) => m.k_spec = v,
        MaterialField::KTrans(v) => m.k_trans = v,
    }
}

fn set_camera(c: &mut lumen_scene::format::Camera, field: &CameraField) {
    match *field {
        CameraField::Eye(v) => c.eye = v,
        CameraField::LookAt(v) => c.look_at = v,
        CameraField::Up(v) => c.up = v,
        CameraField::FovY(v) => c.fov_y = v,
    }
}

/// The light's colour, whatever its kind.
pub fn color_mut(light: &mut Light) -> &mut Triple {
    let (Light::Directional { color, .. } | Light::Point { color, .. } | Light::Spot { color, .. }) =
        light;
    color
}

/// Refuses a field the light's kind does not have (`cutoff` of a point light, say).
fn has_field(light: &Light, i: usize, field: &LightField) -> Result<(), EditError> {
    let mut probe = light.clone();
    if set_light(&mut probe, field) {
        Ok(())
    } else {
        Err(EditError::NotOfKind {
            index: i,
            kind: light.kind(),
            field: field.name(),
        })
    }
}

/// Sets `field` of `light`; false if its kind has no such field.
fn set_light(light: &mut Light, field: &LightField) -> bool {
    match (light, *field) {
        (l, LightField::Color(v)) => *color_mut(l) = v,
        (Light::Point { position, .. } | Light::Spot { position, .. }, LightField::Position(v)) => {
            *position = v
        }
        (
            Light::Directional { direction, .. } | Light::Spot { direction, .. },
            LightField::Direction(v),
        ) => *direction = v,
        (
            Light::Point { attenuation, .. } | Light::Spot { attenuation, .. },
            LightField::Attenuation(v),
        ) => *attenuation = v,
        (Light::Spot { cutoff, .. }, LightField::Cutoff(v)) => *cutoff = v,
        (Light::Spot { drop_off, .. }, LightField::DropOff(v)) => *drop_off = v,
        _ => return false,
    }
    true
}

#[cfg(test)]
mod tests;
