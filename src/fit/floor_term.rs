//! The floor term (not in the paper): `l_floor (reference / N_vertices) sum_i max(0, f - v_i.y)^2`
//! over the posed body vertices v_i and a floor height f (+Y up), each vertex weighed like one
//! data point. E_outside (Eq. 4) keeps the body inside the cloth that is seen, but nothing is seen
//! under a shoe's sole or in the floor's shadow, so without it E_fit can drag the feet down
//! through the sole (measured in `docs/fitting.md`). The feet's vertices keep [`Objective::sole`]
//! above f: a shoe's sole ([`super::footwear`]).

use super::objective::Objective;
use crate::model::parts::Part;

/// One residual on a posed vertex's height: `offset = y - target` (metres), energy
/// `weight offset^2` (the floor and flat-foot terms).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeightRow {
    /// The vertex.
    pub vertex: u32,
    /// Its height minus the target height (metres; negative below the floor).
    pub offset: f64,
    /// Its weight (lambda and normalisation included).
    pub weight: f64,
}

/// The floor term of `vertices` (posed, +Y up; `parts` per vertex) under `objective`, with the
/// rows of the vertices below their floor (f, and f + [`Objective::sole`] for the feet) written
/// to `rows` (cleared first). Zero without a floor or weight.
pub fn floor_term(
    vertices: &[glam::DVec3],
    parts: &[Part],
    objective: &Objective,
    rows: &mut Vec<HeightRow>,
) -> f64 {
    rows.clear();
    let Some(floor) = objective.floor else {
        return 0.0;
    };
    if objective.weights.floor == 0.0 {
        return 0.0;
    }
    let n = vertices.len();
    let weight = objective.weights.floor * objective.normalisation.scale(n, n);
    let mut energy = 0.0;
    for (i, (v, part)) in vertices.iter().zip(parts).enumerate() {
        let target = if part.is_foot() {
            floor + objective.sole
        } else {
            floor
        };
        let depth = target - v.y;
        if depth > 0.0 {
            energy += weight * depth * depth;
            rows.push(HeightRow {
                vertex: i as u32,
                offset: -depth,
                weight,
            });
        }
    }
    energy
}
