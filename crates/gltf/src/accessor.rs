//! Typed reads of accessors: every offset, stride and count checked against the bytes that
//! are really there before anything is allocated, so a malformed file is an error, not a
//! panic or a gigabyte allocation. Sparse accessors (glTF 2.0, 3.6.2.3) are read with their
//! substitutions applied, over their base view or over zeros.

use gltf::accessor::{sparse::IndexType, DataType, Dimensions};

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

fn element_size(a: &gltf::Accessor) -> usize {
    component_size(a.data_type()) * a.dimensions().multiplicity()
}

fn describe(a: &gltf::Accessor) -> String {
    crate::item("accessors", a.index(), a.name())
}

/// The bytes of a buffer view, checked against its buffer.
fn view_bytes<'b>(
    view: &gltf::buffer::View,
    buffers: &'b Buffers,
    who: &str,
) -> Result<&'b [u8], String> {
    let data = buffers
        .get(view.buffer().index())
        .ok_or_else(|| format!("{who}: its buffer was not loaded"))?;
    let view_end = view.offset().checked_add(view.length());
    view_end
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
        })
}

/// `count` elements of `size` bytes, `stride` apart, from byte `offset` of a view's bytes;
/// `who` and the view's index name them in the error.
fn elements<'b>(
    view_bytes: &'b [u8],
    offset: usize,
    (count, size, stride): (usize, usize, usize),
    (who, view): (&str, usize),
) -> Result<&'b [u8], String> {
    if count == 0 {
        return Ok(&[]);
    }
    let needed = (count - 1)
        .checked_mul(stride)
        .and_then(|n| n.checked_add(size))
        .and_then(|n| n.checked_add(offset));
    match needed {
        Some(end) if end <= view_bytes.len() => Ok(&view_bytes[offset..end]),
        _ => Err(format!(
            "{who}: {count} elements of {size} bytes ({stride} apart, from byte {offset}) do not fit in bufferViews[{view}] ({} bytes)",
            view_bytes.len()
        )),
    }
}

/// The accessor's base data: `None` for a sparse accessor without a view (its base is zeros).
fn layout<'b>(a: &gltf::Accessor, buffers: &'b Buffers) -> Result<Option<Layout<'b>>, String> {
    let who = describe(a);
    let Some(view) = a.view() else {
        if a.sparse().is_some() {
            return Ok(None);
        }
        return Err(format!("{who}: has no bufferView (an all-zero accessor)"));
    };
    let size = element_size(a);
    let stride = view.stride().unwrap_or(size);
    if stride < size {
        return Err(format!(
            "{who}: bufferViews[{}] has a byteStride of {stride}, less than the element size {size}",
            view.index()
        ));
    }
    let bytes = view_bytes(&view, buffers, &who)?;
    let count = a.count();
    let bytes = elements(
        bytes,
        a.offset(),
        (count, size, stride),
        (&who, view.index()),
    )?;
    Ok(Some(Layout {
        bytes,
        stride,
        count,
    }))
}

/// A base of zeros may not be larger than the file's buffers could hold densely: that keeps
/// what a sparse accessor allocates in proportion to the file, as a dense one's is.
fn check_zero_base(a: &gltf::Accessor, buffers: &Buffers) -> Result<(), String> {
    let held: usize = buffers.iter().map(|b| b.len()).sum();
    let wanted = a.count().checked_mul(element_size(a));
    match wanted {
        Some(n) if n <= held => Ok(()),
        _ => Err(format!(
            "{}: a sparse accessor of {} elements over zeros, more than the file's {held} bytes of buffers could hold",
            describe(a),
            a.count()
        )),
    }
}

/// A sparse accessor's substitutions: element `indices.at(k)` is `values[k * size..]`.
struct Substitutions<'b> {
    indices: Indices<'b>,
    values: &'b [u8],
    size: usize,
}

/// The substitutions of `a`, if it is sparse, checked: the indices strictly increase (as the
/// specification requires) and stay below the accessor's count.
fn substitutions<'b>(
    a: &gltf::Accessor,
    buffers: &'b Buffers,
) -> Result<Option<Substitutions<'b>>, String> {
    let Some(sparse) = a.sparse() else {
        return Ok(None);
    };
    let who = format!("{} sparse", describe(a));
    let count = sparse.count();
    let (index_view, values_view) = (sparse.indices().view(), sparse.values().view());
    let index_size = match sparse.indices().index_type() {
        IndexType::U8 => 1,
        IndexType::U16 => 2,
        IndexType::U32 => 4,
    };
    let index_bytes = elements(
        view_bytes(&index_view, buffers, &who)?,
        sparse.indices().offset(),
        (count, index_size, index_size),
        (&format!("{who} indices"), index_view.index()),
    )?;
    let size = element_size(a);
    let values = elements(
        view_bytes(&values_view, buffers, &who)?,
        sparse.values().offset(),
        (count, size, size),
        (&format!("{who} values"), values_view.index()),
    )?;
    let indices = Indices::in_place(index_bytes, index_size, index_size, count);
    let mut next = 0u64;
    for k in 0..count {
        let i = indices.at(k);
        if (i as u64) < next || i as usize >= a.count() {
            return Err(format!(
                "{who}: index {k} is {i}, but the indices must increase strictly and stay below the accessor's {} elements",
                a.count()
            ));
        }
        next = i as u64 + 1;
    }
    Ok(Some(Substitutions {
        indices,
        values,
        size,
    }))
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
    // Everything is checked before the vector is allocated.
    let base = layout(a, buffers)?;
    let substitutions = substitutions(a, buffers)?;
    let mut out = match &base {
        Some(l) => dense_vec3(l),
        None => {
            check_zero_base(a, buffers)?;
            let mut zeros = mesh_vec(a.count());
            zeros.resize(a.count(), (0.0, 0.0, 0.0));
            zeros
        }
    };
    if let Some(s) = substitutions {
        for k in 0..s.indices.len() {
            out[s.indices.at(k) as usize] = vec3_at(s.values, k * s.size);
        }
    }
    Ok(out)
}

/// The three floats from byte `at` of `b`, in f64.
#[inline(always)]
fn vec3_at(b: &[u8], at: usize) -> (f64, f64, f64) {
    let f = |at: usize| f32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]]) as f64;
    (f(at), f(at + 4), f(at + 8))
}

/// Every element of a dense `VEC3` layout (its length was checked: element k's 12 bytes
/// start at k * stride).
fn dense_vec3(l: &Layout) -> Vec<(f64, f64, f64)> {
    let mut out = mesh_vec(l.count);
    out.extend((0..l.count).map(|k| vec3_at(l.bytes, k * l.stride)));
    out
}

/// An index accessor's elements, read in place (not copied: a copy freed after the faces are
/// built would leave glibc's heap grown, see `container::MAP_BYTES`).
#[derive(Clone, Copy)]
pub(crate) struct Indices<'b> {
    bytes: &'b [u8],
    stride: usize,
    size: usize,
    count: usize,
}

impl<'b> Indices<'b> {
    /// `count` indices of `size` bytes, `stride` apart (the bytes already bounds-checked).
    fn in_place(bytes: &'b [u8], stride: usize, size: usize, count: usize) -> Indices<'b> {
        Indices {
            bytes,
            stride,
            size,
            count,
        }
    }

    /// Byte indices packed in `bytes`, for unit tests.
    #[cfg(test)]
    pub fn for_test(bytes: &'b [u8]) -> Indices<'b> {
        Indices::in_place(bytes, 1, 1, bytes.len())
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

/// Where an index accessor's elements are: in the file, or (for a sparse one, rare for
/// indices) in a vector of little-endian `u32`s with the substitutions applied. Either way
/// [`IndexSource::indices`] reads them with one code path, which the face loop needs fast.
pub(crate) enum IndexSource<'b> {
    InPlace(Indices<'b>),
    Owned(Vec<u8>),
}

impl IndexSource<'_> {
    /// The indices.
    pub fn indices(&self) -> Indices<'_> {
        match self {
            IndexSource::InPlace(i) => *i,
            IndexSource::Owned(v) => Indices::in_place(v, 4, 4, v.len() / 4),
        }
    }
}

/// Indices: a `SCALAR` of unsigned bytes, shorts or ints per element.
pub(crate) fn read_indices<'b>(
    a: &gltf::Accessor,
    buffers: &'b Buffers,
) -> Result<IndexSource<'b>, String> {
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
    let size = component_size(a.data_type());
    let base = layout(a, buffers)?;
    let Some(s) = substitutions(a, buffers)? else {
        return match base {
            Some(l) => Ok(IndexSource::InPlace(Indices::in_place(
                l.bytes, l.stride, size, l.count,
            ))),
            None => Err(format!("{}: has no bufferView", describe(a))),
        };
    };
    if base.is_none() {
        check_zero_base(a, buffers)?;
    }
    let mut v: Vec<u32> = Vec::with_capacity(a.count());
    match base {
        Some(l) => {
            let dense = Indices::in_place(l.bytes, l.stride, size, l.count);
            v.extend((0..l.count).map(|k| dense.at(k)));
        }
        None => v.resize(a.count(), 0),
    }
    let values = Indices::in_place(s.values, s.size, s.size, s.indices.len());
    for k in 0..s.indices.len() {
        v[s.indices.at(k) as usize] = values.at(k);
    }
    Ok(IndexSource::Owned(
        v.iter().flat_map(|i| i.to_le_bytes()).collect(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::container::Bytes;

    /// One buffer of `bytes` and the accessors and views of `json`.
    fn document(json: &str, bytes: &[u8]) -> (gltf::Document, Vec<Bytes<'static>>) {
        let json = json.replace("LEN", &bytes.len().to_string());
        let root = gltf::json::Root::from_slice(json.as_bytes()).unwrap();
        let doc = gltf::Document::from_json(root).unwrap();
        (doc, vec![Bytes::Owned(bytes.to_vec())])
    }

    #[test]
    fn sparse_indices_substitute_their_values_over_the_base_view() {
        // Base u16 [0, 1, 2, 0, 2, 3] (bytes 0..12); sparse u8 indices [1, 4] (12..14), u16
        // values [3, 1] (16..20): worked by hand, [0, 3, 2, 0, 1, 3].
        let mut bytes: Vec<u8> = [0u16, 1, 2, 0, 2, 3]
            .iter()
            .flat_map(|i| i.to_le_bytes())
            .collect();
        bytes.extend([1, 4, 0, 0]);
        bytes.extend([3u16, 1].iter().flat_map(|i| i.to_le_bytes()));
        let (doc, buffers) = document(
            r#"{"asset": {"version": "2.0"}, "buffers": [{"byteLength": LEN}],
              "bufferViews": [{"buffer": 0, "byteLength": 12}, {"buffer": 0, "byteOffset": 12, "byteLength": 2},
                              {"buffer": 0, "byteOffset": 16, "byteLength": 4}],
              "accessors": [{"bufferView": 0, "componentType": 5123, "count": 6, "type": "SCALAR",
                "sparse": {"count": 2, "indices": {"bufferView": 1, "componentType": 5121},
                           "values": {"bufferView": 2}}}]}"#,
            &bytes,
        );
        let source = read_indices(&doc.accessors().next().unwrap(), &buffers).unwrap();
        let i = source.indices();
        assert_eq!(
            (0..i.len()).map(|k| i.at(k)).collect::<Vec<_>>(),
            [0, 3, 2, 0, 1, 3]
        );
    }
}
