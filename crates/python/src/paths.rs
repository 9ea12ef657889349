//! Mesh paths made independent of the working directory: a dict or a saved file names each
//! mesh file so that it is found from anywhere.

use std::path::{Path, PathBuf};

use lumen_scene::format::{Object, Scene};

/// `path` made absolute against the working directory (not resolving links).
pub fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}

/// `scene` with each mesh file path rewritten by `f` (meshes held in memory are left alone).
fn map_meshes(scene: &Scene, f: impl Fn(&Path) -> PathBuf) -> Scene {
    let mut out = scene.clone();
    for object in &mut out.objects {
        if let Object::Mesh {
            path, data: None, ..
        } = object
        {
            *path = f(Path::new(path.as_str())).to_string_lossy().into_owned();
        }
    }
    out
}

/// `scene`, whose mesh paths are relative to the folder `base`, with absolute mesh paths.
pub fn absolute_meshes(scene: &Scene, base: &Path) -> Scene {
    let base = absolute(base);
    map_meshes(scene, |p| base.join(p))
}

/// `scene` (absolute mesh paths) as it should be written to the file `dest`: meshes under
/// `dest`'s folder relative to it, as a hand-written scene names them; others absolute.
pub fn meshes_for_file(scene: &Scene, dest: &Path) -> Scene {
    let folder = absolute(dest)
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default();
    map_meshes(scene, |p| match p.strip_prefix(&folder) {
        Ok(rel) if !rel.as_os_str().is_empty() => rel.to_path_buf(),
        _ => p.to_path_buf(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(mesh: &str) -> Scene {
        let text = format!(
            r#"Scene(camera: (eye: (0, 0, 5), look_at: (0, 0, 0), fov_y: 40, width: 4, height: 4),
               objects: [Mesh(path: "{mesh}", material: "m"), Sphere(center: (0, 0, 0), radius: 1, material: "m")])"#
        );
        lumen_scene::format::from_str(&text).unwrap()
    }

    fn mesh_path(s: &Scene) -> &str {
        match &s.objects[0] {
            Object::Mesh { path, .. } => path,
            _ => unreachable!(),
        }
    }

    #[test]
    fn paths_become_absolute_and_relative_to_the_file_again() {
        let abs = absolute_meshes(&scene("meshes/blob.obj"), Path::new("/data/scenes"));
        assert_eq!(mesh_path(&abs), "/data/scenes/meshes/blob.obj");
        assert_eq!(abs.objects[1], scene("x").objects[1]);
        let back = meshes_for_file(&abs, Path::new("/data/scenes/edited.ron"));
        assert_eq!(mesh_path(&back), "meshes/blob.obj");
        let elsewhere = meshes_for_file(&abs, Path::new("/tmp/out/edited.ron"));
        assert_eq!(mesh_path(&elsewhere), "/data/scenes/meshes/blob.obj");
        let cwd = std::env::current_dir().unwrap();
        let rel = absolute_meshes(&scene("blob.obj"), Path::new("scenes"));
        assert_eq!(Path::new(mesh_path(&rel)), cwd.join("scenes/blob.obj"));
    }
}
