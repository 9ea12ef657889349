//! The one error type of scene loading.

use std::fmt;
use std::path::{Path, PathBuf};

pub use crate::locate::Location;

/// What kind of problem a [`SceneError`] reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// The scene file could not be read.
    Io,
    /// A file, the image or the scene is larger than a limit.
    TooLarge,
    /// ron rejected the text: syntax, wrong type, unknown, missing or duplicate field.
    Syntax,
    /// A value is out of range, not finite, zero where it must not be, or names an
    /// undefined material.
    Invalid,
    /// A mesh file could not be read or is malformed.
    Mesh,
}

/// Why a scene was rejected: `file:line:col: what: problem`.
///
/// The message names the offending object, light, material or field, such as
/// `scenes/x.ron:12:19: objects[2] (Sphere "ball"): radius must be > 0, got -1`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}: {message}", Place(file, location))]
pub struct SceneError {
    /// What kind of problem it is.
    pub kind: ErrorKind,
    /// The scene file.
    pub file: PathBuf,
    /// Line and column in the scene file, when known.
    pub location: Option<Location>,
    /// What is wrong, starting with the field or object it is about.
    pub message: String,
}

impl SceneError {
    /// An error of `kind` in `file` at `location`.
    pub fn new(
        kind: ErrorKind,
        file: &Path,
        location: Option<Location>,
        message: impl Into<String>,
    ) -> Self {
        SceneError {
            kind,
            file: file.to_path_buf(),
            location,
            message: message.into(),
        }
    }

    /// The line of the problem, when known.
    pub fn line(&self) -> Option<usize> {
        self.location.map(|l| l.line)
    }
}

/// `file` or `file:line:col`.
struct Place<'a>(&'a Path, &'a Option<Location>);

impl fmt::Display for Place<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.1 {
            Some(at) => write!(f, "{}:{at}", self.0.display()),
            None => write!(f, "{}", self.0.display()),
        }
    }
}
