//! Transforms and includes: `#group_begin` matrices, `#translate`, `#rotate` and `#scale`,
//! and `#rayfile_include` under the current transform (with cycle and depth limits).

use std::path::Path;

use glam::{DAffine3, DVec3};

use super::directive::Directive;
use super::reader::{Reader, Version};
use super::vectors::{v3, vec};
use super::{error, identity_of, read, RayError, MAX_GROUP_DEPTH, MAX_INCLUDE_DEPTH};

pub(super) fn check_invertible(file: &Path, d: &Directive, m: DAffine3) -> Result<(), RayError> {
    let det = m.matrix3.determinant();
    if det == 0.0 || !det.is_finite() {
        return Err(error(
            file,
            d.numbers_at,
            format!(
                "{}: the transform is not invertible (determinant {det}): a zero scale?",
                d.label()
            ),
        ));
    }
    Ok(())
}

impl Reader {
    /// The matrix a `#group_begin` at nesting `depth` multiplies by (2002: its 16 numbers; 2005:
    /// none, the identity that `#translate`, `#rotate` and `#scale` then change).
    pub(super) fn group_matrix(
        &mut self,
        file: &Path,
        d: &Directive,
        version: Version,
        depth: usize,
    ) -> Result<DAffine3, RayError> {
        if depth >= MAX_GROUP_DEPTH {
            return Err(error(
                file,
                d.token,
                format!("groups nest deeper than {MAX_GROUP_DEPTH}"),
            ));
        }
        let m = match d.numbers.len() {
            0 => DAffine3::IDENTITY,
            16 => {
                let n = &d.numbers;
                if n[12] != 0.0 || n[13] != 0.0 || n[14] != 0.0 || n[15] != 1.0 {
                    return Err(error(file, d.numbers_at, format!(
                        "{}: the last row of the matrix must be 0 0 0 1 (projective matrices are not affine), got {} {} {} {}",
                        d.label(), n[12], n[13], n[14], n[15]
                    )));
                }
                DAffine3::from_cols(
                    DVec3::new(n[0], n[4], n[8]),
                    DVec3::new(n[1], n[5], n[9]),
                    DVec3::new(n[2], n[6], n[10]),
                    DVec3::new(n[3], n[7], n[11]),
                )
            }
            _ => {
                let hint = if version == Version::Fall2002 {
                    "16 numbers (a 4x4 matrix, row by row)"
                } else {
                    "no numbers (#translate, #rotate, #scale follow) or 16 (a 4x4 matrix)"
                };
                self.count(file, d, &[16], hint)?;
                DAffine3::IDENTITY
            }
        };
        check_invertible(file, d, m)?;
        Ok(m)
    }

    /// The matrix of a `#translate`, `#rotate` or `#scale`.
    pub(super) fn transform(&self, file: &Path, d: &Directive) -> Result<DAffine3, RayError> {
        let name = d.name();
        let m = if name == "#rotate" {
            self.count(file, d, &[4], "degrees, axis x y z")?;
            let axis = vec(v3(&d.numbers[1..4]));
            let axis = axis
                .try_normalize()
                .ok_or_else(|| error(file, d.numbers_at, "#rotate: the axis must not be zero"))?;
            DAffine3::from_axis_angle(axis, d.numbers[0].to_radians())
        } else {
            self.count(file, d, &[3], "x y z")?;
            let v = vec(v3(&d.numbers));
            if name == "#translate" {
                DAffine3::from_translation(v)
            } else {
                DAffine3::from_scale(v)
            }
        };
        check_invertible(file, d, m)?;
        Ok(m)
    }

    /// A `#rayfile_include`: the file named by `-f` (relative to `file`) read under `current`.
    pub(super) fn include(
        &mut self,
        file: &Path,
        d: &Directive,
        current: DAffine3,
    ) -> Result<(), RayError> {
        let Some(target) = d.flag("-f") else {
            return Err(error(file, d.token, "#rayfile_include needs -f FILE"));
        };
        let path = file.parent().unwrap_or(Path::new("")).join(target);
        let id = identity_of(&path);
        if self.stack.contains(&id) {
            let chain: Vec<String> = self
                .stack
                .iter()
                .chain(std::iter::once(&id))
                .map(|p| {
                    p.file_name().map_or_else(
                        || p.display().to_string(),
                        |n| n.to_string_lossy().into_owned(),
                    )
                })
                .collect();
            return Err(error(
                file,
                d.token,
                format!("include cycle: {}", chain.join(" -> ")),
            ));
        }
        if self.stack.len() > MAX_INCLUDE_DEPTH {
            return Err(error(
                file,
                d.token,
                format!("includes nest deeper than {MAX_INCLUDE_DEPTH}"),
            ));
        }
        let text = read(&path, Some((file, d.token)))?;
        if !self.included.contains(&path) {
            self.included.push(path.clone());
        }
        self.stack.push(id);
        self.file(&text, &path, current)?;
        self.stack.pop();
        Ok(())
    }
}
