//! The skin weight g of Eq. 3 (Fig. 3): a logistic function of the geodesic distance, on the
//! alignment, to the nearest cloth vertex, carried to the scan points by nearest alignment
//! vertex, so skin residuals fade out smoothly towards skin-cloth boundaries.

use super::error::FitError;
use super::scan::{FitScan, PointLabel};
use crate::geometry::{geodesic_distances, GeodesicMethod, MeshTopology, TriMesh, VertexIndex};
use glam::DVec3;

/// The logistic `g(d) = 1 / (1 + exp(-(d - midpoint) / width))` of the geodesic distance d
/// (metres) to the nearest cloth vertex.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkinWeightOptions {
    /// Distance where g = 1/2 (metres).
    pub midpoint: f64,
    /// Logistic width (metres): g goes from 0.12 to 0.88 over `midpoint +- 2 width`.
    pub width: f64,
}

impl Default for SkinWeightOptions {
    fn default() -> Self {
        Self {
            midpoint: 0.03,
            width: 0.008,
        }
    }
}

impl SkinWeightOptions {
    /// g at geodesic distance `d` (1 where no cloth is reachable).
    pub fn weight(&self, d: f64) -> f64 {
        if !d.is_finite() {
            return 1.0;
        }
        1.0 / (1.0 + (-(d - self.midpoint) / self.width).exp())
    }
}

/// Labels the alignment's vertices: cloth where the nearest scan point is cloth (Fig. 3 a).
pub fn alignment_cloth_vertices(
    alignment: &[DVec3],
    scan: &FitScan,
) -> Result<Vec<bool>, FitError> {
    let index = VertexIndex::new(scan.points())?;
    let mut nearest = vec![None; alignment.len()];
    index.nearest_vertices(alignment, &mut nearest);
    Ok(nearest
        .iter()
        .map(|n| n.is_some_and(|n| scan.labels()[n.vertex as usize] == PointLabel::Cloth))
        .collect())
}

/// g per alignment vertex (Fig. 3 b): the logistic of the geodesic distance to the nearest
/// cloth vertex on `mesh` (the alignment, posed or not: geodesics are nearly isometric).
pub fn vertex_skin_weights(
    mesh: &TriMesh,
    topology: &MeshTopology,
    cloth: &[bool],
    options: &SkinWeightOptions,
) -> Result<Vec<f64>, FitError> {
    let sources: Vec<u32> = (0..cloth.len() as u32)
        .filter(|&i| cloth[i as usize])
        .collect();
    let d = geodesic_distances(mesh, topology, &sources, GeodesicMethod::FastMarching)?;
    Ok(d.iter().map(|&d| options.weight(d)).collect())
}

/// Sets every scan point's g to that of its nearest alignment vertex (section 4.1: "propagated
/// to the scan points by nearest distance"); cloth points keep theirs (unused).
pub fn propagate_skin_weights(
    scan: &mut FitScan,
    alignment: &[DVec3],
    vertex_weights: &[f64],
) -> Result<(), FitError> {
    let index = VertexIndex::new(alignment)?;
    let mut nearest = vec![None; scan.len()];
    index.nearest_vertices(scan.points(), &mut nearest);
    let weights = nearest
        .iter()
        .zip(scan.labels())
        .map(|(n, l)| match (n, l) {
            (Some(n), PointLabel::Skin) => vertex_weights[n.vertex as usize].clamp(0.0, 1.0),
            _ => 1.0,
        })
        .collect();
    scan.set_skin_weights(weights)
}

/// The whole of Fig. 3 for one alignment mesh: labels, geodesic logistic, propagation.
pub fn set_skin_weights_from_alignment(
    scan: &mut FitScan,
    alignment: &TriMesh,
    options: &SkinWeightOptions,
) -> Result<(), FitError> {
    let skin = scan.skin_count();
    if skin == 0 {
        return Ok(());
    }
    if skin == scan.len() {
        // No cloth anywhere: g = 1 (the geodesic distance to cloth is infinite).
        return scan.set_skin_weights(vec![1.0; skin]);
    }
    let cloth = alignment_cloth_vertices(alignment.positions(), scan)?;
    let topology = MeshTopology::new(alignment);
    let g = vertex_skin_weights(alignment, &topology, &cloth, options)?;
    propagate_skin_weights(scan, alignment.positions(), &g)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::shapes::grid;

    #[test]
    fn logistic_is_smooth_and_one_without_cloth() {
        let o = SkinWeightOptions::default();
        assert!(o.weight(0.0) < 0.05);
        assert!((o.weight(o.midpoint) - 0.5).abs() < 1e-12);
        assert!(o.weight(0.1) > 0.99);
        assert_eq!(o.weight(f64::INFINITY), 1.0);
    }

    #[test]
    fn weights_grow_with_geodesic_distance_from_cloth() {
        // A 1 m strip of grid: cloth on the left column, skin points along the strip.
        let mesh = grid(41, 3, 0.025);
        let topology = MeshTopology::new(&mesh);
        let cloth: Vec<bool> = mesh.positions().iter().map(|p| p.x < 0.01).collect();
        let g =
            vertex_skin_weights(&mesh, &topology, &cloth, &SkinWeightOptions::default()).unwrap();
        let points: Vec<DVec3> = (0..40)
            .map(|i| DVec3::new(i as f64 * 0.025, 0.02, 0.001))
            .collect();
        let mut scan = FitScan::all_skin(&points).unwrap();
        propagate_skin_weights(&mut scan, mesh.positions(), &g).unwrap();
        let mut by_x: Vec<(f64, f64)> = scan
            .points()
            .iter()
            .zip(scan.skin_weights())
            .map(|(p, &w)| (p.x, w))
            .collect();
        by_x.sort_by(|a, b| a.0.total_cmp(&b.0));
        assert!(by_x[0].1 < 0.05, "{:?}", by_x[0]);
        assert!(by_x.last().unwrap().1 > 0.99);
        assert!(by_x.windows(2).all(|w| w[1].1 >= w[0].1 - 1e-12));
    }
}
