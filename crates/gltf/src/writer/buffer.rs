//! The writer's one binary buffer: each accessor in a buffer view of its own, 4-byte
//! aligned, positions with the `min`/`max` glTF requires of them.

use serde_json::{json, Value};

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;

/// The bytes, buffer views and accessors written so far.
#[derive(Default)]
pub(crate) struct Buffer {
    pub bytes: Vec<u8>,
    pub views: Vec<Value>,
    pub accessors: Vec<Value>,
}

impl Buffer {
    fn view(&mut self, data: Vec<u8>, target: u32) -> usize {
        let offset = self.bytes.len();
        let length = data.len();
        self.bytes.extend(data);
        self.views.push(json!({
            "buffer": 0, "byteOffset": offset, "byteLength": length, "target": target,
        }));
        self.views.len() - 1
    }

    /// A `VEC3` of `FLOAT`s accessor; `bounds` adds its `min` and `max` (positions).
    pub fn vec3(&mut self, values: &[[f32; 3]], bounds: bool) -> usize {
        let mut data = Vec::with_capacity(values.len() * 12);
        for v in values {
            for c in v {
                data.extend(c.to_le_bytes());
            }
        }
        let view = self.view(data, ARRAY_BUFFER);
        let mut accessor = json!({
            "bufferView": view, "componentType": FLOAT, "count": values.len(), "type": "VEC3",
        });
        if bounds {
            let mut lo = [f32::INFINITY; 3];
            let mut hi = [f32::NEG_INFINITY; 3];
            for v in values {
                for k in 0..3 {
                    lo[k] = lo[k].min(v[k]);
                    hi[k] = hi[k].max(v[k]);
                }
            }
            accessor["min"] = json!(lo);
            accessor["max"] = json!(hi);
        }
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }

    /// An `UNSIGNED_INT` index accessor.
    pub fn indices(&mut self, faces: &[[u32; 3]]) -> usize {
        let mut data = Vec::with_capacity(faces.len() * 12);
        for f in faces {
            for i in f {
                data.extend(i.to_le_bytes());
            }
        }
        let view = self.view(data, ELEMENT_ARRAY_BUFFER);
        self.accessors.push(json!({
            "bufferView": view, "componentType": UNSIGNED_INT, "count": faces.len() * 3,
            "type": "SCALAR",
        }));
        self.accessors.len() - 1
    }
}
