//! `lumen_scene::obj::parse` on arbitrary bytes.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    match lumen_scene::obj::parse(data, Path::new("fuzz.obj"), 100_000) {
        Ok(mesh) => {
            // What the parser accepts is a valid mesh: every index names a vertex.
            let n = mesh.positions.len();
            assert!(mesh.indices.iter().flatten().all(|&i| (i as usize) < n));
            assert!(mesh.positions.iter().all(|p| p.is_finite()));
        }
        Err(e) => {
            let _ = e.to_string();
        }
    }
});
