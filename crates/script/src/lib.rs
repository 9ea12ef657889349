#![doc = include_str!("../README.md")]
//!
//! # Design
//!
//! Scenes written as [Rhai](https://rhai.rs) scripts: loops, functions and arithmetic, no
//! compile step.
//!
//! A script calls a small API that mirrors the RON scene format (`docs/scripting.md` in the
//! repository documents it with a complete example): `camera(#{...})`, `background([r, g, b])`,
//! `ambient([r, g, b])`, `material(name, #{...})`, `directional(#{...})`, `point(#{...})`,
//! `spot(#{...})`, `sphere(#{...})`, `plane(#{...})`, `triangle(#{...})` and `mesh(#{...})`.
//! Map keys are the RON field names; unknown keys are errors. The result is a
//! [`lumen_scene::format::Scene`], checked by [`lumen_scene::check`] like any file.
//!
//! Parameters ([`Params`], the command line's `-D name=value`) become script constants, and
//! `frame` is always defined (0 unless animating). Every script runs under [`Limits`]:
//! a script that loops forever or allocates without bound stops with a [`ScriptError`]
//! naming the line and column, never a hang.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

use std::cell::RefCell;
use std::fmt;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::rc::Rc;

use lumen_scene::format::{Camera, Light, Material, Materials, Object, Scene, Triple};
use rhai::{Array, Dynamic, Engine, EvalAltResult, Map, NativeCallContext, Position, Scope};

mod convert;

use convert::Fields;

/// Largest script file [`load`] reads, in bytes (1 MiB).
pub const MAX_SCRIPT_BYTES: u64 = 1 << 20;

/// The limits every script runs under.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Most operations (roughly: expressions evaluated) before the script is stopped.
    pub max_operations: u64,
    /// Longest string, in bytes.
    pub max_string_size: usize,
    /// Longest array.
    pub max_array_size: usize,
    /// Largest object map.
    pub max_map_size: usize,
    /// Deepest function call nesting.
    pub max_call_levels: usize,
    /// Most lights, objects and materials a script may add, all together.
    pub max_items: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_operations: 50_000_000,
            max_string_size: 1 << 20,
            max_array_size: 1_000_000,
            max_map_size: 10_000,
            max_call_levels: 64,
            max_items: 1_000_000,
        }
    }
}

/// Why a script gave no scene: `file:line:column: message`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub struct ScriptError {
    /// The script file.
    pub file: PathBuf,
    /// Line of the problem (1-based), when known.
    pub line: Option<usize>,
    /// Column of the problem (1-based), when known.
    pub column: Option<usize>,
    /// What went wrong.
    pub message: String,
}

impl fmt::Display for ScriptError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(column) = self.column {
                write!(f, ":{column}")?;
            }
        }
        write!(f, ": {}", self.message)
    }
}

impl ScriptError {
    fn new(file: &Path, position: Position, message: impl Into<String>) -> Self {
        ScriptError {
            file: file.to_path_buf(),
            line: position.line(),
            column: position.position(),
            message: message.into(),
        }
    }
}

/// Why a `-D name=value` parameter was refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ParamError {
    /// There is no `=`.
    #[error("parameter {0:?} is not of the form name=value")]
    Form(String),
    /// The name is not a Rhai identifier.
    #[error(
        "parameter name {0:?} is not an identifier (letters, digits, _; not starting with a digit)"
    )]
    Name(String),
}

/// Values passed into a script as constants: `name=value`, where `value` reads as an
/// integer, a float, `true`/`false`, or else a string.
#[derive(Clone, Debug, Default)]
pub struct Params(Vec<(String, Dynamic)>);

impl Params {
    /// Parses `name=value` pairs; a later pair overrides an earlier one of the same name.
    pub fn parse<S: AsRef<str>>(pairs: &[S]) -> Result<Self, ParamError> {
        let mut out = Params::default();
        for pair in pairs {
            let pair = pair.as_ref();
            let (name, value) = pair
                .split_once('=')
                .ok_or_else(|| ParamError::Form(pair.to_string()))?;
            let name = name.trim();
            let identifier = name
                .chars()
                .next()
                .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
                && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
            if !identifier {
                return Err(ParamError::Name(name.to_string()));
            }
            out.set(name, parse_value(value.trim()));
        }
        Ok(out)
    }

    /// Sets `name` to `value`, replacing an earlier value of that name.
    pub fn set(&mut self, name: &str, value: impl Into<Dynamic>) {
        self.0.retain(|(n, _)| n != name);
        self.0.push((name.to_string(), value.into()));
    }

    /// True if `name` was given.
    pub fn contains(&self, name: &str) -> bool {
        self.0.iter().any(|(n, _)| n == name)
    }
}

fn parse_value(value: &str) -> Dynamic {
    if let Ok(i) = value.parse::<i64>() {
        Dynamic::from_int(i)
    } else if let Ok(x) = value.parse::<f64>() {
        Dynamic::from_float(x)
    } else if let Ok(b) = value.parse::<bool>() {
        Dynamic::from_bool(b)
    } else {
        Dynamic::from(value.to_string())
    }
}

/// Reads the script at `path` (at most [`MAX_SCRIPT_BYTES`]) and runs it.
pub fn load(path: &Path, params: &Params, frame: i64) -> Result<Scene, ScriptError> {
    let none = Position::NONE;
    let file = std::fs::File::open(path)
        .map_err(|e| ScriptError::new(path, none, format!("cannot read the file: {e}")))?;
    let mut bytes = Vec::new();
    file.take(MAX_SCRIPT_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| ScriptError::new(path, none, format!("cannot read the file: {e}")))?;
    if bytes.len() as u64 > MAX_SCRIPT_BYTES {
        let message = format!("the script is larger than the limit of {MAX_SCRIPT_BYTES} bytes");
        return Err(ScriptError::new(path, none, message));
    }
    let text = String::from_utf8(bytes)
        .map_err(|_| ScriptError::new(path, none, "the file is not UTF-8 text"))?;
    run(&text, path, params, frame)
}

/// Runs `source` (named `origin` in messages) with the default [`Limits`].
pub fn run(source: &str, origin: &Path, params: &Params, frame: i64) -> Result<Scene, ScriptError> {
    run_with_limits(source, origin, params, frame, Limits::default())
}

/// Runs `source` under `limits`; `frame` is the script's `frame` constant.
pub fn run_with_limits(
    source: &str,
    origin: &Path,
    params: &Params,
    frame: i64,
    limits: Limits,
) -> Result<Scene, ScriptError> {
    let state = Rc::new(RefCell::new(State::new(limits.max_items)));
    let engine = engine(&state, limits);
    let mut scope = Scope::new();
    if !params.contains("frame") {
        scope.push_constant("frame", frame);
    }
    for (name, value) in &params.0 {
        scope.push_constant(name.as_str(), value.clone());
    }
    let ast = engine
        .compile_with_scope(&scope, source)
        .map_err(|e| ScriptError::new(origin, e.position(), e.err_type().to_string()))?;
    engine
        .run_ast_with_scope(&mut scope, &ast)
        .map_err(|e| runtime_error(origin, *e, limits))?;
    drop(engine);
    let state = Rc::try_unwrap(state)
        .map(RefCell::into_inner)
        .unwrap_or_else(|rc| rc.borrow().clone());
    let camera = state.camera.ok_or_else(|| {
        ScriptError::new(
            origin,
            Position::NONE,
            "the script sets no camera: call camera(#{ eye: .., look_at: .., fov_y: .., width: .., height: .. })",
        )
    })?;
    Ok(Scene {
        camera,
        background: state.background,
        ambient: state.ambient,
        materials: Materials(state.materials),
        lights: state.lights,
        objects: state.objects,
    })
}

/// The innermost error of a chain of function calls, with its position and the calls.
fn runtime_error(origin: &Path, e: EvalAltResult, limits: Limits) -> ScriptError {
    let mut e = e;
    let mut position = e.position();
    let mut calls = Vec::new();
    while let EvalAltResult::ErrorInFunctionCall(name, _, inner, _) = e {
        calls.push(name);
        e = *inner;
        if !e.position().is_none() {
            position = e.position();
        }
    }
    let mut message = match e {
        EvalAltResult::ErrorTooManyOperations(_) => format!(
            "the script was stopped after {} operations (an endless loop?)",
            limits.max_operations
        ),
        EvalAltResult::ErrorDataTooLarge(ref what, _) => format!(
            "{what} exceeds the script's size limit (strings {} bytes, arrays {} items, maps {} items)",
            limits.max_string_size, limits.max_array_size, limits.max_map_size
        ),
        EvalAltResult::ErrorStackOverflow(_) => format!(
            "functions call each other more than {} levels deep (endless recursion?)",
            limits.max_call_levels
        ),
        EvalAltResult::ErrorRuntime(ref value, _) => value.to_string(),
        mut other => {
            other.clear_position();
            other.to_string()
        }
    };
    for name in calls {
        message.push_str(&format!(" (in function '{name}')"));
    }
    ScriptError::new(origin, position, message)
}

/// What the script has added so far.
#[derive(Clone, Debug)]
struct State {
    camera: Option<Camera>,
    background: Triple,
    ambient: Triple,
    materials: Vec<(String, Material)>,
    lights: Vec<Light>,
    objects: Vec<Object>,
    room: usize,
}

impl State {
    fn new(max_items: usize) -> Self {
        State {
            camera: None,
            background: (0.0, 0.0, 0.0),
            ambient: (0.0, 0.0, 0.0),
            materials: Vec::new(),
            lights: Vec::new(),
            objects: Vec::new(),
            room: max_items,
        }
    }

    fn take_room(&mut self, limit: usize) -> Result<(), String> {
        self.room = self.room.checked_sub(1).ok_or_else(|| {
            format!("the script adds more than {limit} lights, objects and materials")
        })?;
        Ok(())
    }
}

type Outcome = Result<(), Box<EvalAltResult>>;

fn fail(ctx: &NativeCallContext, message: String) -> Box<EvalAltResult> {
    Box::new(EvalAltResult::ErrorRuntime(
        message.into(),
        ctx.call_position(),
    ))
}

fn engine(state: &Rc<RefCell<State>>, limits: Limits) -> Engine {
    let mut engine = Engine::new();
    engine
        .set_max_operations(limits.max_operations)
        .set_max_string_size(limits.max_string_size)
        .set_max_array_size(limits.max_array_size)
        .set_max_map_size(limits.max_map_size)
        .set_max_call_levels(limits.max_call_levels)
        .set_max_expr_depths(64, 64)
        .set_max_modules(0);
    // No `print` output or `import` of files from a scene script.
    engine.on_print(|_| {}).on_debug(|_, _, _| {});

    let max = limits.max_items;
    let s = Rc::clone(state);
    engine.register_fn(
        "camera",
        move |ctx: NativeCallContext, map: Map| -> Outcome {
            let camera = camera(map).map_err(|m| fail(&ctx, format!("camera: {m}")))?;
            s.borrow_mut().camera = Some(camera);
            Ok(())
        },
    );
    let s = Rc::clone(state);
    engine.register_fn(
        "background",
        move |ctx: NativeCallContext, c: Array| -> Outcome {
            let c = convert::triple(&Dynamic::from_array(c))
                .map_err(|m| fail(&ctx, format!("background: {m}")))?;
            s.borrow_mut().background = c;
            Ok(())
        },
    );
    let s = Rc::clone(state);
    engine.register_fn(
        "ambient",
        move |ctx: NativeCallContext, c: Array| -> Outcome {
            let c = convert::triple(&Dynamic::from_array(c))
                .map_err(|m| fail(&ctx, format!("ambient: {m}")))?;
            s.borrow_mut().ambient = c;
            Ok(())
        },
    );
    let s = Rc::clone(state);
    engine.register_fn(
        "material",
        move |ctx: NativeCallContext, name: &str, map: Map| -> Outcome {
            let m = material(map).map_err(|m| fail(&ctx, format!("material {name:?}: {m}")))?;
            let mut s = s.borrow_mut();
            s.take_room(max).map_err(|m| fail(&ctx, m))?;
            s.materials.push((name.to_string(), m));
            Ok(())
        },
    );
    for kind in ["directional", "point", "spot"] {
        let s = Rc::clone(state);
        engine.register_fn(kind, move |ctx: NativeCallContext, map: Map| -> Outcome {
            let l = light(kind, map).map_err(|m| fail(&ctx, format!("{kind}: {m}")))?;
            let mut s = s.borrow_mut();
            s.take_room(max).map_err(|m| fail(&ctx, m))?;
            s.lights.push(l);
            Ok(())
        });
    }
    for kind in ["sphere", "plane", "triangle", "mesh"] {
        let s = Rc::clone(state);
        engine.register_fn(kind, move |ctx: NativeCallContext, map: Map| -> Outcome {
            let o = object(kind, map).map_err(|m| fail(&ctx, format!("{kind}: {m}")))?;
            let mut s = s.borrow_mut();
            s.take_room(max).map_err(|m| fail(&ctx, m))?;
            s.objects.push(o);
            Ok(())
        });
    }
    engine
}

fn camera(map: Map) -> Result<Camera, String> {
    let mut f = Fields::new(map);
    let camera = Camera {
        eye: f.triple("eye")?,
        look_at: f.triple("look_at")?,
        up: f.triple_or("up", (0.0, 1.0, 0.0))?,
        fov_y: f.number("fov_y")?,
        width: f.pixels("width")?,
        height: f.pixels("height")?,
    };
    f.finish()?;
    Ok(camera)
}

fn material(map: Map) -> Result<Material, String> {
    let mut f = Fields::new(map);
    let zero = (0.0, 0.0, 0.0);
    let m = Material {
        emission: f.triple_or("emission", zero)?,
        ambient: f.triple_or("ambient", zero)?,
        diffuse: f.triple_or("diffuse", zero)?,
        specular: f.triple_or("specular", zero)?,
        k_spec: f.number_or("k_spec", 0.0)?,
        k_trans: f.number_or("k_trans", 0.0)?,
    };
    f.finish()?;
    Ok(m)
}

fn light(kind: &str, map: Map) -> Result<Light, String> {
    let mut f = Fields::new(map);
    let name = f.string_opt("name")?;
    let one = (1.0, 0.0, 0.0);
    let l = match kind {
        "directional" => Light::Directional {
            name,
            direction: f.triple("direction")?,
            color: f.triple("color")?,
        },
        "point" => Light::Point {
            name,
            position: f.triple("position")?,
            color: f.triple("color")?,
            attenuation: f.triple_or("attenuation", one)?,
        },
        _ => Light::Spot {
            name,
            position: f.triple("position")?,
            direction: f.triple("direction")?,
            color: f.triple("color")?,
            attenuation: f.triple_or("attenuation", one)?,
            cutoff: f.number("cutoff")?,
            drop_off: f.number_or("drop_off", 0.0)?,
        },
    };
    f.finish()?;
    Ok(l)
}

fn object(kind: &str, map: Map) -> Result<Object, String> {
    let mut f = Fields::new(map);
    let name = f.string_opt("name")?;
    let material = f.string("material")?;
    let matrix = f.matrix("matrix")?;
    let o = match kind {
        "sphere" => Object::Sphere {
            name,
            center: f.triple("center")?,
            radius: f.number("radius")?,
            material,
            matrix,
        },
        "plane" => Object::Plane {
            name,
            point: f.triple("point")?,
            normal: f.triple("normal")?,
            material,
            matrix,
        },
        "triangle" => Object::Triangle {
            name,
            a: f.triple("a")?,
            b: f.triple("b")?,
            c: f.triple("c")?,
            material,
            matrix,
        },
        _ => Object::Mesh {
            name,
            path: f.string("path")?,
            data: None,
            material,
            transform: f.transform("transform")?,
            matrix,
        },
    };
    f.finish()?;
    Ok(o)
}
