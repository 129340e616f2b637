//! The flat-foot term (not in the paper): where a foot rests on the floor, its sole keeps the
//! rest pose's heights up to a common offset,
//! `l_flat (reference / N_vertices) sum_feet sum_i (y_i - c_i - m)^2` over the sole's posed
//! vertices y_i (+Y up), their rest heights c_i and the foot's mean offset m = mean(y_i - c_i).
//! The rest heights are those of E_cpl's target when it is a fixed template (T_Fu in tracking,
//! Eq. 8, whose soles took the shape the fusion gave them), else of the model's mean template.
//!
//! A shoe hides the foot: its sole is never seen, and under the upper the foot may tip 8-10
//! degrees without a data term noticing (the deep squat's ankle: `docs/pipeline.md`). The floor
//! the shoe stands on is seen, and a foot on the floor lies flat on it. A foot counts as on the
//! floor while its whole sole is within [`ON_FLOOR_REACH`] of the floor height; a raised heel or
//! a lifted foot turns its term off.

use glam::DVec3;

use super::floor_term::HeightRow;
use super::objective::{CouplingTarget, Objective};
use crate::model::normals::vertex_normals;
use crate::model::parts::Part;
use crate::model::BodyModel;

/// A foot is on the floor while every sole vertex is at most this far above the floor (metres):
/// a flat foot's sole in a 2-3 cm shoe sole, with room for the floor estimate's margin, but not
/// a heel raised onto the toes.
pub const ON_FLOOR_REACH: f64 = 0.08;

/// A rest-pose vertex is on the sole when its normal points this far down (cosine with -Y)...
const SOLE_NORMAL_DOWN: f64 = 0.7;

/// ... and it lies at most this far above the foot's lowest rest vertex (metres).
const SOLE_HEIGHT: f64 = 0.03;

/// The sole vertices of each foot of a model, with their rest heights `c_i`.
#[derive(Clone, Debug, Default)]
pub struct FootSoles {
    feet: Vec<Sole>,
}

/// One foot's sole: its vertices and their heights in the model's mean template.
#[derive(Clone, Debug)]
struct Sole {
    vertices: Vec<u32>,
    rest_height: Vec<f64>,
}

impl FootSoles {
    /// The soles of `model`'s feet: per foot part, the rest template's vertices whose normal
    /// points down and that lie within 3 cm of the foot's lowest point. A model without foot
    /// parts has none (the term is then zero).
    pub fn new(model: &BodyModel) -> Self {
        let d = model.data();
        let normals = vertex_normals(&d.template, &d.triangles);
        let mut feet = Vec::new();
        for foot in [Part::LeftFoot, Part::RightFoot] {
            let on_foot = || (0..d.template.len()).filter(move |&i| d.parts[i] == foot);
            let lowest = on_foot()
                .map(|i| d.template[i].y)
                .fold(f64::INFINITY, f64::min);
            let vertices: Vec<u32> = on_foot()
                .filter(|&i| {
                    normals[i].y <= -SOLE_NORMAL_DOWN && d.template[i].y <= lowest + SOLE_HEIGHT
                })
                .map(|i| i as u32)
                .collect();
            if vertices.len() >= 3 {
                let rest_height = vertices.iter().map(|&i| d.template[i as usize].y).collect();
                feet.push(Sole {
                    vertices,
                    rest_height,
                });
            }
        }
        Self { feet }
    }

    /// Number of feet with a sole.
    pub fn feet(&self) -> usize {
        self.feet.len()
    }

    /// Number of sole vertices over all feet.
    pub fn vertex_count(&self) -> usize {
        self.feet.iter().map(|s| s.vertices.len()).sum()
    }
}

/// Whether `objective` has the flat-foot term: a floor and a non-zero weight.
pub fn applies(objective: &Objective) -> bool {
    objective.floor.is_some() && objective.weights.foot_flat != 0.0
}

/// The flat-foot term of the posed `vertices` (+Y up) under `objective`, with one row per sole
/// vertex of each foot on the floor written to `rows` (cleared first): residual
/// `y_i - c_i - m`, whose gradient is exact with m held fixed (the residuals sum to zero).
/// Zero without a floor ([`Objective::floor`]) or weight.
pub fn foot_flat_term(
    vertices: &[DVec3],
    soles: &FootSoles,
    objective: &Objective,
    rows: &mut Vec<HeightRow>,
) -> f64 {
    rows.clear();
    let Some(floor) = objective.floor.filter(|_| applies(objective)) else {
        return 0.0;
    };
    let n = vertices.len();
    let weight = objective.weights.foot_flat * objective.normalisation.scale(n, n);
    let mut energy = 0.0;
    for sole in &soles.feet {
        let height = |k: usize| vertices[sole.vertices[k] as usize].y;
        let top = (0..sole.vertices.len())
            .map(height)
            .fold(f64::NEG_INFINITY, f64::max);
        if !(top - (floor + objective.sole) <= ON_FLOOR_REACH) {
            continue;
        }
        let rest = |k: usize| match objective.coupling {
            CouplingTarget::Fixed(t) => t[sole.vertices[k] as usize].y,
            CouplingTarget::Model => sole.rest_height[k],
        };
        let offsets = (0..sole.vertices.len()).map(|k| height(k) - rest(k));
        let mean = offsets.clone().sum::<f64>() / sole.vertices.len() as f64;
        for (k, offset) in offsets.enumerate() {
            let r = offset - mean;
            energy += weight * r * r;
            rows.push(HeightRow {
                vertex: sole.vertices[k],
                offset: r,
                weight,
            });
        }
    }
    energy
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::default_model::default_model;
    use crate::model::{Pose, PosedBody, Template};

    fn objective(floor: f64) -> Objective<'static> {
        let mut o = Objective {
            floor: Some(floor),
            ..Objective::default()
        };
        o.weights.foot_flat = 100.0;
        o
    }

    #[test]
    fn the_default_model_has_two_soles() {
        let soles = FootSoles::new(default_model());
        assert_eq!(soles.feet(), 2);
        assert!(soles.vertex_count() > 100, "{}", soles.vertex_count());
    }

    #[test]
    fn a_flat_foot_costs_nothing_and_a_tipped_one_does() {
        let model = default_model();
        let soles = FootSoles::new(model);
        let beta = vec![0.0; model.n_shape()];
        let mut rows = Vec::new();
        let rest = PosedBody::new(model, Template::Model, &beta, &Pose::zero(model.n_joints()));
        let floor = rest
            .vertices
            .iter()
            .map(|v| v.y)
            .fold(f64::INFINITY, f64::min);
        // The rest pose moved anywhere on the floor: flat.
        let moved: Vec<DVec3> = (rest.vertices.iter())
            .map(|v| *v + DVec3::new(0.3, 0.01, -0.2))
            .collect();
        let e = foot_flat_term(&moved, &soles, &objective(floor), &mut rows);
        assert!(e < 1e-20, "{e}");
        assert_eq!(rows.len(), soles.vertex_count());
        // Both feet tipped 10 degrees (toes down) about the ankles: charged.
        let mut pose = Pose::zero(model.n_joints());
        for name in ["left_ankle", "right_ankle"] {
            let j = model.skeleton().index_of(name).expect("ankle");
            pose.rotations[j] = DVec3::new(0.17, 0.0, 0.0);
        }
        let tipped = PosedBody::new(model, Template::Model, &beta, &pose);
        let e = foot_flat_term(&tipped.vertices, &soles, &objective(floor), &mut rows);
        assert!(e > 1e-4, "{e}");
        // A foot lifted off the floor is free.
        let lifted: Vec<DVec3> = tipped
            .vertices
            .iter()
            .map(|v| *v + DVec3::Y * 0.2)
            .collect();
        assert_eq!(
            foot_flat_term(&lifted, &soles, &objective(floor), &mut rows),
            0.0
        );
        assert!(rows.is_empty());
        // No floor, no term.
        let mut o = objective(floor);
        o.floor = None;
        assert_eq!(foot_flat_term(&tipped.vertices, &soles, &o, &mut rows), 0.0);
    }
}
