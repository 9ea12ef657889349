//! The directives that make something: the camera, lights, materials, spheres and
//! triangles, placed by the current transform.

use std::path::Path;

use glam::{DAffine3, DMat3};
use lumen_scene::format::{Camera, Light, Material, Matrix, Object, Triple};

use super::directive::Directive;
use super::reader::{Reader, Reference};
use super::vectors::{triple, v3, vec};
use super::{error, RayError, DEFAULT_SIZE};

/// `Some(s)` if `m` is a rotation times the uniform scale `s > 0`.
pub(super) fn similarity_scale(m: DMat3) -> Option<f64> {
    let (x, y, z) = (m.x_axis, m.y_axis, m.z_axis);
    let s = x.length();
    let tol = 1e-5 * s.max(f64::MIN_POSITIVE);
    let orthogonal =
        x.dot(y).abs() <= tol * s && x.dot(z).abs() <= tol * s && y.dot(z).abs() <= tol * s;
    let equal = (y.length() - s).abs() <= tol && (z.length() - s).abs() <= tol;
    (orthogonal && equal && s > 0.0 && m.determinant() > 0.0).then_some(s)
}

/// Negative coefficients read as 0; all zero as constant 1.
pub(super) fn attenuation(n: &[f64]) -> Triple {
    let a = (n[0].max(0.0), n[1].max(0.0), n[2].max(0.0));
    if a == (0.0, 0.0, 0.0) {
        (1.0, 0.0, 0.0)
    } else {
        a
    }
}

impl Reader {
    /// A `#camera`.
    pub(super) fn camera(&mut self, file: &Path, d: &Directive) -> Result<(), RayError> {
        self.count(file, d, &[10], "position, facing, up, half height angle")?;
        let n = &d.numbers;
        let eye = vec(v3(&n[0..3]));
        let facing = vec(v3(&n[3..6]));
        self.camera = Some(Camera {
            eye: triple(eye),
            look_at: triple(eye + facing),
            up: v3(&n[6..9]),
            fov_y: 2.0 * n[9],
            width: DEFAULT_SIZE.0,
            height: DEFAULT_SIZE.1,
        });
        Ok(())
    }

    /// A `#light_dir`, `#light_point` or `#light_spot` placed by `current`.
    pub(super) fn light(
        &mut self,
        file: &Path,
        d: &Directive,
        current: DAffine3,
    ) -> Result<(), RayError> {
        let name = d.flag("-n").map(str::to_string);
        let n = &d.numbers;
        let light = match d.name() {
            "#light_dir" => {
                self.count(file, d, &[6], "colour, direction")?;
                let dir = current.transform_vector3(vec(v3(&n[3..6])));
                Light::Directional {
                    name,
                    color: v3(&n[0..3]),
                    direction: triple(dir),
                }
            }
            "#light_point" => {
                self.count(file, d, &[9], "colour, position, attenuation")?;
                Light::Point {
                    name,
                    color: v3(&n[0..3]),
                    position: triple(current.transform_point3(vec(v3(&n[3..6])))),
                    attenuation: attenuation(&n[6..9]),
                }
            }
            _ => {
                self.count(
                    file,
                    d,
                    &[14],
                    "colour, position, direction, attenuation, cutoff, drop-off",
                )?;
                Light::Spot {
                    name,
                    color: v3(&n[0..3]),
                    position: triple(current.transform_point3(vec(v3(&n[3..6])))),
                    direction: triple(current.transform_vector3(vec(v3(&n[6..9])))),
                    attenuation: attenuation(&n[9..12]),
                    cutoff: n[12],
                    drop_off: n[13],
                }
            }
        };
        self.lights.push(light);
        Ok(())
    }

    /// A `#sphere` placed by `current`: transformed here under a similarity, else kept with
    /// its matrix (an ellipsoid).
    pub(super) fn sphere(
        &mut self,
        file: &Path,
        d: &Directive,
        current: DAffine3,
    ) -> Result<(), RayError> {
        self.count(file, d, &[4], "centre, radius")?;
        let material = self.object_material(file, d)?;
        self.object_flags(file, d)?;
        let (c, r) = (vec(v3(&d.numbers[0..3])), d.numbers[3]);
        let name = d.flag("-n").map(str::to_string);
        let object = if current == DAffine3::IDENTITY {
            Object::Sphere {
                name,
                center: triple(c),
                radius: r,
                material,
                matrix: None,
            }
        } else if let Some(s) = similarity_scale(current.matrix3) {
            let center = triple(current.transform_point3(c));
            Object::Sphere {
                name,
                center,
                radius: r * s,
                material,
                matrix: None,
            }
        } else {
            let matrix = Some(Matrix::from_affine(current));
            Object::Sphere {
                name,
                center: triple(c),
                radius: r,
                material,
                matrix,
            }
        };
        self.objects.push(object);
        Ok(())
    }

    /// A `#triangle` (with `-t`, texture coordinates between the vertices), transformed by
    /// `current`.
    pub(super) fn triangle(
        &mut self,
        file: &Path,
        d: &Directive,
        current: DAffine3,
    ) -> Result<(), RayError> {
        let textured = d.has("-t").is_some();
        let counts: &[usize] = if textured { &[15, 9] } else { &[9] };
        self.count(file, d, counts, "three vertices")?;
        let material = self.object_material(file, d)?;
        self.object_flags(file, d)?;
        let stride = if d.numbers.len() == 15 { 5 } else { 3 };
        let p = |k: usize| {
            let at = k * stride;
            triple(current.transform_point3(vec(v3(&d.numbers[at..at + 3]))))
        };
        self.objects.push(Object::Triangle {
            name: d.flag("-n").map(str::to_string),
            a: p(0),
            b: p(1),
            c: p(2),
            material,
            matrix: None,
        });
        Ok(())
    }

    pub(super) fn material(&mut self, file: &Path, d: &Directive) -> Result<(), RayError> {
        self.count(
            file,
            d,
            &[15],
            "ambient, diffuse, specular, emissive, kspec, ktrans, refraction index",
        )?;
        let Some(name) = d.flag("-n") else {
            return Err(error(file, d.token, "#material needs a name (-n NAME)"));
        };
        let n = &d.numbers;
        let (k_trans, refraction) = (n[13].clamp(0.0, 1.0), n[14]);
        let material = Material {
            ambient: v3(&n[0..3]),
            diffuse: v3(&n[3..6]),
            specular: v3(&n[6..9]),
            emission: v3(&n[9..12]),
            k_spec: n[12].clamp(0.0, 1.0),
            k_trans,
        };
        if let Some(t) = d.has("-t") {
            self.report(
                file,
                t,
                d.label(),
                "texture maps are outside lumen's model (the material's own colours are used)",
            )?;
        }
        if let Some(u) = d.has("-u") {
            self.report(
                file,
                u,
                d.label(),
                "bump maps are outside lumen's model (ignored)",
            )?;
        }
        if k_trans > 0.0 && refraction != 1.0 {
            let message = format!("refraction (index {refraction}) is outside lumen's model: light passes straight through");
            self.report(file, d.token, d.label(), &message)?;
        }
        match self.materials.iter_mut().find(|(n, _)| n == name) {
            // A later definition of a name replaces the earlier one.
            Some((_, m)) => *m = material,
            None => self.materials.push((name.to_string(), material)),
        }
        Ok(())
    }

    pub(super) fn object_material(
        &mut self,
        file: &Path,
        d: &Directive,
    ) -> Result<String, RayError> {
        let Some(material) = d.flag("-m") else {
            return Err(error(
                file,
                d.token,
                format!("{}: needs a material (-m NAME)", d.label()),
            ));
        };
        self.references.push(Reference {
            file: file.to_path_buf(),
            line: d.token.line,
            column: d.token.column,
            item: d.label(),
            material: material.to_string(),
        });
        Ok(material.to_string())
    }

    pub(super) fn object_flags(&mut self, file: &Path, d: &Directive) -> Result<(), RayError> {
        if let Some(t) = d.has("-t") {
            self.report(
                file,
                t,
                d.label(),
                "texture coordinates (-t) are outside lumen's model (rendered untextured)",
            )?;
        }
        if let Some(u) = d.has("-u") {
            self.report(
                file,
                u,
                d.label(),
                "bump maps (-u) are outside lumen's model (ignored)",
            )?;
        }
        Ok(())
    }
}
