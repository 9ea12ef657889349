//! The reader: the state of a conversion, one file's directives in order, the directives
//! dispatched, and the finished scene once every material reference is checked.

use std::path::{Path, PathBuf};

use glam::DAffine3;
use lumen_scene::format::{Camera, Light, Material, Materials, Object, Scene, Triple};

use super::directive::{directives, Directive};
use super::lex::{self, Token};
use super::vectors::v3;
use super::{error, Options, RayError, RayScene, Unsupported};

/// A material reference to check once every material is known.
pub(super) struct Reference {
    pub(super) file: PathBuf,
    pub(super) line: usize,
    pub(super) column: usize,
    pub(super) item: String,
    pub(super) material: String,
}

pub(super) struct Reader {
    pub(super) options: Options,
    pub(super) camera: Option<Camera>,
    pub(super) background: Triple,
    pub(super) ambient: Triple,
    pub(super) materials: Vec<(String, Material)>,
    pub(super) lights: Vec<Light>,
    pub(super) objects: Vec<Object>,
    pub(super) unsupported: Vec<Unsupported>,
    pub(super) references: Vec<Reference>,
    /// The files being read, outermost first, for include cycles.
    pub(super) stack: Vec<PathBuf>,
    /// The included files read so far (as joined, not canonical), each once.
    pub(super) included: Vec<PathBuf>,
}

#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Version {
    Fall2002,
    Fall2005,
}

/// The first directive, which must be `#version`, read as the version it names.
pub(super) fn version_of(file: &Path, d: &Directive) -> Result<Version, RayError> {
    if d.name() != "#version" {
        return Err(error(
            file,
            d.token,
            "the file must start with #version HMCCS155FALL2002 or HMCCS155FALL2005",
        ));
    }
    match d.flags.first().map(|(v, _)| v.text) {
        Some("HMCCS155FALL2002") => Ok(Version::Fall2002),
        Some("HMCCS155FALL2005") => Ok(Version::Fall2005),
        Some(other) => Err(error(
            file,
            d.flags[0].0,
            format!("unknown version {other:?} (HMCCS155FALL2002 or HMCCS155FALL2005)"),
        )),
        None => Err(error(file, d.token, "#version needs a version name")),
    }
}

/// Where a file's directives place objects: its base transform and the open groups (where
/// each began and the transform inside it).
pub(super) struct Placement<'t, 'a> {
    pub(super) top: DAffine3,
    pub(super) groups: Vec<(&'t Token<'a>, DAffine3)>,
}

impl Placement<'_, '_> {
    /// The transform of the innermost open group, or the file's own.
    pub(super) fn current(&self) -> DAffine3 {
        self.groups.last().map_or(self.top, |(_, m)| *m)
    }

    /// Replaces the transform of the innermost open group (or the file's own).
    pub(super) fn set(&mut self, m: DAffine3) {
        match self.groups.last_mut() {
            Some((_, g)) => *g = m,
            None => self.top = m,
        }
    }
}

impl Reader {
    pub(super) fn new(options: Options) -> Self {
        Reader {
            options,
            camera: None,
            background: (0.0, 0.0, 0.0),
            ambient: (0.0, 0.0, 0.0),
            materials: Vec::new(),
            lights: Vec::new(),
            objects: Vec::new(),
            unsupported: Vec::new(),
            references: Vec::new(),
            stack: Vec::new(),
            included: Vec::new(),
        }
    }

    pub(super) fn report(
        &mut self,
        file: &Path,
        at: &Token,
        item: String,
        feature: &str,
    ) -> Result<(), RayError> {
        let report = Unsupported {
            file: file.to_path_buf(),
            line: at.line,
            column: at.column,
            item,
            feature: feature.to_string(),
        };
        if self.options.strict {
            return Err(error(
                file,
                at,
                format!("{}: {} (--strict)", report.item, report.feature),
            ));
        }
        self.unsupported.push(report);
        Ok(())
    }

    pub(super) fn count(
        &self,
        file: &Path,
        d: &Directive,
        want: &[usize],
        what: &str,
    ) -> Result<(), RayError> {
        if want.contains(&d.numbers.len()) {
            return Ok(());
        }
        let want: Vec<String> = want.iter().map(|n| n.to_string()).collect();
        Err(error(
            file,
            d.numbers_at,
            format!(
                "{}: expected {} numbers ({what}), got {}",
                d.label(),
                want.join(" or "),
                d.numbers.len()
            ),
        ))
    }

    /// Reads one file whose objects are placed by `base`.
    pub(super) fn file(&mut self, text: &str, file: &Path, base: DAffine3) -> Result<(), RayError> {
        let tokens = lex::tokens(text).map_err(|(line, column)| RayError {
            file: file.to_path_buf(),
            line: Some(line),
            column: Some(column),
            message: "this /* comment is never closed".into(),
        })?;
        let directives = directives(&tokens, file)?;
        let Some((first, rest)) = directives.split_first() else {
            return Err(RayError {
                file: file.to_path_buf(),
                line: None,
                column: None,
                message: "the file has no #version line".into(),
            });
        };
        let version = version_of(file, first)?;
        let mut place = Placement {
            top: base,
            groups: Vec::new(),
        };
        for d in rest {
            for (t, x) in &d.malformed {
                let message = format!(
                    "{:?} is not a number, read as {x} (as the course's reader does)",
                    t.text
                );
                self.report(file, t, d.label(), &message)?;
            }
            if !self.directive(file, d, version, &mut place)? {
                break;
            }
        }
        if let Some((open, _)) = place.groups.last() {
            return Err(error(file, open, "this #group_begin has no #group_end"));
        }
        Ok(())
    }

    /// Reads one directive after `#version`; false at `#rayfile_end`.
    pub(super) fn directive<'t, 'a>(
        &mut self,
        file: &Path,
        d: &Directive<'t, 'a>,
        version: Version,
        place: &mut Placement<'t, 'a>,
    ) -> Result<bool, RayError> {
        let current = place.current();
        let name = d.name();
        match name {
            "#version" => return Err(error(file, d.token, "a second #version")),
            "#rayfile_end" => return Ok(false),
            "#camera" => self.camera(file, d)?,
            "#background" | "#ambient" => {
                self.count(file, d, &[3], "r g b")?;
                let c = v3(&d.numbers);
                if name == "#background" {
                    self.background = c;
                } else {
                    self.ambient = c;
                }
            }
            "#light_dir" | "#light_point" | "#light_spot" => self.light(file, d, current)?,
            "#material" => self.material(file, d)?,
            "#sphere" => self.sphere(file, d, current)?,
            "#triangle" => self.triangle(file, d, current)?,
            "#group_begin" => {
                let m = self.group_matrix(file, d, version, place.groups.len())?;
                place.groups.push((d.token, current * m));
            }
            "#group_end" => {
                if place.groups.pop().is_none() {
                    return Err(error(file, d.token, "#group_end without a #group_begin"));
                }
            }
            "#translate" | "#scale" | "#rotate" => {
                let m = self.transform(file, d)?;
                place.set(current * m);
            }
            "#rayfile_include" => self.include(file, d, current)?,
            "#box" | "#cone" | "#cylinder" | "#torus" => {
                let what = match name {
                    "#box" => "boxes",
                    "#cone" => "cones",
                    "#cylinder" => "cylinders",
                    _ => "tori",
                };
                self.report(
                    file,
                    d.token,
                    d.label(),
                    &format!("{what} are outside lumen's model (skipped)"),
                )?;
            }
            _ => self.report(file, d.token, d.label(), "unknown directive (skipped)")?,
        }
        Ok(true)
    }

    pub(super) fn finish(self, origin: &Path) -> Result<RayScene, RayError> {
        for r in &self.references {
            if !self.materials.iter().any(|(n, _)| *n == r.material) {
                return Err(RayError {
                    file: r.file.clone(),
                    line: Some(r.line),
                    column: Some(r.column),
                    message: format!("{}: material {:?} is not defined", r.item, r.material),
                });
            }
        }
        let camera = self.camera.ok_or_else(|| RayError {
            file: origin.to_path_buf(),
            line: None,
            column: None,
            message: "the file has no #camera".into(),
        })?;
        Ok(RayScene {
            scene: Scene {
                camera,
                background: self.background,
                ambient: self.ambient,
                materials: Materials(self.materials),
                lights: self.lights,
                objects: self.objects,
            },
            unsupported: self.unsupported,
            files: std::iter::once(origin.to_path_buf())
                .chain(self.included)
                .collect(),
        })
    }
}
