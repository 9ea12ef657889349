//! A scene's content hash: a name for what a render depends on, not for where the files are.
//!
//! The hash covers the scene as RON text (after a script or `.ray` file became a scene,
//! so parameters and frames are in it) and the bytes of every mesh it reads, in the order of
//! the objects. It is FNV-1a with 128 bits: not cryptographic, but stable across builds,
//! platforms and Rust versions (unlike `std`'s hasher), which is what shard files need.

use std::io::Read;
use std::path::{Path, PathBuf};

use crate::format;

/// Why a scene could not be hashed.
#[derive(Debug, thiserror::Error)]
pub enum HashError {
    /// The scene could not be written as RON.
    #[error("cannot write the scene as RON: {0}")]
    Ron(#[from] ron::Error),
    /// A mesh file could not be read.
    #[error("{}: cannot read the mesh: {source}", path.display())]
    Mesh {
        /// The mesh file.
        path: PathBuf,
        /// What went wrong.
        source: std::io::Error,
    },
}

/// FNV-1a, 128 bits.
struct Fnv(u128);

impl Fnv {
    const OFFSET: u128 = 0x6c62_272e_07bb_0142_62b8_2175_6295_c58d;
    const PRIME: u128 = 0x0000_0000_0100_0000_0000_0000_0000_013b;

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u128::from(b);
            self.0 = self.0.wrapping_mul(Self::PRIME);
        }
    }
}

/// The content hash of `scene` as 32 hex digits; meshes are read relative to the folder of
/// `origin`, as loading does.
pub fn content_hash(scene: &format::Scene, origin: &Path) -> Result<String, HashError> {
    let mut h = Fnv(Fnv::OFFSET);
    h.write(b"lumen scene v1\0");
    // Inline meshes are hashed as their numbers' bytes below, not as (much longer) RON text.
    let mut text_only = scene.clone();
    for object in &mut text_only.objects {
        if let format::Object::Mesh {
            data: Some(data), ..
        } = object
        {
            *data = std::sync::Arc::new(format::MeshData::default());
        }
    }
    h.write(format::to_string(&text_only)?.as_bytes());
    let base = origin.parent().unwrap_or(Path::new(""));
    for object in &scene.objects {
        if let format::Object::Mesh {
            data: Some(data), ..
        } = object
        {
            h.write(b"\0inline\0");
            write_inline(&mut h, data);
        } else if let format::Object::Mesh { path, .. } = object {
            let full = base.join(path);
            let mesh = |source| HashError::Mesh {
                path: full.clone(),
                source,
            };
            let mut file = std::fs::File::open(&full).map_err(mesh)?;
            h.write(b"\0mesh\0");
            let mut buffer = vec![0u8; 1 << 16];
            loop {
                let n = file.read(&mut buffer).map_err(mesh)?;
                if n == 0 {
                    break;
                }
                h.write(&buffer[..n]);
            }
        }
    }
    Ok(format!("{:032x}", h.0))
}

/// The numbers of an inline mesh, each list preceded by its length so that no two meshes
/// write the same bytes.
fn write_inline(h: &mut Fnv, data: &format::MeshData) {
    let triples = |h: &mut Fnv, list: &[format::Triple]| {
        h.write(&(list.len() as u64).to_le_bytes());
        for &(x, y, z) in list {
            for v in [x, y, z] {
                h.write(&v.to_le_bytes());
            }
        }
    };
    triples(h, &data.positions);
    triples(h, &data.normals);
    h.write(&(data.faces.len() as u64).to_le_bytes());
    for &(a, b, c) in &data.faces {
        for i in [a, b, c] {
            h.write(&i.to_le_bytes());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_matches_the_published_test_vectors() {
        // FNV-1a-128 of "" and of "a", as the FNV reference lists them (recomputed with big integers).
        let mut h = Fnv(Fnv::OFFSET);
        assert_eq!(h.0, 0x6c62272e07bb014262b821756295c58d);
        h.write(b"a");
        assert_eq!(h.0, 0xd228cb696f1a8caf78912b704e4a8964);
    }

    #[test]
    fn the_hash_follows_content_not_place() {
        let dir = tempfile::tempdir().unwrap();
        let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        for sub in ["a", "b"] {
            std::fs::create_dir_all(dir.path().join(sub).join("m")).unwrap();
            std::fs::write(dir.path().join(sub).join("m/t.obj"), obj).unwrap();
        }
        let text = r#"Scene(camera: (eye: (0, 0, 5), look_at: (0, 0, 0), fov_y: 40, width: 8, height: 8),
            materials: { "g": (ambient: (0.5, 0.5, 0.5)) },
            objects: [Mesh(path: "m/t.obj", material: "g")])"#;
        let scene = format::from_str(text).unwrap();
        let a = content_hash(&scene, &dir.path().join("a/s.ron")).unwrap();
        let b = content_hash(&scene, &dir.path().join("b/s.ron")).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.len(), 32);
        std::fs::write(
            dir.path().join("b/m/t.obj"),
            obj.replace("v 1 0 0", "v 2 0 0"),
        )
        .unwrap();
        assert_ne!(
            content_hash(&scene, &dir.path().join("b/s.ron")).unwrap(),
            a
        );
        let other = format::from_str(&text.replace("0.5, 0.5, 0.5", "0.5, 0.5, 0.6")).unwrap();
        assert_ne!(
            content_hash(&other, &dir.path().join("a/s.ron")).unwrap(),
            a
        );
        let missing = content_hash(&scene, &dir.path().join("c/s.ron")).unwrap_err();
        assert!(missing.to_string().contains("t.obj"), "{missing}");
    }
}
