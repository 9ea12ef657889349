//! Colours and arrow styles.

/// An sRGB colour with straight (not premultiplied) alpha, 8 bits per channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Color {
    /// Red, 0..=255.
    pub r: u8,
    /// Green, 0..=255.
    pub g: u8,
    /// Blue, 0..=255.
    pub b: u8,
    /// Alpha (opacity), 0 = invisible, 255 = opaque.
    pub a: u8,
}

impl Color {
    /// Fully transparent black.
    pub const TRANSPARENT: Color = Color::rgba(0, 0, 0, 0);
    /// Opaque black.
    pub const BLACK: Color = Color::rgb(0, 0, 0);
    /// Opaque white.
    pub const WHITE: Color = Color::rgb(255, 255, 255);
    /// Opaque mid grey.
    pub const GRAY: Color = Color::rgb(128, 128, 128);
    /// Opaque red.
    pub const RED: Color = Color::rgb(255, 0, 0);
    /// Opaque green.
    pub const GREEN: Color = Color::rgb(0, 255, 0);
    /// Opaque blue.
    pub const BLUE: Color = Color::rgb(0, 0, 255);
    /// Opaque yellow.
    pub const YELLOW: Color = Color::rgb(255, 255, 0);
    /// Opaque cyan.
    pub const CYAN: Color = Color::rgb(0, 255, 255);
    /// Opaque magenta.
    pub const MAGENTA: Color = Color::rgb(255, 0, 255);
    /// Opaque orange.
    pub const ORANGE: Color = Color::rgb(255, 140, 0);

    /// An opaque colour.
    pub const fn rgb(r: u8, g: u8, b: u8) -> Color {
        Color { r, g, b, a: 255 }
    }

    /// A colour with the given alpha.
    pub const fn rgba(r: u8, g: u8, b: u8, a: u8) -> Color {
        Color { r, g, b, a }
    }

    /// The same colour with another alpha.
    pub const fn with_alpha(self, a: u8) -> Color {
        Color { a, ..self }
    }
}

/// How an arrow (or a marker) is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArrowStyle {
    /// Colour; its alpha fades the whole arrow uniformly (shaft and head do not double up).
    pub color: Color,
    /// Shaft (and marker outline) width in pixels; a non-finite or non-positive width means 1.
    pub width: f32,
    /// Whether the shaft is dashed (the head stays solid).
    pub dashed: bool,
    /// Head length in pixels (0 = no head); also sets the marker size.
    pub head: f32,
}

impl ArrowStyle {
    /// A solid arrow of the given colour, 2 px wide with an 8 px head.
    pub const fn new(color: Color) -> ArrowStyle {
        ArrowStyle {
            color,
            width: 2.0,
            dashed: false,
            head: 8.0,
        }
    }

    /// The same style with another colour.
    pub const fn with_color(self, color: Color) -> ArrowStyle {
        ArrowStyle { color, ..self }
    }

    /// The same style with another shaft width.
    pub const fn with_width(self, width: f32) -> ArrowStyle {
        ArrowStyle { width, ..self }
    }

    /// The same style, dashed or not.
    pub const fn with_dashed(self, dashed: bool) -> ArrowStyle {
        ArrowStyle { dashed, ..self }
    }

    /// The same style with another head length.
    pub const fn with_head(self, head: f32) -> ArrowStyle {
        ArrowStyle { head, ..self }
    }
}

impl Default for ArrowStyle {
    /// A solid white arrow, 2 px wide with an 8 px head.
    fn default() -> ArrowStyle {
        ArrowStyle::new(Color::WHITE)
    }
}

/// Alpha of the vectors of a [`VectorKind`] drawn as occluded.
pub const OCCLUDED_ALPHA: u8 = 120;

/// The vectors of the luminance model that an overlay shows, each with a fixed colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VectorKind {
    /// `n`, the face-forwarded unit normal (cyan).
    Normal,
    /// `n` where the geometric normal had to be flipped to face the ray (magenta).
    FlippedNormal,
    /// `ld`, the direction the light falls along (yellow).
    Light,
    /// `dr`, `ld` mirrored about the surface (green).
    Reflection,
}

impl VectorKind {
    /// Every kind, in legend order.
    pub const ALL: [VectorKind; 4] = [
        VectorKind::Normal,
        VectorKind::FlippedNormal,
        VectorKind::Light,
        VectorKind::Reflection,
    ];

    /// The kind's fixed, opaque colour.
    pub fn color(self) -> Color {
        match self {
            VectorKind::Normal => Color::rgb(0, 200, 255),
            VectorKind::FlippedNormal => Color::rgb(255, 0, 220),
            VectorKind::Light => Color::rgb(255, 220, 0),
            VectorKind::Reflection => Color::rgb(40, 220, 70),
        }
    }

    /// The kind's arrow style; an occluded vector is dashed and faded to [`OCCLUDED_ALPHA`].
    pub fn style(self, occluded: bool) -> ArrowStyle {
        let color = self.color();
        ArrowStyle {
            color: if occluded {
                color.with_alpha(OCCLUDED_ALPHA)
            } else {
                color
            },
            width: 2.0,
            dashed: occluded,
            head: 8.0,
        }
    }

    /// A short ASCII legend label.
    pub fn label(self) -> &'static str {
        match self {
            VectorKind::Normal => "n normal",
            VectorKind::FlippedNormal => "n flipped",
            VectorKind::Light => "ld light",
            VectorKind::Reflection => "dr reflection",
        }
    }

    /// The legend entries `(label, colour)` of every kind, for [`Overlay::legend`](crate::Overlay::legend).
    pub fn legend_entries() -> [(&'static str, Color); 4] {
        VectorKind::ALL.map(|k| (k.label(), k.color()))
    }
}

/// The shape of a [`marker`](crate::Overlay::marker).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MarkerShape {
    /// A circle outline (e.g. a light position).
    Circle,
    /// A diagonal cross (an "x").
    Cross,
    /// A diamond outline (e.g. a flipped normal).
    Diamond,
    /// A filled disc.
    Dot,
}

/// A corner of the image, where a legend goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Corner {
    /// Top left (the default).
    #[default]
    TopLeft,
    /// Top right.
    TopRight,
    /// Bottom left.
    BottomLeft,
    /// Bottom right.
    BottomRight,
}
