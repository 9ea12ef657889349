//! `lumen_gltf::from_slice` on arbitrary bytes (lenient and strict; buffers only from the GLB
//! chunk or `data:` URIs, never files), validation of what it reads with
//! `lumen_scene::check`, and the writer on every scene that passes, read back again.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use lumen_gltf::{Options, WriteFormat};

fuzz_target!(|data: &[u8]| {
    let origin = Path::new("fuzz.glb");
    for strict in [false, true] {
        let options = Options {
            strict,
            ..Options::default()
        };
        let gltf = match lumen_gltf::from_slice(data, origin, &options) {
            Ok(gltf) => gltf,
            Err(e) => {
                let _ = e.to_string();
                continue;
            }
        };
        for r in &gltf.reports {
            let _ = r.to_string();
        }
        let Ok(desc) = lumen_scene::check(&gltf.scene, origin) else {
            continue;
        };
        for format in [WriteFormat::Glb, WriteFormat::Gltf] {
            let bytes = lumen_gltf::write(&desc, format).expect("a checked scene writes");
            if let Err(e) = lumen_gltf::from_slice(&bytes, origin, &Options::default()) {
                panic!("what lumen writes does not read back: {e}");
            }
        }
    }
});
