//! E_cpl, Eq. 5: `|| diag(w) (T_Est,e - T_target,e) ||^2` over the mesh edges e, where an edge's
//! vector is the difference of its two vertices and the target is `M(beta, 0)` (coupling T_Est
//! and beta both ways, section 4.1) or a fixed template such as T_Fu (section 4.3).
//!
//! The residual `r_e = w_e ((T_a - T_b) - (R_a - R_b))` is linear in T_Est and beta, so its
//! Gauss-Newton blocks are exact and constant: a weighted graph Laplacian on T_Est, a 3 x K block
//! per vertex coupling T_Est to beta, and a K x K block on beta.

use super::objective::CouplingTarget;
use crate::model::shape::shaped_vertices_into;
use crate::model::BodyModel;
use glam::DVec3;

/// The coupling term's constant parts for one model, edge set and lambda_cpl.
#[derive(Clone, Debug)]
pub struct Coupling {
    edges: Vec<[u32; 2]>,
    /// `lambda_cpl w_e^2` per edge.
    pub edge_weight: Vec<f64>,
    /// Sum of `edge_weight` over the edges at each vertex (the Laplacian's diagonal).
    pub vertex_weight: Vec<f64>,
    /// Per vertex, the 3 x K block (row-major) `d^2 E / (2 dT_i dbeta)` for a model target.
    pub shape_block: Vec<f64>,
    /// The K x K block `d^2 E / (2 dbeta^2)` (row-major) for a model target.
    pub shape_hessian: Vec<f64>,
    n_shape: usize,
    target_buffer: Vec<DVec3>,
}

impl Coupling {
    /// Prepares the term for `model`'s `edges` (vertex pairs), per-vertex weights `w`
    /// (an edge takes the mean of its ends) and `lambda`.
    pub fn new(model: &BodyModel, edges: &[[u32; 2]], w: &[f64], lambda: f64) -> Self {
        let n = model.n_vertices();
        let k = model.n_shape();
        let mut edge_weight = Vec::with_capacity(edges.len());
        let mut vertex_weight = vec![0.0; n];
        let mut shape_block = vec![0.0; 3 * k * n];
        let mut shape_hessian = vec![0.0; k * k];
        let mut diff = vec![0.0; 3 * k];
        for &[a, b] in edges {
            let (a, b) = (a as usize, b as usize);
            let we = 0.5 * (w[a] + w[b]);
            let omega = lambda * we * we;
            edge_weight.push(omega);
            vertex_weight[a] += omega;
            vertex_weight[b] += omega;
            let (da, db) = (model.shape_dirs_of(a), model.shape_dirs_of(b));
            for q in 0..3 * k {
                diff[q] = da[q] as f64 - db[q] as f64;
            }
            // d r_e / d beta = -w dB_e, d r_e / dT_a = w I, d r_e / dT_b = -w I.
            for q in 0..3 * k {
                shape_block[3 * k * a + q] -= omega * diff[q];
                shape_block[3 * k * b + q] += omega * diff[q];
            }
            for r in 0..k {
                for c in 0..k {
                    let s: f64 = (0..3).map(|x| diff[x * k + r] * diff[x * k + c]).sum();
                    shape_hessian[r * k + c] += omega * s;
                }
            }
        }
        Self {
            edges: edges.to_vec(),
            edge_weight,
            vertex_weight,
            shape_block,
            shape_hessian,
            n_shape: k,
            target_buffer: Vec::new(),
        }
    }

    /// The weighted energy `lambda_cpl E_cpl` of template `t`, and (when `grad_t` / `grad_beta`
    /// are given) adds its half-gradient `sum omega r_e dr_e` (the solver's convention).
    pub fn evaluate(
        &mut self,
        model: &BodyModel,
        t: &[DVec3],
        beta: &[f64],
        target: &CouplingTarget,
        mut grad_t: Option<&mut [DVec3]>,
        mut grad_beta: Option<&mut [f64]>,
    ) -> f64 {
        let k = self.n_shape;
        let target: &[DVec3] = match target {
            CouplingTarget::Model => {
                shaped_vertices_into(model, beta, &mut self.target_buffer);
                &self.target_buffer
            }
            CouplingTarget::Fixed(t) => t,
        };
        let mut energy = 0.0;
        for (e, &[a, b]) in self.edges.iter().enumerate() {
            let (a, b) = (a as usize, b as usize);
            let omega = self.edge_weight[e];
            let r = (t[a] - t[b]) - (target[a] - target[b]);
            energy += omega * r.length_squared();
            if let Some(g) = grad_t.as_deref_mut() {
                g[a] += r * omega;
                g[b] -= r * omega;
            }
            if let Some(gb) = grad_beta.as_deref_mut() {
                let (da, db) = (model.shape_dirs_of(a), model.shape_dirs_of(b));
                for (kk, g) in gb.iter_mut().enumerate().take(k) {
                    let mut s = 0.0;
                    for x in 0..3 {
                        s += (da[x * k + kk] as f64 - db[x * k + kk] as f64) * r[x];
                    }
                    *g -= omega * s;
                }
            }
        }
        energy
    }
}
