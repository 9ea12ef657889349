//! The packets of tev's IPC protocol, as bytes.
//!
//! Every packet is `u32` total length (itself included), `i8` type, then fields: booleans as
//! one byte, strings NUL-terminated UTF-8, integers `i32` (offsets and strides `i64`), pixel
//! values `f32`, all little-endian. The layouts follow tev's `IpcPacket` (`src/Ipc.cpp`).

/// The packet types this crate sends (tev's `IpcPacket::EType`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Kind {
    /// Read an image from its file again.
    ReloadImage = 1,
    /// Close an image.
    CloseImage = 2,
    /// Create an empty image with named channels.
    CreateImage = 4,
    /// Set a rectangle of pixels (version 3: with per-channel offsets and strides).
    UpdateImage = 6,
    /// Open an image file (version 2: path and channel selector apart).
    OpenImage = 7,
}

/// A rectangle of pixels, `x` and `y` its top-left corner.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rect {
    /// Left column.
    pub x: u32,
    /// Top row.
    pub y: u32,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

impl Rect {
    /// The whole of a `width`x`height` image.
    pub fn whole(width: u32, height: u32) -> Rect {
        Rect {
            x: 0,
            y: 0,
            width,
            height,
        }
    }
}

/// Why a packet cannot be built.
#[derive(Debug, PartialEq, Eq, thiserror::Error)]
pub enum PacketError {
    /// A name or path holds a NUL byte, which would end the string early on tev's side.
    #[error("{0:?} contains a NUL byte")]
    Nul(String),
    /// The pixel data does not match the rectangle and the channel count.
    #[error("pixel data has {got} values, the rectangle and channels need {expected}")]
    DataSize {
        /// Values the rectangle needs.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// A size or coordinate does not fit tev's 32-bit fields (packets are at most 4 GiB).
    #[error("{0} does not fit the protocol's 32-bit fields")]
    TooLarge(&'static str),
    /// An update names no channel.
    #[error("an update needs at least one channel")]
    NoChannels,
}

/// Builds one packet: the length is patched in by [`Packet::finish`].
struct Packet(Vec<u8>);

impl Packet {
    fn new(kind: Kind) -> Packet {
        let mut bytes = vec![0; 4];
        bytes.push(kind as u8);
        Packet(bytes)
    }
    fn bool(&mut self, b: bool) {
        self.0.push(u8::from(b));
    }
    fn str(&mut self, s: &str) -> Result<(), PacketError> {
        if s.contains('\0') {
            return Err(PacketError::Nul(s.to_string()));
        }
        self.0.extend_from_slice(s.as_bytes());
        self.0.push(0);
        Ok(())
    }
    fn i32(&mut self, v: u32, what: &'static str) -> Result<(), PacketError> {
        let v = i32::try_from(v).map_err(|_| PacketError::TooLarge(what))?;
        self.0.extend_from_slice(&v.to_le_bytes());
        Ok(())
    }
    fn i64(&mut self, v: usize) {
        self.0.extend_from_slice(&(v as i64).to_le_bytes());
    }
    fn finish(mut self) -> Result<Vec<u8>, PacketError> {
        let len = u32::try_from(self.0.len()).map_err(|_| PacketError::TooLarge("the packet"))?;
        self.0[..4].copy_from_slice(&len.to_le_bytes());
        Ok(self.0)
    }
}

/// `CreateImage`: an empty `width`x`height` image `name` with these channels.
pub fn create_image(
    name: &str,
    width: u32,
    height: u32,
    channels: &[&str],
    grab_focus: bool,
) -> Result<Vec<u8>, PacketError> {
    let mut p = Packet::new(Kind::CreateImage);
    p.bool(grab_focus);
    p.str(name)?;
    p.i32(width, "the width")?;
    p.i32(height, "the height")?;
    p.i32(channels.len() as u32, "the channel count")?;
    for c in channels {
        p.str(c)?;
    }
    p.finish()
}

/// `UpdateImage` (v3): the pixels of `rect`, `data` interleaved (one value per channel per
/// pixel, row-major), sent as one packet whatever its size.
pub fn update_image(
    name: &str,
    channels: &[&str],
    rect: Rect,
    data: &[f32],
    grab_focus: bool,
) -> Result<Vec<u8>, PacketError> {
    let n = channels.len();
    if n == 0 {
        return Err(PacketError::NoChannels);
    }
    let expected = rect.width as usize * rect.height as usize * n;
    if data.len() != expected {
        return Err(PacketError::DataSize {
            expected,
            got: data.len(),
        });
    }
    let mut p = Packet::new(Kind::UpdateImage);
    p.bool(grab_focus);
    p.str(name)?;
    p.i32(n as u32, "the channel count")?;
    for c in channels {
        p.str(c)?;
    }
    p.i32(rect.x, "x")?;
    p.i32(rect.y, "y")?;
    p.i32(rect.width, "the width")?;
    p.i32(rect.height, "the height")?;
    // Interleaved: channel c of pixel i sits at c + i * n.
    for c in 0..n {
        p.i64(c);
    }
    for _ in 0..n {
        p.i64(n);
    }
    p.0.reserve(data.len() * 4);
    for v in data {
        p.0.extend_from_slice(&v.to_le_bytes());
    }
    p.finish()
}

/// `CloseImage`: close image `name`.
pub fn close_image(name: &str) -> Result<Vec<u8>, PacketError> {
    let mut p = Packet::new(Kind::CloseImage);
    p.str(name)?;
    p.finish()
}

/// `OpenImage` (v2): open the file at `path` on tev's machine, showing `channel_selector`.
pub fn open_image(
    path: &str,
    channel_selector: &str,
    grab_focus: bool,
) -> Result<Vec<u8>, PacketError> {
    let mut p = Packet::new(Kind::OpenImage);
    p.bool(grab_focus);
    p.str(path)?;
    p.str(channel_selector)?;
    p.finish()
}

/// `ReloadImage`: read image `name` from its file again.
pub fn reload_image(name: &str, grab_focus: bool) -> Result<Vec<u8>, PacketError> {
    let mut p = Packet::new(Kind::ReloadImage);
    p.bool(grab_focus);
    p.str(name)?;
    p.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn close_image_is_length_type_and_string() {
        // 4 (length) + 1 (type) + "ab\0" = 8 bytes, worked out by hand from tev's layout.
        assert_eq!(close_image("ab").unwrap(), [8, 0, 0, 0, 2, b'a', b'b', 0]);
    }

    #[test]
    fn update_image_lays_out_header_offsets_strides_and_floats() {
        let bytes = update_image("i", &["R", "G"], Rect::whole(1, 1), &[1.0, -2.0], true).unwrap();
        let mut want = vec![0u8; 4];
        want.extend([6, 1, b'i', 0]);
        want.extend(2i32.to_le_bytes());
        want.extend([b'R', 0, b'G', 0]);
        for v in [0i32, 0, 1, 1] {
            want.extend(v.to_le_bytes());
        }
        for v in [0i64, 1, 2, 2] {
            want.extend(v.to_le_bytes());
        }
        want.extend(1.0f32.to_le_bytes());
        want.extend((-2.0f32).to_le_bytes());
        let len = want.len() as u32;
        want[..4].copy_from_slice(&len.to_le_bytes());
        assert_eq!(bytes, want);
    }

    #[test]
    fn bad_requests_are_errors() {
        assert_eq!(close_image("a\0b"), Err(PacketError::Nul("a\0b".into())));
        assert_eq!(
            update_image("i", &["R"], Rect::whole(2, 2), &[0.0; 3], false),
            Err(PacketError::DataSize {
                expected: 4,
                got: 3
            })
        );
        assert_eq!(
            update_image("i", &[], Rect::whole(1, 1), &[], false),
            Err(PacketError::NoChannels)
        );
        assert_eq!(
            create_image("i", u32::MAX, 1, &["R"], false),
            Err(PacketError::TooLarge("the width"))
        );
    }
}
