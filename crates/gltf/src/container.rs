//! The bytes of a glTF asset: the GLB container's JSON and BIN chunks, and each buffer's data
//! (the BIN chunk, a `data:` URI or a file beside the asset), every length checked before
//! anything is allocated for it.

use std::io::Read;
use std::path::{Path, PathBuf};

use crate::{ErrorKind, GltfError, MAX_GLTF_BYTES};

/// The JSON text and the BIN chunk of an asset (a `.gltf` file is all JSON).
pub(crate) struct Container<'a> {
    pub json: &'a [u8],
    pub bin: Option<&'a [u8]>,
}

/// The first four bytes of a GLB file.
pub(crate) const GLB_MAGIC: &[u8; 4] = b"glTF";
/// A GLB chunk's type: `JSON` and `BIN\0`, little-endian.
pub(crate) const CHUNK_JSON: u32 = 0x4E4F_534A;
pub(crate) const CHUNK_BIN: u32 = 0x004E_4942;

/// Splits `bytes` into its JSON and BIN parts: a GLB container when it starts with the GLB
/// magic, JSON text when it starts (after white space) with `{`, an error otherwise.
pub(crate) fn split<'a>(bytes: &'a [u8], file: &Path) -> Result<Container<'a>, GltfError> {
    let fail = |message: String| GltfError::new(ErrorKind::Container, file, message);
    if bytes.starts_with(GLB_MAGIC) {
        return split_glb(bytes, &fail);
    }
    let first = bytes.iter().find(|b| !b.is_ascii_whitespace());
    let bom = bytes.starts_with(&[0xEF, 0xBB, 0xBF]);
    if first == Some(&b'{') || bom {
        let json = if bom { &bytes[3..] } else { bytes };
        return Ok(Container { json, bin: None });
    }
    let head: String = bytes
        .iter()
        .take(4)
        .map(|&b| match b {
            b' '..=b'~' => (b as char).to_string(),
            _ => format!("\\x{b:02x}"),
        })
        .collect();
    Err(fail(format!(
        "neither a GLB file (it starts with `{head}`, not GLB's magic `glTF`) nor glTF JSON"
    )))
}

fn split_glb<'a>(
    bytes: &'a [u8],
    fail: &dyn Fn(String) -> GltfError,
) -> Result<Container<'a>, GltfError> {
    let word = |at: usize| -> Option<u32> {
        let b = bytes.get(at..at.checked_add(4)?)?;
        Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    let (Some(version), Some(length)) = (word(4), word(8)) else {
        return Err(fail(format!(
            "the GLB header is truncated ({} bytes, 12 needed)",
            bytes.len()
        )));
    };
    if version != 2 {
        return Err(fail(format!(
            "GLB version {version}, only version 2 is read"
        )));
    }
    let length = length as usize;
    if length > bytes.len() {
        return Err(fail(format!(
            "the GLB header gives a length of {length} bytes but the file has {}",
            bytes.len()
        )));
    }
    let body = &bytes[..length];
    let mut at = 12;
    let mut json = None;
    let mut bin = None;
    let mut index = 0;
    while at < body.len() {
        let (Some(chunk_len), Some(kind)) = (word(at), word(at + 4)) else {
            return Err(fail(format!("chunk {index}: its header is truncated")));
        };
        let start = at + 8;
        let end = start
            .checked_add(chunk_len as usize)
            .filter(|&e| e <= body.len())
            .ok_or_else(|| {
                fail(format!(
                    "chunk {index}: {chunk_len} bytes announced, {} left in the file",
                    body.len().saturating_sub(start)
                ))
            })?;
        let data = &body[start..end];
        match (index, kind) {
            (0, CHUNK_JSON) => json = Some(data),
            (0, _) => return Err(fail("the first GLB chunk is not JSON".into())),
            (1, CHUNK_BIN) => bin = Some(data),
            // Later chunks of unknown kinds are skipped, as the specification asks.
            _ if kind == CHUNK_JSON || kind == CHUNK_BIN => {
                return Err(fail(format!("chunk {index}: a second JSON or BIN chunk")))
            }
            _ => {}
        }
        // Chunks start on 4-byte boundaries.
        at = end.div_ceil(4) * 4;
        index += 1;
    }
    let json = json.ok_or_else(|| fail("the GLB file has no JSON chunk".into()))?;
    Ok(Container { json, bin })
}

/// A file's or a buffer's bytes: borrowed from the GLB's BIN chunk, mapped from the page
/// cache, or in memory.
pub(crate) enum Bytes<'a> {
    /// A part of the asset's own bytes.
    Borrowed(&'a [u8]),
    /// A large file, mapped read-only (see [`lumen_pages::MappedFile`] for what that assumes).
    Mapped(lumen_pages::MappedFile),
    /// Read or decoded.
    Owned(Vec<u8>),
}

impl std::ops::Deref for Bytes<'_> {
    type Target = [u8];

    fn deref(&self) -> &[u8] {
        match self {
            Bytes::Borrowed(b) => b,
            Bytes::Mapped(m) => m,
            Bytes::Owned(v) => v,
        }
    }
}

/// Files of at least this many bytes are mapped rather than read: a large `.glb` copied into
/// the heap and freed before the scene is built leaves glibc's heap grown (its mmap threshold
/// rises to that size), which raised a 1M-triangle render's peak by 26 MB.
const MAP_BYTES: u64 = 1 << 20;

/// Reads a whole regular file of at most [`MAX_GLTF_BYTES`] bytes (mapping large ones).
pub(crate) fn read_file(path: &Path, referrer: &Path) -> Result<Bytes<'static>, GltfError> {
    let shown = path.display();
    let fail = |message: String| GltfError::new(ErrorKind::Io, referrer, message);
    // Look before opening: opening a FIFO blocks, and a device never ends.
    let meta = std::fs::metadata(path).map_err(|e| fail(format!("cannot read {shown}: {e}")))?;
    if !meta.is_file() {
        return Err(fail(format!("{shown} is not a regular file")));
    }
    if meta.len() > MAX_GLTF_BYTES {
        let message = format!(
            "{shown} has {} bytes, more than the limit of {MAX_GLTF_BYTES}",
            meta.len()
        );
        return Err(GltfError::new(ErrorKind::TooLarge, referrer, message));
    }
    let file = std::fs::File::open(path).map_err(|e| fail(format!("cannot read {shown}: {e}")))?;
    if meta.len() >= MAP_BYTES {
        if let Ok(map) = lumen_pages::MappedFile::new(&file, meta.len() as usize) {
            return Ok(Bytes::Mapped(map));
        }
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(MAX_GLTF_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| fail(format!("cannot read {shown}: {e}")))?;
    if bytes.len() as u64 > MAX_GLTF_BYTES {
        let message = format!("{shown} grew past the limit of {MAX_GLTF_BYTES} bytes");
        return Err(GltfError::new(ErrorKind::TooLarge, referrer, message));
    }
    Ok(Bytes::Owned(bytes))
}

/// Where a buffer's bytes come from.
pub(crate) enum Source {
    /// Bytes decoded from a `data:` URI.
    Data(Vec<u8>),
    /// A file, resolved against the asset's folder.
    File(PathBuf),
}

/// What a buffer's `uri` names: a `data:` URI (decoded here) or a relative file path.
pub(crate) fn resolve(uri: &str, base: Option<&Path>) -> Result<Source, String> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (header, payload) = rest
            .split_once(',')
            .ok_or("a data URI without a `,` before its payload")?;
        if !header.ends_with(";base64") {
            return Err(format!(
                "a data URI that is not base64 (`data:{header},...`)"
            ));
        }
        if payload.len() as u64 / 4 * 3 > MAX_GLTF_BYTES {
            return Err(format!("a data URI of more than {MAX_GLTF_BYTES} bytes"));
        }
        return decode_base64(payload.as_bytes()).map(Source::Data);
    }
    if uri.contains("://") || uri.starts_with('/') {
        return Err(format!(
            "`{uri}` is not a relative path (only files beside the asset are read)"
        ));
    }
    let Some(base) = base else {
        return Err(format!(
            "`{uri}` names a file, but the asset was given as bytes with no folder"
        ));
    };
    let decoded = percent_decode(uri).ok_or_else(|| format!("`{uri}` is not a valid URI"))?;
    Ok(Source::File(base.join(decoded)))
}

/// Standard base64 (RFC 4648, `+/`, with or without `=` padding).
pub(crate) fn decode_base64(text: &[u8]) -> Result<Vec<u8>, String> {
    let text = match text.iter().rposition(|&b| b != b'=') {
        Some(last) if text.len() - last - 1 <= 2 => &text[..=last],
        Some(_) => return Err("a data URI with too much `=` padding".into()),
        None => &[][..],
    };
    let mut out = Vec::with_capacity(text.len() / 4 * 3 + 2);
    let mut acc = 0u32;
    let mut bits = 0;
    for (i, &c) in text.iter().enumerate() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => {
                return Err(format!(
                    "a data URI whose base64 has a bad character at offset {i}"
                ))
            }
        };
        acc = (acc << 6) | v as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
        }
    }
    if text.len() % 4 == 1 {
        return Err("a data URI whose base64 length is not valid".into());
    }
    Ok(out)
}

/// Standard base64 with padding, for the writer's `data:` URIs.
pub(crate) fn encode_base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// `%20` and friends in a relative URI; `None` for a malformed escape or non-UTF-8 result.
fn percent_decode(uri: &str) -> Option<String> {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_round_trips_every_length() {
        for n in 0..12 {
            let bytes: Vec<u8> = (0..n).map(|i| (i * 37 + 5) as u8).collect();
            let text = encode_base64(&bytes);
            assert_eq!(text.len() % 4, 0);
            assert_eq!(decode_base64(text.as_bytes()).unwrap(), bytes);
        }
        // Known value (RFC 4648 section 10).
        assert_eq!(encode_base64(b"foobar"), "Zm9vYmFy");
        assert_eq!(decode_base64(b"Zm9vYg==").unwrap(), b"foob");
        assert!(decode_base64(b"Zm9v!").is_err());
        assert!(decode_base64(b"Z").is_err());
    }

    #[test]
    fn percent_escapes_decode() {
        assert_eq!(
            percent_decode("my%20mesh.bin").as_deref(),
            Some("my mesh.bin")
        );
        assert_eq!(percent_decode("bad%2"), None);
    }

    #[test]
    fn truncated_glb_chunks_are_errors() {
        let mut glb = b"glTF".to_vec();
        glb.extend(2u32.to_le_bytes());
        glb.extend(40u32.to_le_bytes());
        glb.extend(100u32.to_le_bytes());
        glb.extend(CHUNK_JSON.to_le_bytes());
        glb.resize(40, b' ');
        let e = split(&glb, Path::new("x.glb")).err().unwrap().to_string();
        assert!(e.contains("chunk 0: 100 bytes announced, 20 left"), "{e}");
        let e = split(&glb[..30], Path::new("x.glb"))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("length of 40 bytes but the file has 30"), "{e}");
        let e = split(b"glTF\x02\0", Path::new("x.glb"))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("header is truncated"), "{e}");
        let e = split(b"PK\x03\x04", Path::new("x.glb"))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("starts with `PK\\x03\\x04`"), "{e}");
    }
}
