//! `lumen_rayfile::parse` on arbitrary text (lenient and strict), then validation of what it
//! converts with `lumen_scene::check`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lumen_rayfile::Options;

mod common;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // Includes are read from disk: keep them away from devices and FIFOs.
    if ["dev/", "proc/", "sys/", "run/"]
        .iter()
        .any(|d| text.contains(d))
    {
        return;
    }
    let origin = common::origin().with_extension("ray");
    for strict in [false, true] {
        match lumen_rayfile::parse(text, &origin, Options { strict }) {
            Ok(ray) => {
                for u in &ray.unsupported {
                    let _ = u.to_string();
                }
                if let Err(e) = lumen_scene::check(&ray.scene, &origin) {
                    let _ = e.to_string();
                }
            }
            Err(e) => {
                let _ = e.to_string();
            }
        }
    }
});
