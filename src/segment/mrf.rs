//! The label field over the alignment surface and time (after ClothCap's segmentation): one
//! binary variable per alignment vertex and frame, minimising
//!
//! `E(l) = sum_(k,v) U_kv(l_kv) + sum_k sum_((u,v) in mesh edges) w_s [l_ku != l_kv]
//!        + sum_k sum_v w_t [l_kv != l_(k+1)v]`
//!
//! where `U_kv(cloth) - U_kv(skin) = e_kv`, the colour evidence (skin-minus-cloth log-odds, in
//! nats) of the points attached to vertex v in frame k, and vertices without points pay
//! `unobserved_bias` for skin. Potts terms make the energy submodular, so one minimum cut
//! ([`super::maxflow`]) gives the exact minimum (energies are quantised to 2^-16 nats).

use super::attach::UNATTACHED;
use super::label::Label;
use super::maxflow::MaxFlow;

/// Quantisation of energies for the integer max-flow (units per nat).
const SCALE: f64 = 65_536.0;

/// Weights of the pairwise terms (in nats, comparable to one average vertex's evidence).
#[derive(Clone, Debug, PartialEq)]
pub struct MrfWeights {
    /// Potts weight `w_s` of a label change across a mesh edge.
    pub smoothness: f64,
    /// Potts weight `w_t` of a vertex changing label between consecutive frames.
    pub temporal: f64,
    /// Cost of skin at a vertex without attached points (ties go to cloth).
    pub unobserved_bias: f64,
}

impl Default for MrfWeights {
    fn default() -> Self {
        Self {
            smoothness: 1.0,
            temporal: 1.0,
            unobserved_bias: 0.05,
        }
    }
}

/// The minimiser of the energy.
#[derive(Clone, Debug, PartialEq)]
pub struct MrfSolution {
    /// Label of every vertex in every frame.
    pub labels: Vec<Vec<Label>>,
    /// Per vertex and frame, the probability of its label given its neighbours' labels under the
    /// Gibbs distribution `exp(-E)` (0.5: a tie, near 1: flipping it would cost much energy).
    pub confidence: Vec<Vec<f32>>,
    /// The minimum energy (nats).
    pub energy: f64,
}

/// Solves the label field for `evidence[k][v]` (`None`: vertex v unobserved in frame k) on a
/// mesh with undirected `edges` (vertex pairs), every frame having `vertex_count` vertices.
pub fn solve_labels(
    evidence: &[Vec<Option<f64>>],
    edges: &[[u32; 2]],
    vertex_count: usize,
    weights: &MrfWeights,
) -> MrfSolution {
    let frames = evidence.len();
    let n = vertex_count;
    let unary = |e: Option<f64>| -> (f64, f64) {
        // (cost of skin, cost of cloth)
        match e {
            Some(e) => ((-e).max(0.0), e.max(0.0)),
            None => (weights.unobserved_bias.max(0.0), 0.0),
        }
    };
    let quantise = |x: f64| (x * SCALE).round() as i64;
    let spatial = quantise(weights.smoothness.max(0.0));
    let temporal = quantise(weights.temporal.max(0.0));
    let mut graph = MaxFlow::new(
        frames * n,
        frames * edges.len() + frames.saturating_sub(1) * n,
    );
    for (k, frame) in evidence.iter().enumerate() {
        for v in 0..n {
            let (skin, cloth) = unary(frame.get(v).copied().flatten());
            graph.add_terminal(k * n + v, quantise(cloth), quantise(skin));
        }
        if spatial > 0 {
            for &[a, b] in edges {
                graph.add_edge(k * n + a as usize, k * n + b as usize, spatial, spatial);
            }
        }
        if k + 1 < frames && temporal > 0 {
            for v in 0..n {
                graph.add_edge(k * n + v, (k + 1) * n + v, temporal, temporal);
            }
        }
    }
    graph.solve();
    let labels: Vec<Vec<Label>> = (0..frames)
        .map(|k| {
            (0..n)
                .map(|v| Label::from_skin(graph.is_source_side(k * n + v)))
                .collect()
        })
        .collect();

    // Energy and each variable's conditional probability given its neighbours.
    let neighbours = adjacency(edges, n);
    let mut energy = 0.0;
    let mut confidence = vec![vec![0f32; n]; frames];
    for k in 0..frames {
        for v in 0..n {
            let (skin, cloth) = unary(evidence[k].get(v).copied().flatten());
            let skin_here = labels[k][v].is_skin();
            let (own, other) = if skin_here {
                (skin, cloth)
            } else {
                (cloth, skin)
            };
            energy += own;
            // Pairwise cost of this label minus that of the other one.
            let mut pair = 0.0;
            for &u in &neighbours[v] {
                let same = labels[k][u as usize] == labels[k][v];
                pair += if same {
                    -weights.smoothness
                } else {
                    weights.smoothness
                };
                if !same && (u as usize) > v {
                    energy += weights.smoothness;
                }
            }
            for j in [k.wrapping_sub(1), k + 1] {
                if j < frames {
                    let same = labels[j][v] == labels[k][v];
                    pair += if same {
                        -weights.temporal
                    } else {
                        weights.temporal
                    };
                    if !same && j > k {
                        energy += weights.temporal;
                    }
                }
            }
            let flip_cost = other - own - pair;
            confidence[k][v] = (1.0 / (1.0 + (-flip_cost).exp())) as f32;
        }
    }
    MrfSolution {
        labels,
        confidence,
        energy,
    }
}

/// Per-vertex colour evidence of one frame: the sum of its points' clamped log-odds, scaled by
/// the frame's mean number of points per observed vertex (so that one vertex's evidence is
/// about one point's, whatever the scan's density); `None` for vertices without coloured points.
pub fn vertex_evidence(
    point_vertices: &[u32],
    log_odds: &[f32],
    n: usize,
    clamp: f64,
) -> Vec<Option<f64>> {
    let mut sum = vec![0.0; n];
    let mut count = vec![0u32; n];
    for (&v, &lo) in point_vertices.iter().zip(log_odds) {
        if v != UNATTACHED && lo.is_finite() {
            sum[v as usize] += (lo as f64).clamp(-clamp, clamp);
            count[v as usize] += 1;
        }
    }
    let points: u64 = count.iter().map(|&c| c as u64).sum();
    let observed = count.iter().filter(|&&c| c > 0).count();
    let scale = observed as f64 / points.max(1) as f64;
    sum.iter()
        .zip(&count)
        .map(|(&s, &c)| (c > 0).then_some(s * scale))
        .collect()
}

/// Neighbour lists from undirected edges.
fn adjacency(edges: &[[u32; 2]], n: usize) -> Vec<Vec<u32>> {
    let mut neighbours = vec![Vec::new(); n];
    for &[a, b] in edges {
        if a != b && (a as usize) < n && (b as usize) < n {
            neighbours[a as usize].push(b);
            neighbours[b as usize].push(a);
        }
    }
    neighbours
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A path of `n` vertices.
    fn path(n: u32) -> Vec<[u32; 2]> {
        (0..n - 1).map(|i| [i, i + 1]).collect()
    }

    fn energy_of(
        labels: &[Vec<Label>],
        evidence: &[Vec<Option<f64>>],
        edges: &[[u32; 2]],
        w: &MrfWeights,
    ) -> f64 {
        let mut e = 0.0;
        for (k, frame) in labels.iter().enumerate() {
            for (v, l) in frame.iter().enumerate() {
                e += match (evidence[k][v], l.is_skin()) {
                    (Some(x), true) => (-x).max(0.0),
                    (Some(x), false) => x.max(0.0),
                    (None, true) => w.unobserved_bias,
                    (None, false) => 0.0,
                };
                if k + 1 < labels.len() && labels[k + 1][v] != *l {
                    e += w.temporal;
                }
            }
            for &[a, b] in edges {
                if frame[a as usize] != frame[b as usize] {
                    e += w.smoothness;
                }
            }
        }
        e
    }

    #[test]
    fn exact_minimum_on_small_fields() {
        // Two frames of a 6-vertex path: brute force over all 2^12 labellings.
        let edges = path(6);
        let w = MrfWeights {
            smoothness: 0.7,
            temporal: 0.4,
            unobserved_bias: 0.05,
        };
        let evidence = vec![
            vec![
                Some(2.0),
                Some(1.5),
                Some(-0.3),
                None,
                Some(-2.0),
                Some(0.5),
            ],
            vec![
                Some(1.0),
                None,
                Some(0.2),
                Some(-1.0),
                Some(-1.0),
                Some(-0.2),
            ],
        ];
        let solution = solve_labels(&evidence, &edges, 6, &w);
        let best = (0..1u32 << 12)
            .map(|m| {
                let labels: Vec<Vec<Label>> = (0..2)
                    .map(|k| {
                        (0..6)
                            .map(|v| Label::from_skin(m >> (6 * k + v) & 1 == 1))
                            .collect()
                    })
                    .collect();
                energy_of(&labels, &evidence, &edges, &w)
            })
            .fold(f64::INFINITY, f64::min);
        let found = energy_of(&solution.labels, &evidence, &edges, &w);
        assert!((found - best).abs() < 1e-4, "{found} vs {best}");
        assert!((solution.energy - found).abs() < 1e-9);
        // At a minimum no single flip helps: every confidence is at least one half.
        assert!(solution
            .confidence
            .iter()
            .flatten()
            .all(|&c| c >= 0.5 - 1e-6));
    }

    #[test]
    fn smoothing_and_time_fill_gaps() {
        let edges = path(5);
        let w = MrfWeights::default();
        // A lone cloth-coloured vertex inside skin and an unobserved frame.
        let evidence = vec![
            vec![Some(3.0), Some(3.0), Some(-0.5), Some(3.0), Some(3.0)],
            vec![None; 5],
        ];
        let s = solve_labels(&evidence, &edges, 5, &w);
        assert!(s.labels[0].iter().all(|l| l.is_skin()));
        assert!(s.labels[1].iter().all(|l| l.is_skin()));
        assert!(s.confidence[0][0] > s.confidence[0][2]);
        // Nothing observed anywhere: cloth.
        let none = solve_labels(&[vec![None; 5]], &edges, 5, &w);
        assert!(none.labels[0].iter().all(|l| l.is_cloth()));
        assert!(solve_labels(&[], &edges, 5, &w).labels.is_empty());
    }
}
