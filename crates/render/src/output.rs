//! Writing a [`Frame`] to disk: PNG (8-bit, clamped) or EXR (32-bit float, unclamped),
//! chosen by the file extension, and always atomically.
//!
//! The image is encoded in memory first, then written to a temporary file in the destination
//! folder and renamed over the destination: a failed or interrupted write never leaves a
//! truncated file and never destroys an earlier one.

use std::io::{Cursor, Write};
use std::path::{Path, PathBuf};

use image::{ImageBuffer, ImageFormat, Rgb};

use crate::frame::Frame;

/// The image formats lumen writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputFormat {
    /// 8-bit RGB PNG: `round(255 · clamp(x, 0, 1))` per channel, no gamma.
    Png,
    /// OpenEXR, linear 32-bit float RGB, the luminance exactly as computed.
    Exr,
}

impl OutputFormat {
    /// The format for a path, from its extension (`.png` or `.exr`, any case).
    pub fn from_path(path: &Path) -> Result<OutputFormat, OutputError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png") => Ok(OutputFormat::Png),
            Some("exr") => Ok(OutputFormat::Exr),
            _ => Err(OutputError::UnknownFormat(path.to_path_buf())),
        }
    }
}

/// Why an image could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The extension is neither `.png` nor `.exr`.
    #[error("{0}: unknown image format (use a .png or .exr file name)")]
    UnknownFormat(PathBuf),
    /// The folder to write into does not exist.
    #[error("{0}: the folder does not exist")]
    MissingFolder(PathBuf),
    /// What should be the folder to write into is a file.
    #[error("{0}: not a folder")]
    NotAFolder(PathBuf),
    /// Encoding failed.
    #[error("{path}: cannot encode the image: {source}")]
    Encode {
        /// Destination.
        path: PathBuf,
        /// The encoder's error.
        source: image::ImageError,
    },
    /// Writing or renaming failed (permissions, full disk, ...).
    #[error("{path}: cannot write: {source}")]
    Io {
        /// Destination.
        path: PathBuf,
        /// The system's error.
        source: std::io::Error,
    },
}

/// Encodes `frame` in the given format, in memory.
pub fn encode(frame: &Frame, format: OutputFormat) -> Result<Vec<u8>, image::ImageError> {
    let mut bytes = Cursor::new(Vec::new());
    match format {
        OutputFormat::Png => {
            let img: ImageBuffer<Rgb<u8>, _> =
                ImageBuffer::from_raw(frame.width, frame.height, frame.to_rgb8())
                    .ok_or_else(size_mismatch)?;
            img.write_to(&mut bytes, ImageFormat::Png)?;
        }
        OutputFormat::Exr => {
            let img: ImageBuffer<Rgb<f32>, _> =
                ImageBuffer::from_raw(frame.width, frame.height, frame.to_rgb32f())
                    .ok_or_else(size_mismatch)?;
            img.write_to(&mut bytes, ImageFormat::OpenExr)?;
        }
    }
    Ok(bytes.into_inner())
}

/// Encodes 8-bit RGB bytes (such as a debug overlay) as PNG, in memory.
pub fn encode_rgb8(width: u32, height: u32, rgb: Vec<u8>) -> Result<Vec<u8>, image::ImageError> {
    let img: ImageBuffer<Rgb<u8>, _> =
        ImageBuffer::from_raw(width, height, rgb).ok_or_else(size_mismatch)?;
    let mut bytes = Cursor::new(Vec::new());
    img.write_to(&mut bytes, ImageFormat::Png)?;
    Ok(bytes.into_inner())
}

fn size_mismatch() -> image::ImageError {
    use image::error::{ParameterError, ParameterErrorKind};
    image::ImageError::Parameter(ParameterError::from_kind(
        ParameterErrorKind::DimensionMismatch,
    ))
}

/// Writes `frame` to `path` in the format its extension names, atomically.
pub fn write(frame: &Frame, path: &Path) -> Result<(), OutputError> {
    let format = OutputFormat::from_path(path)?;
    let bytes = encode(frame, format).map_err(|source| OutputError::Encode {
        path: path.to_path_buf(),
        source,
    })?;
    write_atomically(path, &bytes)
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let io = |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    };
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    if folder.exists() && !folder.is_dir() {
        return Err(OutputError::NotAFolder(folder.to_path_buf()));
    }
    if !folder.is_dir() {
        return Err(OutputError::MissingFolder(folder.to_path_buf()));
    }
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
    let prefix = format!(".{}.", name.unwrap_or_default());
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    // Temporary files are private (0600) by default; the image should get the usual
    // permissions of a new file (0666 less the umask), as a plain create would give it.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let mut tmp = builder.tempfile_in(folder).map_err(io)?;
    tmp.write_all(bytes).map_err(io)?;
    tmp.as_file().sync_all().map_err(io)?;
    // On error the temporary file is removed when `tmp` drops; the destination is untouched.
    tmp.persist(path).map_err(|e| io(e.error))?;
    Ok(())
}
