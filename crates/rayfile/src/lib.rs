//! The course's `.ray` scene format, read into lumen's scene format.
//!
//! [`load`] and [`parse`] turn a `.ray` file (both the `HMCCS155FALL2002` and
//! `HMCCS155FALL2005` versions) into a [`lumen_scene::format::Scene`] — the value a RON file
//! is read into, so [`lumen_scene::check`] validates it and [`lumen_scene::format::to_string`]
//! saves it as RON — plus a list of [`Unsupported`] reports: what the file uses that lies
//! outside lumen's model (textures, bump maps, refraction, boxes, cones, cylinders, tori,
//! unknown directives). The rest still converts; with [`Options::strict`] the first report
//! is an error instead. Every error names the file, line and column.
//!
//! The format, directive by directive (numbers are whitespace-separated; `//` and `/* */`
//! are comments; the flags before `--` are optional where the course's files omit them):
//!
//! | directive | numbers | becomes |
//! |---|---|---|
//! | `#version HMCCS155FALL2002` / `...FALL2005` | | must come first |
//! | `#camera` | position, facing, up, half height angle | `eye`, `look_at = eye + facing`, `up`, `fov_y = 2 · angle`; 640x480 |
//! | `#background` / `#ambient` | r g b | `background` / `ambient` |
//! | `#light_dir -n N --` | colour, direction | `Directional` |
//! | `#light_point -n N --` | colour, position, ca la ga | `Point` (negative coefficients read as 0, all 0 as `(1, 0, 0)`) |
//! | `#light_spot -n N --` | colour, position, direction, ca la ga, cutoff, drop-off | `Spot` |
//! | `#material -n N --` | ambient, diffuse, specular, emissive, kspec, ktrans, refraction index | a material (`k_spec` clamped to 0..1, `k_trans` to 0..1; refraction reported) |
//! | `#sphere -n N -m M --` | centre, radius | `Sphere` |
//! | `#triangle -n N -m M --` | three vertices (with `-t`, each followed by a texture coordinate) | `Triangle` |
//! | `#group_begin -n N --` ... `#group_end` | 2002: 16 numbers, a 4x4 matrix row by row | nested transforms |
//! | `#translate x y z`, `#rotate deg ax ay az`, `#scale sx sy sz` | | 2005: multiply the group's matrix on the right, in order |
//! | `#rayfile_include -n N -f FILE` | | FILE (relative to the including file) under the current transform |
//! | `#rayfile_end` | | the rest of the file is ignored |
//!
//! Objects are placed by the product of the enclosing groups' matrices: triangles (and
//! spheres under a rotation, translation and uniform scale) are transformed here; a sphere
//! under any other affine map keeps a `matrix` and renders as an ellipsoid.
//!
//! ```
//! use std::path::Path;
//! use lumen_rayfile::{parse, Options};
//!
//! let text = "#version HMCCS155FALL2005
//! #camera 0 0 0  0 0 -1  0 1 0  30
//! #material -n white -t stripes.bmp --
//!     0 0 0  1 1 1  0 0 0  0 0 0  0 0  1
//! #group_begin -n g --
//! #translate 0 0 -5
//! #scale 2 1 1
//! #sphere -m white -- 0 0 0 1
//! #group_end
//! #box -n b -m white -- 0 0 0 1 1 1
//! #rayfile_end";
//! let ray = parse(text, Path::new("x.ray"), Options::default())?;
//! assert_eq!(ray.scene.camera.fov_y, 60.0);
//! assert_eq!(ray.scene.objects.len(), 1);
//! assert_eq!(ray.unsupported.len(), 2); // the texture, the box
//! assert_eq!(ray.unsupported[1].to_string(), "x.ray:10:1: #box \"b\": boxes are outside lumen's model (skipped)");
//! lumen_scene::check(&ray.scene, Path::new("x.ray")).expect("a valid scene");
//!
//! let strict = parse(text, Path::new("x.ray"), Options { strict: true });
//! assert!(strict.unwrap_err().to_string().starts_with("x.ray:3:20: "));
//! # Ok::<(), lumen_rayfile::RayError>(())
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

use std::fmt;
use std::io::Read;
use std::path::{Path, PathBuf};

use glam::{DAffine3, DMat3, DVec3};
use lumen_scene::format::{Camera, Light, Material, Materials, Matrix, Object, Scene, Triple};

mod lex;

use lex::Token;

/// Largest `.ray` file read, in bytes (64 MiB).
pub const MAX_RAY_BYTES: u64 = 64 << 20;

/// Deepest nesting of `#rayfile_include`.
pub const MAX_INCLUDE_DEPTH: usize = 32;

/// Deepest nesting of groups.
pub const MAX_GROUP_DEPTH: usize = 1000;

/// The image size `.ray` scenes get (the format has none).
pub const DEFAULT_SIZE: (u32, u32) = (640, 480);

/// How to read a file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Options {
    /// Make the first unsupported feature an error instead of a report.
    pub strict: bool,
}

/// A `.ray` file read into lumen's format, with what was left out.
#[derive(Clone, Debug, PartialEq)]
pub struct RayScene {
    /// The scene (not yet checked: see [`lumen_scene::check`]).
    pub scene: Scene,
    /// The features outside lumen's model, one report per object or material.
    pub unsupported: Vec<Unsupported>,
    /// Every file read: the scene file, then each `#rayfile_include` in reading order (once
    /// each), for watchers.
    pub files: Vec<PathBuf>,
}

/// One feature outside lumen's model: `file:line:col: #box "b": boxes are ... (skipped)`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Unsupported {
    /// The file it is in.
    pub file: PathBuf,
    /// Line of the directive or flag.
    pub line: usize,
    /// Column of the directive or flag.
    pub column: usize,
    /// The directive and name it belongs to, `#sphere "ball"`.
    pub item: String,
    /// What is not supported and what was done instead.
    pub feature: String,
}

impl fmt::Display for Unsupported {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: {}: {}",
            self.file.display(),
            self.line,
            self.column,
            self.item,
            self.feature
        )
    }
}

/// Why a file could not be read: `file:line:col: message`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub struct RayError {
    /// The file.
    pub file: PathBuf,
    /// Line, when known.
    pub line: Option<usize>,
    /// Column, when known.
    pub column: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for RayError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let (Some(line), Some(column)) = (self.line, self.column) {
            write!(f, ":{line}:{column}")?;
        }
        write!(f, ": {}", self.message)
    }
}

/// Reads the file at `path` and every file it includes.
pub fn load(path: &Path, options: Options) -> Result<RayScene, RayError> {
    let text = read(path, None)?;
    let mut reader = Reader::new(options);
    reader.stack.push(identity_of(path));
    reader.file(&text, path, DAffine3::IDENTITY)?;
    reader.finish(path)
}

/// Reads `.ray` text; `origin` names it in messages, and includes are found relative to
/// its folder.
pub fn parse(text: &str, origin: &Path, options: Options) -> Result<RayScene, RayError> {
    let mut reader = Reader::new(options);
    reader.stack.push(identity_of(origin));
    reader.file(text, origin, DAffine3::IDENTITY)?;
    reader.finish(origin)
}

fn identity_of(path: &Path) -> PathBuf {
    path.canonicalize().unwrap_or_else(|_| path.to_path_buf())
}

fn read(path: &Path, at: Option<(&Path, &Token)>) -> Result<String, RayError> {
    let fail = |message: String| match at {
        Some((file, t)) => error(file, t, message),
        None => RayError {
            file: path.to_path_buf(),
            line: None,
            column: None,
            message,
        },
    };
    let shown = path.display();
    // Look before opening: opening a FIFO blocks, and a device never ends.
    let meta = std::fs::metadata(path).map_err(|e| fail(format!("cannot read {shown}: {e}")))?;
    if meta.is_dir() {
        return Err(fail(format!("{shown} is a directory, not a file")));
    }
    if !meta.is_file() {
        return Err(fail(format!("{shown} is not a regular file")));
    }
    let file = std::fs::File::open(path).map_err(|e| fail(format!("cannot read {shown}: {e}")))?;
    let mut bytes = Vec::new();
    file.take(MAX_RAY_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| fail(format!("cannot read {shown}: {e}")))?;
    if bytes.len() as u64 > MAX_RAY_BYTES {
        return Err(fail(format!(
            "{shown} is larger than the limit of {MAX_RAY_BYTES} bytes"
        )));
    }
    String::from_utf8(bytes).map_err(|_| fail(format!("{shown} is not UTF-8 text")))
}

fn error(file: &Path, t: &Token, message: impl Into<String>) -> RayError {
    RayError {
        file: file.to_path_buf(),
        line: Some(t.line),
        column: Some(t.column),
        message: message.into(),
    }
}

/// A material reference to check once every material is known.
struct Reference {
    file: PathBuf,
    line: usize,
    column: usize,
    item: String,
    material: String,
}

struct Reader {
    options: Options,
    camera: Option<Camera>,
    background: Triple,
    ambient: Triple,
    materials: Vec<(String, Material)>,
    lights: Vec<Light>,
    objects: Vec<Object>,
    unsupported: Vec<Unsupported>,
    references: Vec<Reference>,
    /// The files being read, outermost first, for include cycles.
    stack: Vec<PathBuf>,
    /// The included files read so far (as joined, not canonical), each once.
    included: Vec<PathBuf>,
}

/// One directive with its flags and numbers.
struct Directive<'t, 'a> {
    token: &'t Token<'a>,
    flags: Vec<(&'t Token<'a>, Option<&'t Token<'a>>)>,
    numbers: Vec<f64>,
    /// Where the numbers start (for count messages).
    numbers_at: &'t Token<'a>,
    /// Words read as the number they start with (`1s.0` as 1).
    malformed: Vec<(&'t Token<'a>, f64)>,
}

impl Directive<'_, '_> {
    fn name(&self) -> &str {
        self.token.text
    }

    fn flag(&self, flag: &str) -> Option<&str> {
        self.flags
            .iter()
            .find(|(f, _)| f.text == flag)
            .and_then(|(_, v)| v.map(|v| v.text))
    }

    fn has(&self, flag: &str) -> Option<&Token<'_>> {
        self.flags
            .iter()
            .find(|(f, _)| f.text == flag)
            .map(|(f, _)| *f)
    }

    fn label(&self) -> String {
        match self.flag("-n") {
            Some(n) => format!("{} {n:?}", self.name()),
            None => self.name().to_string(),
        }
    }
}

/// The longest prefix of `word` that is a finite number, as C's `atof` reads it (`None`
/// unless the word starts like a number).
fn leading_number(word: &str) -> Option<f64> {
    if !word.starts_with(|c: char| c.is_ascii_digit() || "+-.".contains(c)) {
        return None;
    }
    (1..word.len())
        .rev()
        .filter_map(|end| word.get(..end))
        .find_map(|prefix| prefix.parse::<f64>().ok().filter(|x| x.is_finite()))
}

fn is_number(t: &str) -> bool {
    t.parse::<f64>().is_ok()
}

/// Groups the tokens into directives.
fn directives<'t, 'a>(
    tokens: &'t [Token<'a>],
    file: &Path,
) -> Result<Vec<Directive<'t, 'a>>, RayError> {
    // Nothing after `#rayfile_end` is read.
    let tokens = match tokens.iter().position(|t| t.text == "#rayfile_end") {
        Some(end) => &tokens[..end],
        None => tokens,
    };
    let mut out = Vec::new();
    let mut i = 0;
    while i < tokens.len() {
        let token = &tokens[i];
        if !token.text.starts_with('#') {
            return Err(error(
                file,
                token,
                format!("expected a directive (#...), got {:?}", token.text),
            ));
        }
        let end = tokens[i + 1..]
            .iter()
            .position(|t| t.text.starts_with('#'))
            .map_or(tokens.len(), |p| i + 1 + p);
        let body = &tokens[i + 1..end];
        if token.text == "#version" {
            out.push(Directive {
                token,
                flags: body.first().map(|v| (v, None)).into_iter().collect(),
                numbers: Vec::new(),
                numbers_at: token,
                malformed: Vec::new(),
            });
            i = end;
            continue;
        }
        let (flag_part, number_part) = match body.iter().position(|t| t.text == "--") {
            Some(dd) => (&body[..dd], &body[dd + 1..]),
            None => {
                let first = body
                    .iter()
                    .position(|t| is_number(t.text))
                    .unwrap_or(body.len());
                (&body[..first], &body[first..])
            }
        };
        let mut flags = Vec::new();
        let mut k = 0;
        while k < flag_part.len() {
            let f = &flag_part[k];
            if !f.text.starts_with('-') {
                return Err(error(
                    file,
                    f,
                    format!(
                        "{}: expected a flag (-n, -m, ...), got {:?}",
                        token.text, f.text
                    ),
                ));
            }
            let next = flag_part
                .get(k + 1)
                .filter(|v| !v.text.starts_with('-') || is_number(v.text));
            let takes = matches!(f.text, "-n" | "-m" | "-f");
            if takes && next.is_none() {
                return Err(error(
                    file,
                    f,
                    format!("{}: {} needs a value", token.text, f.text),
                ));
            }
            let value = if takes || matches!(f.text, "-t" | "-u") {
                next
            } else {
                None
            };
            k += 1 + usize::from(value.is_some());
            flags.push((f, value));
        }
        let mut numbers = Vec::with_capacity(number_part.len());
        let mut malformed = Vec::new();
        for t in number_part {
            match t.text.parse::<f64>() {
                Ok(x) if x.is_finite() => numbers.push(x),
                // Like C's atof, as the course's reader: the longest number the word starts with.
                _ if leading_number(t.text).is_some() => {
                    let x = leading_number(t.text).unwrap_or(0.0);
                    numbers.push(x);
                    malformed.push((t, x));
                }
                _ => {
                    return Err(error(
                        file,
                        t,
                        format!("{}: expected a number, got {:?}", token.text, t.text),
                    ))
                }
            }
        }
        out.push(Directive {
            token,
            flags,
            numbers,
            numbers_at: number_part.first().unwrap_or(token),
            malformed,
        });
        i = end;
    }
    Ok(out)
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Version {
    Fall2002,
    Fall2005,
}

fn v3(n: &[f64]) -> Triple {
    (n[0], n[1], n[2])
}

fn vec(t: Triple) -> DVec3 {
    DVec3::new(t.0, t.1, t.2)
}

fn triple(v: DVec3) -> Triple {
    (v.x, v.y, v.z)
}

/// `Some(s)` if `m` is a rotation times the uniform scale `s > 0`.
fn similarity_scale(m: DMat3) -> Option<f64> {
    let (x, y, z) = (m.x_axis, m.y_axis, m.z_axis);
    let s = x.length();
    let tol = 1e-5 * s.max(f64::MIN_POSITIVE);
    let orthogonal =
        x.dot(y).abs() <= tol * s && x.dot(z).abs() <= tol * s && y.dot(z).abs() <= tol * s;
    let equal = (y.length() - s).abs() <= tol && (z.length() - s).abs() <= tol;
    (orthogonal && equal && s > 0.0 && m.determinant() > 0.0).then_some(s)
}

impl Reader {
    fn new(options: Options) -> Self {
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

    fn report(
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

    fn count(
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
    fn file(&mut self, text: &str, file: &Path, base: DAffine3) -> Result<(), RayError> {
        let tokens = lex::tokens(text).map_err(|(line, column)| RayError {
            file: file.to_path_buf(),
            line: Some(line),
            column: Some(column),
            message: "this /* comment is never closed".into(),
        })?;
        let directives = directives(&tokens, file)?;
        let mut version = None;
        // The open groups: where each began and the transform inside it.
        let mut groups: Vec<(&Token, DAffine3)> = Vec::new();
        let mut top = base;
        for d in &directives {
            let name = d.name();
            if version.is_none() {
                if name != "#version" {
                    return Err(error(
                        file,
                        d.token,
                        "the file must start with #version HMCCS155FALL2002 or HMCCS155FALL2005",
                    ));
                }
                version = Some(match d.flags.first().map(|(v, _)| v.text) {
                    Some("HMCCS155FALL2002") => Version::Fall2002,
                    Some("HMCCS155FALL2005") => Version::Fall2005,
                    Some(other) => {
                        return Err(error(
                            file,
                            d.flags[0].0,
                            format!(
                                "unknown version {other:?} (HMCCS155FALL2002 or HMCCS155FALL2005)"
                            ),
                        ))
                    }
                    None => return Err(error(file, d.token, "#version needs a version name")),
                });
                continue;
            }
            for (t, x) in &d.malformed {
                let message = format!(
                    "{:?} is not a number, read as {x} (as the course's reader does)",
                    t.text
                );
                self.report(file, t, d.label(), &message)?;
            }
            let current = groups.last().map_or(top, |(_, m)| *m);
            let set = |groups: &mut Vec<(&Token, DAffine3)>, top: &mut DAffine3, m: DAffine3| {
                match groups.last_mut() {
                    Some((_, g)) => *g = m,
                    None => *top = m,
                }
            };
            match name {
                "#version" => return Err(error(file, d.token, "a second #version")),
                "#rayfile_end" => break,
                "#camera" => {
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
                }
                "#background" | "#ambient" => {
                    self.count(file, d, &[3], "r g b")?;
                    let c = v3(&d.numbers);
                    if name == "#background" {
                        self.background = c;
                    } else {
                        self.ambient = c;
                    }
                }
                "#light_dir" => {
                    self.count(file, d, &[6], "colour, direction")?;
                    let dir = current.transform_vector3(vec(v3(&d.numbers[3..6])));
                    self.lights.push(Light::Directional {
                        name: d.flag("-n").map(str::to_string),
                        color: v3(&d.numbers[0..3]),
                        direction: triple(dir),
                    });
                }
                "#light_point" => {
                    self.count(file, d, &[9], "colour, position, attenuation")?;
                    let n = &d.numbers;
                    self.lights.push(Light::Point {
                        name: d.flag("-n").map(str::to_string),
                        color: v3(&n[0..3]),
                        position: triple(current.transform_point3(vec(v3(&n[3..6])))),
                        attenuation: attenuation(&n[6..9]),
                    });
                }
                "#light_spot" => {
                    self.count(
                        file,
                        d,
                        &[14],
                        "colour, position, direction, attenuation, cutoff, drop-off",
                    )?;
                    let n = &d.numbers;
                    self.lights.push(Light::Spot {
                        name: d.flag("-n").map(str::to_string),
                        color: v3(&n[0..3]),
                        position: triple(current.transform_point3(vec(v3(&n[3..6])))),
                        direction: triple(current.transform_vector3(vec(v3(&n[6..9])))),
                        attenuation: attenuation(&n[9..12]),
                        cutoff: n[12],
                        drop_off: n[13],
                    });
                }
                "#material" => self.material(file, d)?,
                "#sphere" => {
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
                }
                "#triangle" => {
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
                }
                "#group_begin" => {
                    if groups.len() >= MAX_GROUP_DEPTH {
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
                            let hint = if version == Some(Version::Fall2002) {
                                "16 numbers (a 4x4 matrix, row by row)"
                            } else {
                                "no numbers (#translate, #rotate, #scale follow) or 16 (a 4x4 matrix)"
                            };
                            self.count(file, d, &[16], hint)?;
                            DAffine3::IDENTITY
                        }
                    };
                    check_invertible(file, d, m)?;
                    groups.push((d.token, current * m));
                }
                "#group_end" => {
                    if groups.pop().is_none() {
                        return Err(error(file, d.token, "#group_end without a #group_begin"));
                    }
                }
                "#translate" | "#scale" | "#rotate" => {
                    let m = if name == "#rotate" {
                        self.count(file, d, &[4], "degrees, axis x y z")?;
                        let axis = vec(v3(&d.numbers[1..4]));
                        let axis = axis.try_normalize().ok_or_else(|| {
                            error(file, d.numbers_at, "#rotate: the axis must not be zero")
                        })?;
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
                    set(&mut groups, &mut top, current * m);
                }
                "#rayfile_include" => {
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
                }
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
        }
        if version.is_none() {
            return Err(RayError {
                file: file.to_path_buf(),
                line: None,
                column: None,
                message: "the file has no #version line".into(),
            });
        }
        if let Some((open, _)) = groups.last() {
            return Err(error(file, open, "this #group_begin has no #group_end"));
        }
        Ok(())
    }

    fn material(&mut self, file: &Path, d: &Directive) -> Result<(), RayError> {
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

    fn object_material(&mut self, file: &Path, d: &Directive) -> Result<String, RayError> {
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

    fn object_flags(&mut self, file: &Path, d: &Directive) -> Result<(), RayError> {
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

    fn finish(self, origin: &Path) -> Result<RayScene, RayError> {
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

/// Negative coefficients read as 0; all zero as constant 1.
fn attenuation(n: &[f64]) -> Triple {
    let a = (n[0].max(0.0), n[1].max(0.0), n[2].max(0.0));
    if a == (0.0, 0.0, 0.0) {
        (1.0, 0.0, 0.0)
    } else {
        a
    }
}

fn check_invertible(file: &Path, d: &Directive, m: DAffine3) -> Result<(), RayError> {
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
