//! Reading whole files with a size limit checked before anything is allocated.

use std::fs::File;
use std::io::{self, Read};
use std::path::Path;

/// Why a file could not be read.
#[derive(Debug)]
pub(crate) enum ReadError {
    /// Opening or reading failed.
    Io(io::Error),
    /// The path names a directory.
    Directory,
    /// The file has more than `limit` bytes (`size` is what it has, or more).
    TooLarge { size: u64, limit: u64 },
}

impl std::fmt::Display for ReadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReadError::Io(e) => write!(f, "cannot read the file: {e}"),
            ReadError::Directory => f.write_str("is a directory, not a file"),
            ReadError::TooLarge { size, limit } => {
                write!(
                    f,
                    "the file has {size} bytes, more than the limit of {limit}"
                )
            }
        }
    }
}

/// A file's bytes: mapped from the page cache (large regular files) or read into memory.
#[derive(Debug)]
pub(crate) enum FileBytes {
    /// Mapped read-only: see [`lumen_pages::MappedFile`] for what that assumes.
    Mapped(lumen_pages::MappedFile),
    /// Read.
    Read(Vec<u8>),
}

impl std::ops::Deref for FileBytes {
    type Target = [u8];

    fn deref(&self) -> &[u8] {
        match self {
            FileBytes::Mapped(m) => m,
            FileBytes::Read(v) => v,
        }
    }
}

/// Regular files of at least this many bytes are mapped rather than read: below it, a read
/// costs little and a map's set-up and page faults would not pay.
const MAP_BYTES: u64 = 1 << 20;

/// The bytes of the file at `path`, if it has at most `limit` bytes.
///
/// The size is checked from the metadata first and again while reading, so a file that
/// grows, or a device such as `/dev/zero`, cannot make the read exceed the limit. A large
/// regular file is mapped, at the length its metadata gave (the checked one), instead of
/// copied into fresh memory; where mapping fails, it is read.
pub(crate) fn read_limited(path: &Path, limit: u64) -> Result<FileBytes, ReadError> {
    let file = File::open(path).map_err(ReadError::Io)?;
    let meta = file.metadata().map_err(ReadError::Io)?;
    if meta.is_dir() {
        return Err(ReadError::Directory);
    }
    if meta.len() > limit {
        return Err(ReadError::TooLarge {
            size: meta.len(),
            limit,
        });
    }
    let capacity = usize::try_from(meta.len()).unwrap_or(0);
    if meta.is_file() && meta.len() >= MAP_BYTES {
        if let Ok(map) = lumen_pages::MappedFile::new(&file, capacity) {
            return Ok(FileBytes::Mapped(map));
        }
    }
    let mut bytes = Vec::with_capacity(capacity);
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(ReadError::Io)?;
    let size = bytes.len() as u64;
    if size > limit {
        return Err(ReadError::TooLarge { size, limit });
    }
    Ok(FileBytes::Read(bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file above the map size comes back byte for byte, as `std::fs::read` gives it,
    /// mapped, and the size limit still holds; a small one is read.
    #[test]
    fn large_file_mapped_is_the_file() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("big.obj");
        // Not a multiple of the page size, and every byte depends on its offset.
        let len = (17 << 20) + 12_345;
        let data: Vec<u8> = (0..len)
            .map(|i: usize| (i % 251) as u8 ^ (i >> 20) as u8)
            .collect();
        std::fs::write(&path, &data).expect("write");
        let read = read_limited(&path, u64::MAX).expect("read");
        assert!(matches!(read, FileBytes::Mapped(_)));
        assert_eq!(read.len(), data.len());
        assert!(*read == data[..], "the bytes differ");
        assert!(matches!(
            read_limited(&path, len as u64 - 1),
            Err(ReadError::TooLarge { .. })
        ));
        let small = dir.path().join("small.obj");
        std::fs::write(&small, &data[..1000]).expect("write");
        let read = read_limited(&small, u64::MAX).expect("read");
        assert!(matches!(read, FileBytes::Read(_)));
        assert!(*read == data[..1000], "the bytes differ");
    }
}
