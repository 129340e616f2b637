//! Sparse per-vertex skinning weights (the blend weights `W` of Eq. (1)).

use super::error::invalid;
use super::ModelError;

/// Most joints that may influence one vertex; smaller weights are dropped at construction.
pub const MAX_INFLUENCES: usize = 16;

/// Skinning weights in compressed rows: vertex `i`'s influences are
/// `joints[offsets[i]..offsets[i + 1]]` with `weights[..]` alike; each row sums to 1.
#[derive(Clone, Debug, PartialEq)]
pub struct SkinWeights {
    offsets: Vec<u32>,
    joints: Vec<u8>,
    weights: Vec<f64>,
}

impl SkinWeights {
    /// Builds weights from per-vertex `(joint, weight)` lists. Weights must be finite and
    /// non-negative with a positive sum; rows are renormalised to 1, zero weights dropped, and
    /// a row with more than [`MAX_INFLUENCES`] keeps its largest ones.
    pub fn from_rows<I, R>(rows: I, n_joints: usize) -> Result<Self, ModelError>
    where
        I: IntoIterator<Item = R>,
        R: IntoIterator<Item = (usize, f64)>,
    {
        let mut offsets = vec![0u32];
        let mut joints = Vec::new();
        let mut weights = Vec::new();
        let mut row: Vec<(usize, f64)> = Vec::with_capacity(MAX_INFLUENCES);
        for (i, r) in rows.into_iter().enumerate() {
            row.clear();
            for (j, w) in r {
                if j >= n_joints {
                    return Err(invalid!("vertex {i} weights joint {j} of {n_joints}"));
                }
                if !w.is_finite() || w < 0.0 {
                    return Err(invalid!("vertex {i} has skin weight {w}"));
                }
                if w > 0.0 {
                    match row.iter_mut().find(|(k, _)| *k == j) {
                        Some(entry) => entry.1 += w,
                        None => row.push((j, w)),
                    }
                }
            }
            row.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
            row.truncate(MAX_INFLUENCES);
            let sum: f64 = row.iter().map(|e| e.1).sum();
            if sum <= 0.0 {
                return Err(invalid!("vertex {i} has no skin weight"));
            }
            row.sort_by_key(|e| e.0);
            for &(j, w) in &row {
                joints.push(j as u8);
                weights.push(w / sum);
            }
            offsets.push(joints.len() as u32);
        }
        Ok(Self {
            offsets,
            joints,
            weights,
        })
    }

    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.offsets.len() - 1
    }

    /// True when there are no vertices.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Vertex `i`'s influences as `(joint, weight)`, joints ascending.
    pub fn row(&self, i: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let (a, b) = (self.offsets[i] as usize, self.offsets[i + 1] as usize);
        self.joints[a..b]
            .iter()
            .zip(&self.weights[a..b])
            .map(|(&j, &w)| (j as usize, w))
    }

    /// Vertex `i`'s joints and weights as slices.
    pub fn row_slices(&self, i: usize) -> (&[u8], &[f64]) {
        let (a, b) = (self.offsets[i] as usize, self.offsets[i + 1] as usize);
        (&self.joints[a..b], &self.weights[a..b])
    }

    /// Total number of stored influences.
    pub fn influences(&self) -> usize {
        self.joints.len()
    }

    /// The joint with the largest weight for each vertex.
    pub fn dominant_joints(&self) -> Vec<usize> {
        (0..self.len())
            .map(|i| {
                self.row(i)
                    .fold(
                        (0, -1.0),
                        |best, (j, w)| if w > best.1 { (j, w) } else { best },
                    )
                    .0
            })
            .collect()
    }
}
