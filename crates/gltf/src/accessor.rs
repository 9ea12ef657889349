//! Typed reads of accessors: every offset, stride and count checked against the bytes that
//! are really there before anything is allocated, so a malformed file is an error, not a
//! panic or a gigabyte allocation.

use gltf::accessor::{DataType, Dimensions};

/// Every buffer's bytes, by buffer index.
pub(crate) type Buffers<'a> = [crate::container::Bytes<'a>];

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

/// An empty `Vec` for `len` elements of a mesh's data.
///
/// A large one gets a capacity past 32 MiB. glibc raises its mmap threshold to the size of
/// any mapped block of at most 32 MiB that is freed; the mesh's buffers are freed once the
/// scene is checked, just before the BVH build, whose buffers below the raised threshold then
/// come from the heap and stay resident (+6 MB at 1M triangles, measured). Larger blocks leave
/// the threshold alone, and the capacity past `len` is never touched: address space, not
/// memory.
pub(crate) fn mesh_vec<T>(len: usize) -> Vec<T> {
    const LARGE: usize = 4 << 20;
    const PAST_THRESHOLD: usize = (32 << 20) + (64 << 10);
    let size = std::mem::size_of::<T>().max(1);
    if len.saturating_mul(size) < LARGE {
        return Vec::with_capacity(len);
    }
    Vec::with_capacity(len.max(PAST_THRESHOLD / size))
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
    let mut out = mesh_vec(l.count);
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

/// An index accessor's elements, read in place (not copied: a copy freed after the faces are
/// built would leave glibc's heap grown, see `container::MAP_BYTES`).
pub(crate) struct Indices<'b> {
    bytes: &'b [u8],
    stride: usize,
    size: usize,
    count: usize,
}

impl<'b> Indices<'b> {
    /// Byte indices packed in `bytes`, for unit tests.
    #[cfg(test)]
    pub fn for_test(bytes: &'b [u8]) -> Indices<'b> {
        Indices {
            bytes,
            stride: 1,
            size: 1,
            count: bytes.len(),
        }
    }

    /// How many indices.
    pub fn len(&self) -> usize {
        self.count
    }

    /// Index `k` (`k < len()`: its bytes were bounds-checked with the accessor).
    pub fn at(&self, k: usize) -> u32 {
        let b = &self.bytes[k * self.stride..];
        match self.size {
            1 => b[0] as u32,
            2 => u16::from_le_bytes([b[0], b[1]]) as u32,
            _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        }
    }
}

/// Indices: a `SCALAR` of unsigned bytes, shorts or ints per element.
pub(crate) fn read_indices<'b>(
    a: &gltf::Accessor,
    buffers: &'b Buffers,
) -> Result<Indices<'b>, String> {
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
    Ok(Indices {
        bytes: l.bytes,
        stride: l.stride,
        size: component_size(a.data_type()),
        count: l.count,
    })
}
