//! Reading accessors: every component type, normalized integers, strided
//! views, sparse substitutions and accessors with no view (zeros), with
//! every byte range checked before it is read.

use gltf::accessor::{DataType, Dimensions};

use crate::error::{ErrorKind, GltfError};
use crate::source::Source;

/// The most elements one accessor may have: 2²⁶ (some 67 million), past
/// what a GPU buffer holds. A larger count is refused before anything is
/// allocated.
pub const MAX_ELEMENTS: usize = 1 << 26;

fn dims(d: Dimensions) -> usize {
    d.multiplicity()
}

fn type_name(a: &gltf::Accessor<'_>) -> String {
    format!(
        "{:?} of {:?}{}",
        a.dimensions(),
        a.data_type(),
        if a.normalized() { ", normalized" } else { "" }
    )
}

/// One component at `bytes` as a float, by the spec's rules for
/// normalized integers (`max(c / 127, −1)` for signed bytes, `c / 255`
/// for unsigned ones, and so on) or its plain value.
fn component(t: DataType, normalized: bool, b: &[u8]) -> f32 {
    match t {
        DataType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        DataType::U8 => {
            let v = f32::from(b[0]);
            if normalized { v / 255.0 } else { v }
        }
        DataType::I8 => {
            let v = f32::from(b[0] as i8);
            if normalized { (v / 127.0).max(-1.0) } else { v }
        }
        DataType::U16 => {
            let v = f32::from(u16::from_le_bytes([b[0], b[1]]));
            if normalized { v / 65535.0 } else { v }
        }
        DataType::I16 => {
            let v = f32::from(i16::from_le_bytes([b[0], b[1]]));
            if normalized {
                (v / 32767.0).max(-1.0)
            } else {
                v
            }
        }
        DataType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32,
    }
}

/// The bytes of each element of a view-backed run of `count` elements of
/// `elem` bytes from `offset`, `stride` apart, checked to lie in the view.
fn elements<'a>(
    src: &'a Source,
    at: &str,
    view: &gltf::buffer::View<'_>,
    offset: usize,
    count: usize,
    elem: usize,
    stride: usize,
) -> Result<impl Iterator<Item = &'a [u8]> + 'a, GltfError> {
    let data = src.view(view)?;
    if count > 0 {
        let end = (offset as u64)
            .saturating_add((stride as u64).saturating_mul(count as u64 - 1))
            .saturating_add(elem as u64);
        if end > data.len() as u64 {
            return Err(src.error(
                at,
                ErrorKind::OutOfBounds {
                    what: format!("bufferViews[{}]", view.index()),
                    start: offset as u64,
                    end,
                    len: data.len() as u64,
                },
            ));
        }
    }
    Ok((0..count).map(move |i| &data[offset + i * stride..offset + i * stride + elem]))
}

/// Checks that accessor `a` has `N` components of one of `types` and at
/// most [`MAX_ELEMENTS`] elements (before anything is allocated): its count.
fn shape<const N: usize>(
    src: &Source,
    at: &str,
    a: &gltf::Accessor<'_>,
    what: &'static str,
    want: &'static str,
    types: &[DataType],
) -> Result<usize, GltfError> {
    if dims(a.dimensions()) != N || !types.contains(&a.data_type()) {
        return Err(src.error(
            at,
            ErrorKind::Type {
                what,
                got: type_name(a),
                want,
            },
        ));
    }
    let count = a.count();
    if count > MAX_ELEMENTS {
        return Err(src.error(
            at,
            ErrorKind::TooMany {
                what: "elements",
                count: count as u64,
                limit: MAX_ELEMENTS as u64,
            },
        ));
    }
    Ok(count)
}

/// Reads accessor `a` (at JSON path `at`) as `N`-component floats: its
/// type must have `N` components and one of `types`.
pub(crate) fn floats<const N: usize>(
    src: &Source,
    at: &str,
    a: &gltf::Accessor<'_>,
    what: &'static str,
    want: &'static str,
    types: &[DataType],
) -> Result<Vec<[f32; N]>, GltfError> {
    let at = &format!("{at} (accessors[{}])", a.index());
    let count = shape::<N>(src, at, a, what, want, types)?;
    let (t, normalized) = (a.data_type(), a.normalized());
    read(src, at, a, count, |b| component(t, normalized, b))
}

/// Reads accessor `a` as unsigned integers of `N` components (indices,
/// joints), of types U8, U16 or U32, not normalized, exactly (no f32 on
/// the way).
pub(crate) fn integers<const N: usize>(
    src: &Source,
    at: &str,
    a: &gltf::Accessor<'_>,
    what: &'static str,
    want: &'static str,
    types: &[DataType],
) -> Result<Vec<[u32; N]>, GltfError> {
    let named = &format!("{at} (accessors[{}])", a.index());
    if a.normalized() {
        return Err(src.error(
            named,
            ErrorKind::Type {
                what,
                got: type_name(a),
                want,
            },
        ));
    }
    let count = shape::<N>(src, named, a, what, want, types)?;
    let t = a.data_type();
    if t == DataType::U32 && a.sparse().is_some() {
        return Err(src.error(
            format!("{named}.sparse"),
            ErrorKind::Type {
                what,
                got: "sparse, of UNSIGNED_INT".into(),
                want: "a sparse accessor of bytes or shorts",
            },
        ));
    }
    read(src, named, a, count, |b| match t {
        DataType::U8 => u32::from(b[0]),
        DataType::U16 => u32::from(u16::from_le_bytes([b[0], b[1]])),
        // U32 (`shape` allowed no other).
        _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
    })
}

/// The `count` elements of accessor `a` (its shape already checked), each
/// component decoded from its bytes by `component`: zeros without a view,
/// then its view's elements (strided), then its sparse substitutions, every
/// byte range checked before it is read.
fn read<T: Copy + Default, const N: usize>(
    src: &Source,
    at: &str,
    a: &gltf::Accessor<'_>,
    count: usize,
    component: impl Fn(&[u8]) -> T,
) -> Result<Vec<[T; N]>, GltfError> {
    let size = a.data_type().size();
    let elem = size * N;
    let decode = |o: &mut [T; N], b: &[u8]| {
        for (k, v) in o.iter_mut().enumerate() {
            *v = component(&b[k * size..]);
        }
    };
    let mut out = vec![[T::default(); N]; count];
    if let Some(view) = a.view() {
        // The attributes read here are vectors and scalars (and MAT4 of
        // floats), whose elements are `elem` bytes, packed or strided.
        let stride = view.stride().unwrap_or(elem);
        for (o, b) in out
            .iter_mut()
            .zip(elements(src, at, &view, a.offset(), count, elem, stride)?)
        {
            decode(o, b);
        }
    }
    if let Some(sparse) = a.sparse() {
        let at = format!("{at}.sparse");
        let n = sparse.count();
        if n > count {
            return Err(src.error(
                &at,
                ErrorKind::TooMany {
                    what: "sparse substitutions",
                    count: n as u64,
                    limit: count as u64,
                },
            ));
        }
        let indices = sparse.indices();
        let isize = match indices.index_type() {
            gltf::accessor::sparse::IndexType::U8 => 1,
            gltf::accessor::sparse::IndexType::U16 => 2,
            gltf::accessor::sparse::IndexType::U32 => 4,
        };
        let idx: Vec<usize> = elements(
            src,
            &format!("{at}.indices"),
            &indices.view(),
            indices.offset(),
            n,
            isize,
            isize,
        )?
        .map(|b| match isize {
            1 => usize::from(b[0]),
            2 => usize::from(u16::from_le_bytes([b[0], b[1]])),
            _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize,
        })
        .collect();
        let values = sparse.values();
        let vals = elements(
            src,
            &format!("{at}.values"),
            &values.view(),
            values.offset(),
            n,
            elem,
            elem,
        )?;
        for (k, (i, b)) in idx.into_iter().zip(vals).enumerate() {
            let Some(o) = out.get_mut(i) else {
                return Err(src.error(
                    format!("{at}.indices"),
                    ErrorKind::Index {
                        index: i as u32,
                        at: k,
                        vertices: count,
                    },
                ));
            };
            decode(o, b);
        }
    }
    Ok(out)
}
