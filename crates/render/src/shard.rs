//! Shards: one part of an image rendered on its own, stored as an EXR file that says what it
//! is a part of, and the merge of all parts back into the [`Frame`].
//!
//! Which rows belong to part `k` of `n` is a pure function of the image height and `n`
//! ([`LAYOUT`]). A shard file's display window is the whole image; each run of its rows is
//! one EXR part whose data window is that run, in lossless f32 RGB. Every header carries the
//! attributes that identify the image: the scene's content hash, the options that change
//! pixels, the part `k/n`, the layout and lumen's version. [`merge`] refuses parts that do not
//! belong together, are missing or come twice, so a merged image is always the one a single
//! render gives.

use std::path::{Path, PathBuf};

use exr::meta::attribute::{AttributeValue, SampleType, Text};
use exr::meta::header::Header;
use exr::prelude::{
    Encoding, Image, ImageAttributes, IntegerBounds, Layer, LayerAttributes, ReadChannels,
    ReadLayers, SmallVec, SpecificChannels, Vec2, WritableImage,
};
use glam::Vec3;

use crate::frame::{Frame, RowFrame};
use crate::output::{write_atomically, OutputError};

/// How an image's rows are dealt to parts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// Part `k` is one contiguous band of rows, `k · h / n` up to `(k + 1) · h / n`.
    Bands,
    /// Bands of up to `rows` rows dealt round-robin (band `b` to part `b mod n`), made
    /// thinner for small images so that every part gets about four bands or more.
    Interleaved {
        /// Most rows in one band.
        rows: u32,
    },
}

/// The layout lumen uses: interleaved bands of 8 rows balanced a 4-way split of the
/// 1M-triangle blob best (`docs/scale-out.md`).
pub const LAYOUT: Layout = Layout::Interleaved { rows: 8 };

impl Layout {
    /// The rows of part `k` of `n` of an image `height` rows high, in increasing order.
    /// The parts `0..n` cover every row exactly once; a part may be empty when `n > height`.
    pub fn rows(self, height: u32, n: u32, k: u32) -> Vec<u32> {
        if n == 0 || k >= n {
            return Vec::new();
        }
        match self {
            Layout::Bands => {
                let edge = |k: u32| (u64::from(k) * u64::from(height) / u64::from(n)) as u32;
                (edge(k)..edge(k + 1)).collect()
            }
            Layout::Interleaved { rows } => {
                // At most `rows`, at most a quarter of a part's share, at least 1.
                let band = (height / n.saturating_mul(4)).clamp(1, rows.max(1));
                (0..height).filter(|j| (j / band) % n == k).collect()
            }
        }
    }

    /// The layout's name, as shard files record it.
    pub fn name(self) -> String {
        match self {
            Layout::Bands => "bands".into(),
            Layout::Interleaved { rows } => format!("interleaved-{rows}"),
        }
    }
}

/// What a shard is a part of, and which part: everything that must agree for parts to merge.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ShardMeta {
    /// The scene's content hash.
    pub scene: String,
    /// The render options that change pixels, as text (`spp=1 adaptive=off precision=f32`).
    pub options: String,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// This part (0-based).
    pub k: u32,
    /// Number of parts.
    pub n: u32,
    /// The layout's name ([`Layout::name`]).
    pub layout: String,
    /// The version of lumen that rendered it.
    pub version: String,
}

impl ShardMeta {
    /// The rows this part holds (by [`LAYOUT`]).
    pub fn rows(&self) -> Vec<u32> {
        LAYOUT.rows(self.height, self.n, self.k)
    }
}

/// Why a shard file could not be written or read, or is not a shard.
#[derive(Debug, thiserror::Error)]
pub enum ShardError {
    /// The EXR library failed (unreadable file, not an EXR, truncated).
    #[error("{}: {source}", path.display())]
    Exr {
        /// The file.
        path: PathBuf,
        /// The library's error.
        source: exr::error::Error,
    },
    /// Writing failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// An EXR that is not a lumen shard, or one whose content does not match its attributes.
    #[error("{}: not a lumen shard: {why}", path.display())]
    NotAShard {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        why: NotShard,
    },
}

/// What makes an EXR not a lumen shard.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum NotShard {
    /// The file has no parts.
    #[error("no parts")]
    NoParts,
    /// Parts with different shard attributes.
    #[error("its parts carry different attributes")]
    MixedAttributes,
    /// A part whose channels are not three of `f32`.
    #[error("not three f32 channels")]
    Channels,
    /// Data windows that are not the rows of the part the attributes name.
    #[error("its data windows are not the rows of part {k}/{n}")]
    Windows {
        /// The part.
        k: u32,
        /// Of how many.
        n: u32,
    },
    /// Pixels that do not fill the rows.
    #[error("its pixels do not fill its rows")]
    Pixels,
    /// No shard attribute.
    #[error("no {} attribute", ATTRIBUTE)]
    NoAttribute,
    /// The shard attribute lacks an entry.
    #[error("no {} in its {} attribute", .0, ATTRIBUTE)]
    NoEntry(&'static str),
    /// The part entry is not `k/n`.
    #[error("{} is {:?}", PART, .0)]
    Part(String),
    /// The part is not below the count, or the display window is not at the origin.
    #[error("{} is {part:?} in a display window at {position:?}", PART)]
    Window {
        /// The part entry.
        part: String,
        /// The display window's position.
        position: Vec2<i32>,
    },
}

/// Why shards could not be merged.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// A file is not a readable shard.
    #[error(transparent)]
    Shard(#[from] ShardError),
    /// No shard was given.
    #[error("no shards to merge")]
    Empty,
    /// A shard belongs to another image than the first one.
    #[error("{}: {what} is {found}, but {} has {expected}: it is part of another render", path.display(), first.display())]
    Foreign {
        /// The shard at fault.
        path: PathBuf,
        /// The first shard, which the others are compared with.
        first: PathBuf,
        /// What differs.
        what: &'static str,
        /// The first shard's value.
        expected: String,
        /// This shard's value.
        found: String,
    },
    /// The same part was given twice.
    #[error("part {k}/{n} is given twice: {} and {}", first.display(), second.display())]
    Duplicate {
        /// The part.
        k: u32,
        /// Number of parts.
        n: u32,
        /// One file.
        first: PathBuf,
        /// The other.
        second: PathBuf,
    },
    /// Parts are missing.
    #[error("missing part{} {} of {n}", if missing.len() == 1 { "" } else { "s" }, list(missing, *n))]
    Missing {
        /// The missing parts.
        missing: Vec<u32>,
        /// Number of parts.
        n: u32,
    },
}

fn list(parts: &[u32], n: u32) -> String {
    parts
        .iter()
        .map(|k| format!("{k}/{n}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The one custom attribute of every header of a shard file: `key: value` lines. One attribute
/// rather than five because the EXR library keeps custom attributes in a `HashMap`, whose
/// order (and so the file's bytes) would change from run to run.
const ATTRIBUTE: &str = "lumen.shard";
/// The keys of its lines.
const SCENE: &str = "scene";
const OPTIONS: &str = "options";
const PART: &str = "part";
const LAYOUT_ATTR: &str = "layout";
const VERSION: &str = "version";
/// The name of the one 1x1 placeholder part of an empty shard (EXR has no empty parts).
const EMPTY: &str = "empty";

/// Encodes `part` as a shard file's bytes, in memory.
pub fn encode_shard(meta: &ShardMeta, part: &RowFrame) -> Result<Vec<u8>, exr::error::Error> {
    let display = IntegerBounds::from_dimensions((meta.width as usize, meta.height as usize));
    let mut attributes = ImageAttributes::new(display);
    let part_name = format!("{}/{}", meta.k, meta.n);
    let lines: Vec<String> = [
        (SCENE, meta.scene.as_str()),
        (OPTIONS, meta.options.as_str()),
        (PART, part_name.as_str()),
        (LAYOUT_ATTR, meta.layout.as_str()),
        (VERSION, meta.version.as_str()),
    ]
    .iter()
    .map(|(key, value)| format!("{key}: {value}"))
    .collect();
    let value = AttributeValue::Text(Text::from(lines.join("\n").as_str()));
    attributes.other.insert(Text::from(ATTRIBUTE), value);
    let w = part.width as usize;
    let encoding = Encoding::SMALL_LOSSLESS;
    let mut layers = SmallVec::new();
    for (start, first, count) in runs(&part.rows) {
        let mut own =
            LayerAttributes::named(format!("rows {first}-{}", first + count - 1).as_str());
        own.layer_position = Vec2(0, first as i32);
        let pixels = &part.pixels[start * w..(start + count as usize) * w];
        let channels = SpecificChannels::rgb(rgb_of(pixels, w));
        layers.push(Layer::new((w, count as usize), own, encoding, channels));
    }
    let black = [Vec3::ZERO];
    if layers.is_empty() {
        let channels = SpecificChannels::rgb(rgb_of(&black, 1));
        layers.push(Layer::new(
            (1, 1),
            LayerAttributes::named(EMPTY),
            encoding,
            channels,
        ));
    }
    let image = Image::from_layers(attributes, layers);
    let mut bytes = std::io::Cursor::new(Vec::new());
    image.write().to_buffered(&mut bytes)?;
    Ok(bytes.into_inner())
}

/// The pixel at a position of a run of rows `width` wide, as the EXR writer asks for it.
fn rgb_of(pixels: &[Vec3], width: usize) -> impl Fn(Vec2<usize>) -> (f32, f32, f32) + Sync + '_ {
    move |p| {
        let v = pixels[p.y() * width + p.x()];
        (v.x, v.y, v.z)
    }
}

/// Writes `part` as a shard file at `path`, atomically (as every lumen output).
pub fn write_shard(path: &Path, meta: &ShardMeta, part: &RowFrame) -> Result<(), ShardError> {
    let bytes = encode_shard(meta, part).map_err(|source| ShardError::Exr {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(write_atomically(path, &bytes)?)
}

/// Runs of consecutive rows: `(index of the first in rows, first row, count)`.
fn runs(rows: &[u32]) -> Vec<(usize, u32, u32)> {
    let mut out: Vec<(usize, u32, u32)> = Vec::new();
    for (i, &j) in rows.iter().enumerate() {
        match out.last_mut() {
            Some((_, first, count)) if *first + *count == j => *count += 1,
            _ => out.push((i, j, 1)),
        }
    }
    out
}

/// Reads a shard file's attributes, checking that its parts are exactly its rows.
pub fn read_meta(path: &Path) -> Result<ShardMeta, ShardError> {
    let meta =
        exr::meta::MetaData::read_from_file(path, false).map_err(|source| ShardError::Exr {
            path: path.to_path_buf(),
            source,
        })?;
    let headers = &meta.headers;
    let not = |why: NotShard| ShardError::NotAShard {
        path: path.to_path_buf(),
        why,
    };
    let first = headers.first().ok_or_else(|| not(NotShard::NoParts))?;
    let shard = meta_of(first).map_err(not)?;
    let expected = runs(&shard.rows());
    for header in headers.iter() {
        if meta_of(header).as_ref() != Ok(&shard) {
            return Err(not(NotShard::MixedAttributes));
        }
        let f32_rgb = header.channels.list.len() == 3
            && header
                .channels
                .list
                .iter()
                .all(|c| c.sample_type == SampleType::F32);
        if !f32_rgb {
            return Err(not(NotShard::Channels));
        }
    }
    let found: Vec<(u32, u32)> = headers
        .iter()
        .filter(|h| !is_empty_part(h))
        .map(|h| {
            (
                h.own_attributes.layer_position.y() as u32,
                h.layer_size.height() as u32,
            )
        })
        .collect();
    let wanted: Vec<(u32, u32)> = expected.iter().map(|&(_, j, c)| (j, c)).collect();
    let widths_ok = headers.iter().filter(|h| !is_empty_part(h)).all(|h| {
        h.layer_size.width() == shard.width as usize && h.own_attributes.layer_position.x() == 0
    });
    if found != wanted || !widths_ok || (wanted.is_empty() && headers.len() != 1) {
        return Err(not(NotShard::Windows {
            k: shard.k,
            n: shard.n,
        }));
    }
    Ok(shard)
}

fn is_empty_part(header: &Header) -> bool {
    header
        .own_attributes
        .layer_name
        .as_ref()
        .map(|t| t.to_string())
        .as_deref()
        == Some(EMPTY)
}

/// The shard attributes of one header.
fn meta_of(header: &Header) -> Result<ShardMeta, NotShard> {
    let attrs = &header.shared_attributes;
    // The reader files custom attributes with the part's own ones.
    let key = Text::from(ATTRIBUTE);
    let all = match attrs
        .other
        .get(&key)
        .or_else(|| header.own_attributes.other.get(&key))
    {
        Some(AttributeValue::Text(t)) => t.to_string(),
        _ => return Err(NotShard::NoAttribute),
    };
    let text = |name: &'static str| -> Result<String, NotShard> {
        all.lines()
            .find_map(|line| line.strip_prefix(name)?.strip_prefix(": "))
            .map(str::to_string)
            .ok_or(NotShard::NoEntry(name))
    };
    let part = text(PART)?;
    let bad_part = || NotShard::Part(part.clone());
    let parse = |s: &str| s.parse::<u32>().map_err(|_| bad_part());
    let (k, n) = part.split_once('/').ok_or_else(bad_part)?;
    let (k, n) = (parse(k)?, parse(n)?);
    let window = attrs.display_window;
    if window.position != Vec2(0, 0) || k >= n {
        return Err(NotShard::Window {
            part,
            position: window.position,
        });
    }
    Ok(ShardMeta {
        scene: text(SCENE)?,
        options: text(OPTIONS)?,
        width: window.size.width() as u32,
        height: window.size.height() as u32,
        k,
        n,
        layout: text(LAYOUT_ATTR)?,
        version: text(VERSION)?,
    })
}

/// Reads a shard's rows: `(meta, part)` with the pixels of the rows [`ShardMeta::rows`] names.
pub fn read_shard(path: &Path) -> Result<(ShardMeta, RowFrame), ShardError> {
    let meta = read_meta(path)?;
    let exr_error = |source| ShardError::Exr {
        path: path.to_path_buf(),
        source,
    };
    let w = meta.width as usize;
    let image = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .rgb_channels(
            |size, _| (size.width(), vec![Vec3::ZERO; size.area()]),
            |(width, pixels): &mut (usize, Vec<Vec3>),
             p: Vec2<usize>,
             (r, g, b): (f32, f32, f32)| {
                pixels[p.y() * *width + p.x()] = Vec3::new(r, g, b);
            },
        )
        .all_layers()
        .all_attributes()
        .from_file(path)
        .map_err(exr_error)?;
    let rows = meta.rows();
    let mut pixels = Vec::with_capacity(rows.len() * w);
    for layer in image.layer_data.iter() {
        if layer
            .attributes
            .layer_name
            .as_ref()
            .map(|t| t.to_string())
            .as_deref()
            != Some(EMPTY)
        {
            pixels.extend_from_slice(&layer.channel_data.pixels.1);
        }
    }
    if pixels.len() != rows.len() * w {
        return Err(ShardError::NotAShard {
            path: path.to_path_buf(),
            why: NotShard::Pixels,
        });
    }
    let part = RowFrame {
        width: meta.width,
        height: meta.height,
        rows,
        pixels,
    };
    Ok((meta, part))
}

/// Checks that the shards at `paths` are all the parts of one image, each exactly once, and
/// returns their metadata in the order of `paths`.
pub fn check_parts(paths: &[PathBuf]) -> Result<Vec<ShardMeta>, MergeError> {
    let metas = paths
        .iter()
        .map(|p| read_meta(p))
        .collect::<Result<Vec<_>, _>>()?;
    let (Some(first), Some(first_path)) = (metas.first(), paths.first()) else {
        return Err(MergeError::Empty);
    };
    let mut seen: Vec<Option<&Path>> = vec![None; first.n as usize];
    for (meta, path) in metas.iter().zip(paths) {
        let size = |m: &ShardMeta| format!("{}x{}", m.width, m.height);
        let checks: [(&'static str, String, String); 5] = [
            ("the scene hash", first.scene.clone(), meta.scene.clone()),
            ("the options", first.options.clone(), meta.options.clone()),
            ("the image size", size(first), size(meta)),
            (
                "the number of parts",
                first.n.to_string(),
                meta.n.to_string(),
            ),
            (
                "the lumen version and layout",
                version(first),
                version(meta),
            ),
        ];
        if let Some((what, expected, found)) = checks.into_iter().find(|(_, a, b)| a != b) {
            return Err(MergeError::Foreign {
                path: path.clone(),
                first: first_path.clone(),
                what,
                expected,
                found,
            });
        }
        match seen[meta.k as usize] {
            Some(earlier) => {
                return Err(MergeError::Duplicate {
                    k: meta.k,
                    n: meta.n,
                    first: earlier.to_path_buf(),
                    second: path.clone(),
                })
            }
            None => seen[meta.k as usize] = Some(path),
        }
    }
    let missing: Vec<u32> = (0..first.n)
        .filter(|&k| seen[k as usize].is_none())
        .collect();
    if !missing.is_empty() {
        return Err(MergeError::Missing {
            missing,
            n: first.n,
        });
    }
    Ok(metas)
}

fn version(m: &ShardMeta) -> String {
    format!("{} ({})", m.version, m.layout)
}

/// Merges the shards at `paths` into the whole image, after [`check_parts`]; one shard is
/// held in memory at a time beside the image.
pub fn merge(paths: &[PathBuf]) -> Result<Frame, MergeError> {
    let metas = check_parts(paths)?;
    let first = metas.first().ok_or(MergeError::Empty)?;
    let mut frame = Frame::filled(first.width, first.height, Vec3::ZERO);
    let w = first.width as usize;
    for path in paths {
        let (_, part) = read_shard(path)?;
        for (r, &j) in part.rows.iter().enumerate() {
            let row = j as usize * w;
            frame.pixels[row..row + w].copy_from_slice(&part.pixels[r * w..(r + 1) * w]);
        }
    }
    Ok(frame)
}

/// Whether `path` holds a complete, decodable PNG or EXR image of `width x height` (what
/// `--skip-existing` keeps of a frame; an earlier crash cannot leave a partial one, since
/// outputs are written atomically, but another program might).
pub fn image_is_complete(path: &Path, width: u32, height: u32) -> bool {
    image::ImageReader::open(path)
        .ok()
        .and_then(|r| r.with_guessed_format().ok())
        .and_then(|r| r.decode().ok())
        .is_some_and(|img| img.width() == width && img.height() == height)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every row in exactly one part, for both layouts and awkward sizes.
    #[test]
    fn parts_cover_every_row_once() {
        for layout in [Layout::Bands, LAYOUT, Layout::Interleaved { rows: 3 }] {
            for height in [1, 2, 7, 30, 1080] {
                for n in [1, 2, 3, 4, 7, 31, 2000] {
                    let mut count = vec![0u32; height as usize];
                    for k in 0..n {
                        let rows = layout.rows(height, n, k);
                        assert!(
                            rows.windows(2).all(|w| w[0] < w[1]),
                            "{layout:?} {height} {n}"
                        );
                        for j in rows {
                            count[j as usize] += 1;
                        }
                    }
                    assert!(count.iter().all(|&c| c == 1), "{layout:?} {height} {n}");
                }
            }
        }
    }

    #[test]
    fn layouts_deal_rows_as_documented() {
        assert_eq!(Layout::Bands.rows(10, 3, 1), vec![3, 4, 5]);
        assert_eq!(Layout::Bands.rows(10, 3, 2), vec![6, 7, 8, 9]);
        // 1080 rows in 4 parts: bands of 8 (1080 / 16 > 8), band b to part b mod 4.
        let part1 = LAYOUT.rows(1080, 4, 1);
        assert_eq!(&part1[..9], &[8, 9, 10, 11, 12, 13, 14, 15, 40]);
        assert_eq!(part1.len(), 272); // bands 1, 5, ..., 133: 34 bands of 8
                                      // 30 rows in 7 parts: bands of 1 row (30 / 28 = 1).
        assert_eq!(LAYOUT.rows(30, 7, 2), vec![2, 9, 16, 23]);
        assert!(LAYOUT.rows(3, 5, 4).is_empty());
    }

    #[test]
    fn runs_join_consecutive_rows() {
        assert_eq!(
            runs(&[0, 1, 2, 5, 6, 9]),
            vec![(0, 0, 3), (3, 5, 2), (5, 9, 1)]
        );
        assert!(runs(&[]).is_empty());
    }

    fn meta(k: u32, n: u32) -> ShardMeta {
        ShardMeta {
            scene: "abc".into(),
            options: "spp=1".into(),
            width: 5,
            height: 6,
            k,
            n,
            layout: LAYOUT.name(),
            version: "0.1.0".into(),
        }
    }

    fn part(meta: &ShardMeta) -> RowFrame {
        let rows = meta.rows();
        let pixels = rows
            .iter()
            .flat_map(|&j| {
                (0..meta.width).map(move |i| Vec3::new(i as f32, j as f32, 0.1 * (i * j) as f32))
            })
            .collect();
        RowFrame {
            width: meta.width,
            height: meta.height,
            rows,
            pixels,
        }
    }

    #[test]
    fn shards_round_trip_and_merge() {
        let dir = tempfile::tempdir().unwrap();
        for n in [1, 4, 9] {
            let paths: Vec<PathBuf> = (0..n)
                .map(|k| {
                    let m = meta(k, n);
                    let path = dir.path().join(format!("s{k}of{n}.exr"));
                    write_shard(&path, &m, &part(&m)).unwrap();
                    assert_eq!(read_shard(&path).unwrap(), (m.clone(), part(&m)));
                    path
                })
                .collect();
            let frame = merge(&paths).unwrap();
            for j in 0..6 {
                for i in 0..5 {
                    assert_eq!(
                        frame.pixel(i, j),
                        Vec3::new(i as f32, j as f32, 0.1 * (i * j) as f32)
                    );
                }
            }
        }
    }
}
