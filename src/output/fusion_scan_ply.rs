//! `fusion_scan.ply`: the fusion scan of section 4.2 (every observed vertex of every unposed
//! cloth alignment, canonical pose) as a point cloud in the input's units and up axis, coloured by
//! how much its alignment vertex moves across frames (standard deviation of its canonical
//! position), like Fig. 2c: blue where the cloth stays, red where it moves most.

use crate::io::convention::Convention;
use crate::io::ply::{write_ply_to_vec, Format, PlyMesh};
use crate::output::frame_mesh::units_comment;
use crate::pipeline::input::to_file;
use crate::pipeline::FusionScan;

/// Standard deviations (mm) at or above this many are drawn full red unless the scan's 95th
/// percentile is larger.
pub const MIN_COLOUR_SCALE_MM: f64 = 5.0;

/// The colour scale of `scan` (mm): the larger of [`MIN_COLOUR_SCALE_MM`] and the 95th
/// percentile of the per-vertex standard deviations, rounded up to a whole millimetre.
pub fn colour_scale_mm(scan: &FusionScan) -> f64 {
    let mut sd: Vec<f64> = scan
        .vertex_variance
        .iter()
        .map(|v| v.sqrt() * 1e3)
        .collect();
    if sd.is_empty() {
        return MIN_COLOUR_SCALE_MM;
    }
    let k = (sd.len() * 95 / 100).min(sd.len() - 1);
    let p95 = *sd.select_nth_unstable_by(k, f64::total_cmp).1;
    p95.ceil().max(MIN_COLOUR_SCALE_MM)
}

/// Blue (0) through green (1/2) to red (1).
pub fn heat_colour(t: f64) -> [u8; 4] {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        1.0
    };
    let byte = |x: f64| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
    let (r, g, b) = if t < 0.5 {
        (0.0, 2.0 * t, 1.0 - 2.0 * t)
    } else {
        (2.0 * t - 1.0, 2.0 - 2.0 * t, 0.0)
    };
    [byte(r), byte(g), byte(b), 255]
}

/// The PLY bytes.
pub fn fusion_scan_ply(scan: &FusionScan, convention: &Convention) -> Result<Vec<u8>, String> {
    let scale = colour_scale_mm(scan);
    let mesh = PlyMesh {
        positions: scan
            .points
            .iter()
            .map(|&p| to_file(convention, p))
            .collect(),
        normals: None,
        colors: Some(
            scan.point_variance()
                .map(|v| heat_colour(v.sqrt() * 1e3 / scale))
                .collect(),
        ),
        triangles: Vec::new(),
    };
    let what = format!(
        "bodyfuse fusion scan: {} points from {} unposed cloth alignments (canonical pose)",
        scan.points.len(),
        scan.frames
    );
    let colour = format!(
        "colour: standard deviation of the vertex over the frames, blue 0 mm to red >= {scale:.0} mm"
    );
    let units = units_comment(convention);
    write_ply_to_vec(&mesh, Format::BinaryLittleEndian, &[&what, &colour, &units])
        .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heat_runs_blue_to_red() {
        assert_eq!(heat_colour(0.0), [0, 0, 255, 255]);
        assert_eq!(heat_colour(1.0), [255, 0, 0, 255]);
        assert_eq!(heat_colour(0.5)[1], 255);
        assert_eq!(heat_colour(f64::NAN), heat_colour(1.0));
    }
}
