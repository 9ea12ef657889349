//! A typed, fluent way to write a scene in Rust, checked by the same rules as a file.
//!
//! [`SceneBuilder`] assembles a [`format::Scene`](crate::format::Scene) — the very value a RON file is read
//! into — so a built scene is validated by [`crate::check`] exactly like a loaded one and
//! can be saved as RON with [`format::to_string`](crate::format::to_string) or [`crate::save`].
//!
//! ```
//! use std::path::Path;
//! use lumen_scene::format::{Camera, Material, Scene};
//!
//! let scene = Scene::builder()
//!     .camera(Camera::new([0.0, 1.0, 5.0], [0.0, 0.5, 0.0], 40.0, 64, 48))
//!     .ambient([0.1, 0.1, 0.1])
//!     .material("red", Material::new().ambient([0.5, 0.0, 0.0]).diffuse([0.8, 0.1, 0.1]))
//!     .directional([-1.0, -1.0, -1.0], [1.0, 1.0, 1.0])
//!     .sphere([0.0, 0.5, 0.0], 0.5, "red")
//!     .named("ball")
//!     .plane([0.0, 0.0, 0.0], [0.0, 1.0, 0.0], "red")
//!     .build();
//! let desc = lumen_scene::check(&scene, Path::new("built.ron"))?;
//! assert_eq!(desc.objects.len(), 2);
//! assert_eq!(desc.objects[0].name.as_deref(), Some("ball"));
//! // The same scene, as a RON file.
//! let text = lumen_scene::format::to_string(&scene).expect("serializable");
//! assert_eq!(lumen_scene::parse(&text, Path::new("built.ron"))?, desc);
//! # Ok::<(), lumen_scene::SceneError>(())
//! ```

use glam::{DVec3, Vec3};

use crate::format::{Camera, Light, Material, Materials, Object, Scene, Transform, Triple};

/// Anything that reads as three numbers: `[f64; 3]`, `(f64, f64, f64)`, a [`DVec3`], or their
/// f32 versions (widened exactly).
pub trait IntoTriple {
    /// The three numbers as the format stores them.
    fn into_triple(self) -> Triple;
}

impl IntoTriple for [f64; 3] {
    fn into_triple(self) -> Triple {
        (self[0], self[1], self[2])
    }
}

impl IntoTriple for [f32; 3] {
    fn into_triple(self) -> Triple {
        self.map(f64::from).into_triple()
    }
}

impl IntoTriple for Triple {
    fn into_triple(self) -> Triple {
        self
    }
}

impl IntoTriple for DVec3 {
    fn into_triple(self) -> Triple {
        (self.x, self.y, self.z)
    }
}

impl IntoTriple for Vec3 {
    fn into_triple(self) -> Triple {
        self.as_dvec3().into_triple()
    }
}

impl Scene {
    /// A [`SceneBuilder`] with no camera yet (see [`SceneBuilder::build`]).
    pub fn builder() -> SceneBuilder {
        SceneBuilder::default()
    }
}

impl Camera {
    /// A camera with the default `up` of `(0, 1, 0)`.
    pub fn new(
        eye: impl IntoTriple,
        look_at: impl IntoTriple,
        fov_y: f64,
        width: u32,
        height: u32,
    ) -> Self {
        Camera {
            eye: eye.into_triple(),
            look_at: look_at.into_triple(),
            up: (0.0, 1.0, 0.0),
            fov_y,
            width,
            height,
        }
    }

    /// The same camera with another `up` vector.
    pub fn up(mut self, up: impl IntoTriple) -> Self {
        self.up = up.into_triple();
        self
    }
}

impl Material {
    /// A material with every field at its default (black, not shiny, opaque).
    pub fn new() -> Self {
        Material::default()
    }

    /// Sets the emission `me`.
    pub fn emission(mut self, c: impl IntoTriple) -> Self {
        self.emission = c.into_triple();
        self
    }

    /// Sets the ambient response `ma`.
    pub fn ambient(mut self, c: impl IntoTriple) -> Self {
        self.ambient = c.into_triple();
        self
    }

    /// Sets the diffuse response `md`.
    pub fn diffuse(mut self, c: impl IntoTriple) -> Self {
        self.diffuse = c.into_triple();
        self
    }

    /// Sets the specular response `ms`.
    pub fn specular(mut self, c: impl IntoTriple) -> Self {
        self.specular = c.into_triple();
        self
    }

    /// Sets the shininess `k_spec` (exponent `128 * k_spec`).
    pub fn k_spec(mut self, k: f64) -> Self {
        self.k_spec = k;
        self
    }

    /// Sets the transmission coefficient `k_trans`.
    pub fn k_trans(mut self, k: f64) -> Self {
        self.k_trans = k;
        self
    }
}

/// What the last call added, for [`SceneBuilder::named`].
#[derive(Clone, Copy, Debug)]
enum Last {
    Nothing,
    Light,
    Object,
}

/// Builds a [`format::Scene`](Scene) call by call; see the [module docs](self).
#[derive(Clone, Debug)]
pub struct SceneBuilder {
    scene: Scene,
    last: Last,
}

impl Default for SceneBuilder {
    fn default() -> Self {
        SceneBuilder {
            scene: Scene {
                camera: Camera::new([0.0, 0.0, 5.0], [0.0, 0.0, 0.0], 40.0, 640, 480),
                background: (0.0, 0.0, 0.0),
                ambient: (0.0, 0.0, 0.0),
                materials: Materials::default(),
                lights: Vec::new(),
                objects: Vec::new(),
            },
            last: Last::Nothing,
        }
    }
}

impl SceneBuilder {
    /// Sets the camera.
    pub fn camera(mut self, camera: Camera) -> Self {
        self.scene.camera = camera;
        self
    }

    /// Sets the background colour.
    pub fn background(mut self, c: impl IntoTriple) -> Self {
        self.scene.background = c.into_triple();
        self
    }

    /// Sets the ambient light intensity.
    pub fn ambient(mut self, c: impl IntoTriple) -> Self {
        self.scene.ambient = c.into_triple();
        self
    }

    /// Adds a named material (a second one of the same name is an error at check time).
    pub fn material(mut self, name: impl Into<String>, material: Material) -> Self {
        self.scene.materials.0.push((name.into(), material));
        self
    }

    /// Adds any light.
    pub fn light(mut self, light: Light) -> Self {
        self.scene.lights.push(light);
        self.last = Last::Light;
        self
    }

    /// Adds a directional light falling along `direction`.
    pub fn directional(self, direction: impl IntoTriple, color: impl IntoTriple) -> Self {
        self.light(Light::Directional {
            name: None,
            direction: direction.into_triple(),
            color: color.into_triple(),
        })
    }

    /// Adds a point light with attenuation `(ca, la, ga)`.
    pub fn point(
        self,
        position: impl IntoTriple,
        color: impl IntoTriple,
        attenuation: impl IntoTriple,
    ) -> Self {
        self.light(Light::Point {
            name: None,
            position: position.into_triple(),
            color: color.into_triple(),
            attenuation: attenuation.into_triple(),
        })
    }

    /// Adds a spot light (cutoff in degrees, drop-off `DO`) with attenuation `(1, 0, 0)`.
    pub fn spot(
        self,
        position: impl IntoTriple,
        direction: impl IntoTriple,
        color: impl IntoTriple,
        cutoff: f64,
        drop_off: f64,
    ) -> Self {
        self.light(Light::Spot {
            name: None,
            position: position.into_triple(),
            direction: direction.into_triple(),
            color: color.into_triple(),
            attenuation: (1.0, 0.0, 0.0),
            cutoff,
            drop_off,
        })
    }

    /// Adds any object.
    pub fn object(mut self, object: Object) -> Self {
        self.scene.objects.push(object);
        self.last = Last::Object;
        self
    }

    /// Adds a sphere.
    pub fn sphere(self, center: impl IntoTriple, radius: f64, material: &str) -> Self {
        self.object(Object::Sphere {
            name: None,
            center: center.into_triple(),
            radius,
            material: material.to_string(),
            matrix: None,
        })
    }

    /// Adds an infinite plane.
    pub fn plane(self, point: impl IntoTriple, normal: impl IntoTriple, material: &str) -> Self {
        self.object(Object::Plane {
            name: None,
            point: point.into_triple(),
            normal: normal.into_triple(),
            material: material.to_string(),
            matrix: None,
        })
    }

    /// Adds a triangle.
    pub fn triangle(
        self,
        a: impl IntoTriple,
        b: impl IntoTriple,
        c: impl IntoTriple,
        material: &str,
    ) -> Self {
        self.object(Object::Triangle {
            name: None,
            a: a.into_triple(),
            b: b.into_triple(),
            c: c.into_triple(),
            material: material.to_string(),
            matrix: None,
        })
    }

    /// Adds an OBJ mesh (path relative to the scene's folder) placed by `transform`.
    pub fn mesh(self, path: &str, material: &str, transform: Transform) -> Self {
        self.object(Object::Mesh {
            name: None,
            path: path.to_string(),
            data: None,
            material: material.to_string(),
            transform,
            matrix: None,
        })
    }

    /// Adds a mesh held in the scene (no file) placed by `transform`.
    pub fn mesh_data(
        self,
        data: impl Into<std::sync::Arc<crate::format::MeshData>>,
        material: &str,
        transform: Transform,
    ) -> Self {
        self.object(Object::Mesh {
            name: None,
            path: String::new(),
            data: Some(data.into()),
            material: material.to_string(),
            transform,
            matrix: None,
        })
    }

    /// Names the light or object added last (does nothing if there is none).
    pub fn named(mut self, name: impl Into<String>) -> Self {
        let name = Some(name.into());
        match self.last {
            Last::Light => {
                if let Some(
                    Light::Directional { name: n, .. }
                    | Light::Point { name: n, .. }
                    | Light::Spot { name: n, .. },
                ) = self.scene.lights.last_mut()
                {
                    *n = name;
                }
            }
            Last::Object => {
                if let Some(object) = self.scene.objects.last_mut() {
                    *object.name_mut() = name;
                }
            }
            Last::Nothing => {}
        }
        self
    }

    /// Gives the object added last a general affine transform (a 3x4 matrix, rows of
    /// `[a, b, c, translation]`), applied after its own coordinates; see
    /// [`format::Object`](Object). Does nothing if the last item is not an object.
    pub fn transformed(mut self, matrix: glam::DAffine3) -> Self {
        if let (Last::Object, Some(object)) = (self.last, self.scene.objects.last_mut()) {
            object.set_matrix(crate::format::Matrix::from_affine(matrix));
        }
        self
    }

    /// The scene as the format types (not yet checked: see [`crate::check`]). If no
    /// camera was given it is at `(0, 0, 5)` looking at the origin, 40°, 640x480.
    pub fn build(self) -> Scene {
        self.scene
    }
}
