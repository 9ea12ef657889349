//! Meshes kept from one load of a scene to the next: a live view (`lumen serve`, `render
//! --watch`) reads the scene again after every save, and a mesh file whose length and
//! modification time are unchanged is not read again.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::SystemTime;

use glam::DVec3;
use lumen_geometry::TriangleMesh;

use crate::obj::ObjError;

/// The meshes of the last load, by path, with the length and modification time their files
/// had when they were read. Shared by reference between loads (it locks inside).
#[derive(Debug, Default)]
pub struct MeshCache {
    entries: Mutex<HashMap<PathBuf, Entry>>,
}

#[derive(Debug)]
struct Entry {
    stamp: Stamp,
    mesh: Arc<TriangleMesh>,
    origin: DVec3,
}

/// A file's length and modification time.
type Stamp = (u64, SystemTime);

fn stamp(path: &Path) -> Option<Stamp> {
    let meta = std::fs::metadata(path).ok()?;
    Some((meta.len(), meta.modified().ok()?))
}

impl MeshCache {
    /// An empty cache.
    pub fn new() -> MeshCache {
        MeshCache::default()
    }

    /// How many meshes it holds.
    pub fn len(&self) -> usize {
        self.lock().len()
    }

    /// Whether it holds none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, HashMap<PathBuf, Entry>> {
        self.entries.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// The mesh at `path` (and its recentring origin) as the last load read it if the file's
    /// stamp is unchanged and it fits `budget` triangles, else read anew.
    pub(crate) fn load(
        &self,
        path: &Path,
        budget: usize,
    ) -> Result<(Arc<TriangleMesh>, DVec3), ObjError> {
        // Taken before the read: a save during the read changes the stamp for the next load.
        let now = stamp(path);
        if let (Some(now), Some(e)) = (now, self.lock().get(path)) {
            if e.stamp == now && e.mesh.indices.len() <= budget {
                return Ok((Arc::clone(&e.mesh), e.origin));
            }
        }
        let (mesh, origin) = crate::recentre::load(path, budget)?;
        let mesh = Arc::new(mesh);
        if let Some(stamp) = now {
            let entry = Entry {
                stamp,
                mesh: Arc::clone(&mesh),
                origin,
            };
            self.lock().insert(path.to_path_buf(), entry);
        }
        Ok((mesh, origin))
    }

    /// Forgets every mesh but those at `paths` (the ones the latest load used).
    pub(crate) fn keep_only(&self, paths: &[PathBuf]) {
        self.lock().retain(|p, _| paths.contains(p));
    }
}
