//! What the segmentation reads per frame: the scan points and, when the scan has them, their
//! 8-bit sRGB colours (borrowed, in the layout the reader produced).

use glam::DVec3;

/// Per-point 8-bit sRGB colours, as read (RGB or RGBA; alpha is ignored).
#[derive(Clone, Copy, Debug)]
pub enum Colours<'a> {
    /// `[r, g, b]` per point.
    Rgb(&'a [[u8; 3]]),
    /// `[r, g, b, a]` per point (the PLY reader's layout).
    Rgba(&'a [[u8; 4]]),
}

impl Colours<'_> {
    /// Number of colours.
    pub fn len(&self) -> usize {
        match self {
            Colours::Rgb(c) => c.len(),
            Colours::Rgba(c) => c.len(),
        }
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The RGB of point `i` (`i < len()`).
    pub fn rgb(&self, i: usize) -> [u8; 3] {
        match self {
            Colours::Rgb(c) => c[i],
            Colours::Rgba(c) => [c[i][0], c[i][1], c[i][2]],
        }
    }
}

/// One frame of the sequence: its scan points (metres, the model's frame: +Y up, facing +Z, as
/// the alignment) and their colours, if the scan has any.
#[derive(Clone, Copy, Debug)]
pub struct FrameColours<'a> {
    /// Scan points.
    pub points: &'a [DVec3],
    /// One colour per point, or `None`.
    pub colours: Option<Colours<'a>>,
}
