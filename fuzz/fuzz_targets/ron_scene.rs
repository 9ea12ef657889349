//! `lumen_scene::parse` on arbitrary text: syntax, types, validation, error locations.
#![no_main]

use libfuzzer_sys::fuzz_target;

mod common;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Err(e) = common::parse(text) {
            // Formatting the message walks the location code too.
            let _ = e.to_string();
        }
    }
});
