//! Orthographic splatting of coloured points with a depth buffer.

use glam::DVec3;

/// An 8-bit RGB image, rows top to bottom.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width * height * 3` bytes.
    pub rgb: Vec<u8>,
}

impl Image {
    /// A blank image filled with `colour`.
    pub fn new(width: usize, height: usize, colour: [u8; 3]) -> Self {
        Self {
            width,
            height,
            rgb: colour.repeat(width * height),
        }
    }

    /// Copies `other` into this image with its top-left corner at `(x, y)` (clipped).
    pub fn blit(&mut self, other: &Image, x: usize, y: usize) {
        for row in 0..other.height.min(self.height.saturating_sub(y)) {
            let w = other.width.min(self.width.saturating_sub(x));
            let src = &other.rgb[row * other.width * 3..(row * other.width + w) * 3];
            let start = ((y + row) * self.width + x) * 3;
            self.rgb[start..start + w * 3].copy_from_slice(src);
        }
    }
}

/// Which way the camera looks (the body faces +Z, its left is +X).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// From the front (camera on +Z).
    Front,
    /// From the body's left side (camera on +X).
    Side,
    /// From behind (camera on -Z).
    Back,
}

/// Renders points (any unit, +Y up) into a `width` x `height` image, framing the box
/// `[lo, hi]` with a margin. Nearer points win; each point is a square splat of `radius` pixels.
pub fn render_points(
    points: &[DVec3],
    colours: &[[u8; 3]],
    view: View,
    (lo, hi): (DVec3, DVec3),
    width: usize,
    height: usize,
    radius: i32,
) -> Image {
    let mut image = Image::new(width, height, [28, 30, 34]);
    // Screen x, screen y (up), depth towards the camera.
    let project = |p: DVec3| match view {
        View::Front => (p.x, p.y, p.z),
        View::Side => (-p.z, p.y, p.x),
        View::Back => (-p.x, p.y, -p.z),
    };
    let (lx, ly, _) = project(lo);
    let (hx, hy, _) = project(hi);
    let (x0, x1) = (lx.min(hx), lx.max(hx));
    let (y0, y1) = (ly.min(hy), ly.max(hy));
    let scale = ((width as f64 * 0.92) / (x1 - x0).max(1e-9))
        .min((height as f64 * 0.92) / (y1 - y0).max(1e-9));
    let cx = 0.5 * (x0 + x1);
    let cy = 0.5 * (y0 + y1);
    let mut depth = vec![f64::NEG_INFINITY; width * height];
    for (p, c) in points.iter().zip(colours) {
        let (sx, sy, d) = project(*p);
        let px = (width as f64 * 0.5 + (sx - cx) * scale).round() as i32;
        let py = (height as f64 * 0.5 - (sy - cy) * scale).round() as i32;
        for dy in -radius..=radius {
            for dx in -radius..=radius {
                let (x, y) = (px + dx, py + dy);
                if x < 0 || y < 0 || x >= width as i32 || y >= height as i32 {
                    continue;
                }
                let i = y as usize * width + x as usize;
                if d > depth[i] {
                    depth[i] = d;
                    image.rgb[3 * i..3 * i + 3].copy_from_slice(c);
                }
            }
        }
    }
    image
}

/// A grid of views: one column per point set (e.g. frames of a sequence), one row per view, all
/// framed alike (on the box `[lo, hi]`, e.g. the subject's) so motion shows. Panels are `panel`
/// pixels wide and `1.5 * panel` high.
pub fn contact_sheet(
    sets: &[(&[DVec3], &[[u8; 3]])],
    views: &[View],
    panel: usize,
    (lo, hi): (DVec3, DVec3),
) -> Image {
    // Frame every view alike: the box made as deep and wide as the larger of the two, and
    // two thirds as wide as high (the panel's shape).
    let centre = (lo + hi) * 0.5;
    let size = hi - lo;
    let across = size.x.max(size.z).max(size.y / 1.5);
    let half = DVec3::new(across, across * 1.5, across) * 0.5;
    let (lo, hi) = (centre - half, centre + half);
    let (w, h) = (panel, panel * 3 / 2);
    let count: usize = sets.iter().map(|(p, _)| p.len()).max().unwrap_or(1);
    // Splats big enough to close the gaps between points at this resolution.
    let density = (count as f64 / 150_000.0).max(1e-3);
    let radius = ((w as f64 / 320.0) / density.sqrt())
        .round()
        .clamp(1.0, 6.0) as i32;
    let mut sheet = Image::new(w * sets.len().max(1), h * views.len().max(1), [0, 0, 0]);
    for (col, (points, colours)) in sets.iter().enumerate() {
        for (row, view) in views.iter().enumerate() {
            let img = render_points(points, colours, *view, (lo, hi), w, h, radius);
            sheet.blit(&img, col * w, row * h);
        }
    }
    sheet
}
