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

/// The bytes of the file at `path`, if it has at most `limit` bytes.
///
/// The size is checked from the metadata first and again while reading, so a file that
/// grows, or a device such as `/dev/zero`, cannot make the read exceed the limit.
pub(crate) fn read_limited(path: &Path, limit: u64) -> Result<Vec<u8>, ReadError> {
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
    #[cfg(unix)]
    if meta.is_file() && capacity >= PARALLEL_READ {
        if let Some(bytes) = read_in_parts(&file, capacity).map_err(ReadError::Io)? {
            return Ok(bytes);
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
    Ok(bytes)
}

/// Files of at least this many bytes are read in parallel parts.
#[cfg(unix)]
const PARALLEL_READ: usize = 16 << 20;

/// Bytes per part of a parallel read.
#[cfg(unix)]
const PART: usize = 4 << 20;

/// The `len` bytes of `file`, read in parts on rayon's threads (copying a large file out of
/// the page cache, and faulting in the pages it goes to, is otherwise one core's work: 50 ms
/// for a 77 MB mesh). `None` when the file no longer has exactly `len` bytes, which the
/// caller's sequential read then handles with its limit checks.
#[cfg(unix)]
fn read_in_parts(file: &File, len: usize) -> io::Result<Option<Vec<u8>>> {
    use rayon::prelude::*;
    use std::os::unix::fs::FileExt;
    let mut bytes = vec![0u8; len];
    // Untouched yet (fresh zero pages): the parallel read faults them in as huge pages.
    lumen_pages::advise(&mut bytes);
    let read = bytes
        .par_chunks_mut(PART)
        .enumerate()
        .try_for_each(|(k, part)| file.read_exact_at(part, (k * PART) as u64));
    match read {
        Ok(()) => {}
        // Shorter than its metadata said: it changed while being read.
        Err(e) if e.kind() == io::ErrorKind::UnexpectedEof => return Ok(None),
        Err(e) => return Err(e),
    }
    let mut more = [0u8; 1];
    if file.read_at(&mut more, len as u64)? != 0 {
        // It grew.
        return Ok(None);
    }
    Ok(Some(bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file above the parallel-read size comes back byte for byte, as `std::fs::read`
    /// gives it, and the size limit still holds.
    #[test]
    fn large_file_read_in_parts_is_the_file() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("big.obj");
        // Not a multiple of the part size, and every byte depends on its offset.
        let len = (17 << 20) + 12_345;
        let data: Vec<u8> = (0..len)
            .map(|i: usize| (i % 251) as u8 ^ (i >> 20) as u8)
            .collect();
        std::fs::write(&path, &data).expect("write");
        let read = read_limited(&path, u64::MAX).expect("read");
        assert_eq!(read.len(), data.len());
        assert!(read == data, "the bytes differ");
        assert!(matches!(
            read_limited(&path, len as u64 - 1),
            Err(ReadError::TooLarge { .. })
        ));
    }
}
