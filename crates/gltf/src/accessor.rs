//! Typed reads of accessors: every offset, stride and count checked against the bytes that
//! are really there before anything is allocated, so a malformed file is an error, not a
//! panic or a gigabyte allocation.

use gltf::accessor::{DataType, Dimensions};

/// Every buffer's bytes, by buffer index.
pub(crate) type Buffers<'a> = [std::borrow::Cow<'a, [u8]>];

/// The bytes an accessor reads: `count` elements of `size` bytes, `stride` apart.
struct Layout<'b> {
    bytes: &'b [u8],
    stride: usize,
    count: usize,
}

fn component_size(t: DataType) -> usize {
    match t {
        DataType::I8 | DataType::U8 => 1,
        DataType::I16 | DataType::U16 => 2,
        DataType::U32 | DataType::F32 => 4,
    }
}

fn describe(a: &gltf::Accessor) -> String {
    match a.name() {
        Some(name) => format!("accessors[{}] {name:?}", a.index()),
        None => format!("accessors[{}]", a.index()),
    }
}

fn layout<'b>(a: &gltf::Accessor, buffers: &'b Buffers) -> Result<Layout<'b>, String> {
    let who = describe(a);
    if a.sparse().is_some() {
        return Err(format!("{who}: sparse accessors are not supported"));
    }
    let Some(view) = a.view() else {
        return Err(format!("{who}: has no bufferView (an all-zero accessor)"));
    };
    let size = component_size(a.data_type()) * a.dimensions().multiplicity();
    let stride = view.stride().unwrap_or(size);
    if stride < size {
        return Err(format!(
            "{who}: bufferViews[{}] has a byteStride of {stride}, less than the element size {size}",
            view.index()
        ));
    }
    let data = buffers
        .get(view.buffer().index())
        .ok_or_else(|| format!("{who}: its buffer was not loaded"))?;
    let view_end = view.offset().checked_add(view.length());
    let view_bytes = view_end
        .and_then(|end| data.get(view.offset()..end))
        .ok_or_else(|| {
            format!(
                "{who}: bufferViews[{}] (bytes {}..+{}) lies outside buffers[{}] ({} bytes)",
                view.index(),
                view.offset(),
                view.length(),
                view.buffer().index(),
                data.len()
            )
        })?;
    let count = a.count();
    if count == 0 {
        return Ok(Layout {
            bytes: &[],
            stride,
            count,
        });
    }
    let needed = (count - 1)
        .checked_mul(stride)
        .and_then(|n| n.checked_add(size))
        .and_then(|n| n.checked_add(a.offset()));
    match needed {
        Some(end) if end <= view_bytes.len() => Ok(Layout {
            bytes: &view_bytes[a.offset()..end],
            stride,
            count,
        }),
        _ => Err(format!(
            "{who}: {count} elements of {size} bytes ({stride} apart, from byte {}) do not fit in bufferViews[{}] ({} bytes)",
            a.offset(),
            view.index(),
            view_bytes.len()
        )),
    }
}

/// A `VEC3` of `FLOAT`s per element (positions and normals), in f64.
pub(crate) fn read_vec3(
    a: &gltf::Accessor,
    buffers: &Buffers,
) -> Result<Vec<(f64, f64, f64)>, String> {
    if a.data_type() != DataType::F32 || a.dimensions() != Dimensions::Vec3 || a.normalized() {
        return Err(format!(
            "{}: must be VEC3 of FLOAT, is {:?} of {:?}",
            describe(a),
            a.dimensions(),
            a.data_type()
        ));
    }
    let l = layout(a, buffers)?;
    let f = |b: &[u8], at: usize| f32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]]);
    let mut out = Vec::with_capacity(l.count);
    // The layout's length was checked: element k's 12 bytes start at k * stride.
    out.extend((0..l.count).map(|k| {
        let at = k * l.stride;
        (
            f(l.bytes, at) as f64,
            f(l.bytes, at + 4) as f64,
            f(l.bytes, at + 8) as f64,
        )
    }));
    Ok(out)
}

/// Indices: a `SCALAR` of unsigned bytes, shorts or ints per element.
pub(crate) fn read_indices(a: &gltf::Accessor, buffers: &Buffers) -> Result<Vec<u32>, String> {
    if a.dimensions() != Dimensions::Scalar
        || !matches!(a.data_type(), DataType::U8 | DataType::U16 | DataType::U32)
    {
        return Err(format!(
            "{}: indices must be SCALAR of UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT, are {:?} of {:?}",
            describe(a),
            a.dimensions(),
            a.data_type()
        ));
    }
    let l = layout(a, buffers)?;
    let b = l.bytes;
    let mut out = Vec::with_capacity(l.count);
    let at = |k: usize| k * l.stride;
    match a.data_type() {
        DataType::U8 => out.extend((0..l.count).map(|k| b[at(k)] as u32)),
        DataType::U16 => {
            out.extend((0..l.count).map(|k| u16::from_le_bytes([b[at(k)], b[at(k) + 1]]) as u32))
        }
        _ => out.extend((0..l.count).map(|k| {
            let i = at(k);
            u32::from_le_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]])
        })),
    }
    Ok(out)
}
