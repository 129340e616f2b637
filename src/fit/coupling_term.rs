//! E_cpl, Eq. 5: `|| diag(w) (T_Est,e - T_target,e) ||^2` over the mesh edges e, where an edge's
//! vector is the difference of its two vertices and the target is `M(beta, 0)` (coupling T_Est
//! and beta both ways, section 4.1) or a fixed template such as T_Fu (section 4.3).
//!
//! The residual `r_e = w_e ((T_a - T_b) - (R_a - R_b))` is linear in T_Est and beta, so its
//! Gauss-Newton blocks are exact and constant: a weighted graph Laplacian on T_Est, a 3 x K block
//! per vertex coupling T_Est to beta, and a K x K block on beta.
//!
//! Edges alone leave T_Est's position free (shifting every vertex changes no edge), and a shift
//! that the pose undoes costs the data almost nothing in a near-rigid pose, so templates slide
//! relative to the joints. An optional vertex anchor `lambda_anchor sum_i w_i^2 |T_i - R_i|^2`
//! (off by default; the sequence pipeline turns it on) removes that freedom with residuals of
//! the same linear form.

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
    /// `lambda_anchor w_i^2` per vertex (empty when the anchor is off).
    pub anchor_weight: Vec<f64>,
    n_shape: usize,
    target_buffer: Vec<DVec3>,
}

impl Coupling {
    /// Prepares the term for `model`'s `edges` (vertex pairs), per-vertex weights `w`
    /// (an edge takes the mean of its ends), `lambda` and the vertex anchor's weight `anchor`
    /// (relative to `lambda`; 0: edges only, as in Eq. 5).
    pub fn new(model: &BodyModel, edges: &[[u32; 2]], w: &[f64], lambda: f64, anchor: f64) -> Self {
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
        let mut anchor_weight = Vec::new();
        if anchor > 0.0 {
            for i in 0..n {
                // r_i = s (T_i - R_i): d r / dT_i = s I, d r / dbeta = -s B_i.
                let omega = lambda * anchor * w[i] * w[i];
                anchor_weight.push(omega);
                vertex_weight[i] += omega;
                let d = model.shape_dirs_of(i);
                for q in 0..3 * k {
                    shape_block[3 * k * i + q] -= omega * d[q] as f64;
                }
                for r in 0..k {
                    for c in 0..k {
                        let s: f64 = (0..3)
                            .map(|x| d[x * k + r] as f64 * d[x * k + c] as f64)
                            .sum();
                        shape_hessian[r * k + c] += omega * s;
                    }
                }
            }
        }
        Self {
            edges: edges.to_vec(),
            edge_weight,
            vertex_weight,
            shape_block,
            shape_hessian,
            anchor_weight,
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
        for (i, &omega) in self.anchor_weight.iter().enumerate() {
            let r = t[i] - target[i];
            energy += omega * r.length_squared();
            if let Some(g) = grad_t.as_deref_mut() {
                g[i] += r * omega;
            }
            if let Some(gb) = grad_beta.as_deref_mut() {
                let d = model.shape_dirs_of(i);
                for (kk, g) in gb.iter_mut().enumerate().take(k) {
                    let s: f64 = (0..3).map(|x| d[x * k + kk] as f64 * r[x]).sum();
                    *g -= omega * s;
                }
            }
        }
        energy
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{MeshTopology, TriMesh};
    use crate::model::default_model::default_model;
    use crate::model::shape::shaped_vertices;

    /// The anchor's energy, half-gradients and constant blocks agree with finite differences.
    #[test]
    fn vertex_anchor_matches_finite_differences() {
        let model = default_model();
        let d = model.data();
        let topology =
            MeshTopology::new(&TriMesh::new(d.template.clone(), d.triangles.clone()).unwrap());
        let k = model.n_shape();
        let beta: Vec<f64> = (0..k).map(|i| 0.3 * ((i as f64) * 0.7).sin()).collect();
        let mut t = shaped_vertices(model, &beta);
        for (i, p) in t.iter_mut().enumerate() {
            *p += DVec3::new(0.01, -0.02, 0.005) + DVec3::splat(1e-3 * ((i % 7) as f64));
        }
        let plain = Coupling::new(model, topology.edges(), &d.coupling, 2.0, 0.0);
        let mut c = Coupling::new(model, topology.edges(), &d.coupling, 2.0, 0.5);
        let energy = |c: &mut Coupling, t: &[DVec3], b: &[f64]| {
            c.evaluate(model, t, b, &CouplingTarget::Model, None, None)
        };
        // A uniform shift costs the anchored term only.
        let shifted: Vec<DVec3> = t.iter().map(|p| *p + DVec3::X * 0.01).collect();
        let mut p2 = plain.clone();
        assert!((energy(&mut p2, &t, &beta) - energy(&mut p2, &shifted, &beta)).abs() < 1e-9);
        assert!(energy(&mut c, &shifted, &beta) > energy(&mut c, &t, &beta) + 1e-6);

        let mut gt = vec![DVec3::ZERO; t.len()];
        let mut gb = vec![0.0; k];
        c.evaluate(
            model,
            &t,
            &beta,
            &CouplingTarget::Model,
            Some(&mut gt),
            Some(&mut gb),
        );
        let h = 1e-6;
        for &i in &[0usize, 5000, 13000] {
            for a in 0..3 {
                let (mut tp, mut tm) = (t.clone(), t.clone());
                tp[i][a] += h;
                tm[i][a] -= h;
                let fd = (energy(&mut c, &tp, &beta) - energy(&mut c, &tm, &beta)) / (4.0 * h);
                assert!(
                    (fd - gt[i][a]).abs() < 1e-6 * (1.0 + fd.abs()),
                    "T {i} {a}: {fd} vs {}",
                    gt[i][a]
                );
            }
        }
        for kk in [0, k - 1] {
            let (mut bp, mut bm) = (beta.clone(), beta.clone());
            bp[kk] += h;
            bm[kk] -= h;
            let fd = (energy(&mut c, &t, &bp) - energy(&mut c, &t, &bm)) / (4.0 * h);
            assert!(
                (fd - gb[kk]).abs() < 1e-5 * (1.0 + fd.abs()),
                "beta {kk}: {fd} vs {}",
                gb[kk]
            );
        }
        // Constant blocks: the anchor adds lambda anchor w_i^2 to the diagonal.
        let i = 42;
        let extra = c.vertex_weight[i] - plain.vertex_weight[i];
        assert!((extra - 2.0 * 0.5 * d.coupling[i] * d.coupling[i]).abs() < 1e-12);
        // Shape block: d(g_T,i)/d beta_k.
        let kk = 3;
        let mut bp = beta.clone();
        bp[kk] += h;
        let mut gt2 = vec![DVec3::ZERO; t.len()];
        c.evaluate(model, &t, &bp, &CouplingTarget::Model, Some(&mut gt2), None);
        for a in 0..3 {
            let fd = (gt2[i][a] - gt[i][a]) / h;
            let block = c.shape_block[3 * k * i + a * k + kk];
            assert!(
                (fd - block).abs() < 1e-5 * (1.0 + fd.abs()),
                "{fd} vs {block}"
            );
        }
    }
}
