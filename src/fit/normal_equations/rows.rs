//! The global block of the normal equations built residual by residual, for problems whose only
//! free unknowns are global (beta, theta, translation: the model-only and pose stages). Each
//! data residual's Jacobian is one row `J = sum_c coefficient_c n^T D_c` over the free global
//! columns (D_c: vertex c's global Jacobian); `H += omega J^T J`, `g += omega r J`. With few
//! residuals per vertex (subsampled scans) this costs far less than the per-vertex products of
//! [`NormalEquations::assemble`].

use super::NormalEquations;
use crate::fit::vertex_system::ResidualRow;
use crate::model::{BodyJacobian, BodyModel, PosedBody};
use glam::DVec3;

impl NormalEquations {
    /// Writes `H` and `g` of a problem without a free template from the data `rows` and the
    /// prior blocks (`prior_hessian`, `prior_gradient` over the global columns).
    pub fn assemble_rows(
        &mut self,
        model: &BodyModel,
        posed: &PosedBody,
        rows: &[ResidualRow],
        prior_hessian: &[f64],
        prior_gradient: &[f64],
    ) {
        assert_eq!(self.layout.n_template, 0, "row assembly has no template");
        let p = self.layout.params.len();
        let n = self.n_vertices;
        let nj = self.layout.params.n_joints;
        let shape_start = 3 * nj;
        let free_pose = self.free.pose;
        self.values.fill(0.0);
        self.gradient.fill(0.0);
        self.dense.copy_from_slice(prior_hessian);
        self.dense_gradient.copy_from_slice(prior_gradient);
        // Each touched vertex's Jacobian once.
        self.jacobians.resize(n * p, DVec3::ZERO);
        self.touched.clear();
        self.touched.resize(n, false);
        let jac = BodyJacobian::new(model, posed);
        for row in rows {
            for (&v, &c) in row.vertices.iter().zip(&row.coefficients) {
                let v = v as usize;
                if c != 0.0 && !self.touched[v] {
                    self.touched[v] = true;
                    jac.write_vertex(v, &mut self.jacobians[v * p..(v + 1) * p]);
                }
            }
        }
        let mut cols = [0u16; 256];
        let mut j = vec![0.0; p];
        for row in rows {
            // The row's columns: its vertices' free pose joints, then shape and translation.
            let mut mask = 0;
            for (&v, &c) in row.vertices.iter().zip(&row.coefficients) {
                if c != 0.0 {
                    mask |= self.vertex_masks[v as usize];
                }
            }
            mask &= free_pose;
            let mut nc = 0;
            let mut bits = mask;
            while bits != 0 {
                let joint = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                for col in 3 * joint..3 * joint + 3 {
                    cols[nc] = col as u16;
                    nc += 1;
                }
            }
            for col in shape_start..p {
                cols[nc] = col as u16;
                nc += 1;
            }
            let cols = &cols[..nc];
            for &col in cols {
                j[col as usize] = 0.0;
            }
            for (&v, &c) in row.vertices.iter().zip(&row.coefficients) {
                if c == 0.0 {
                    continue;
                }
                let d = &self.jacobians[v as usize * p..(v as usize + 1) * p];
                let n = row.direction * c;
                for &col in cols {
                    j[col as usize] += n.dot(d[col as usize]);
                }
            }
            let (w, wr) = (row.omega, row.omega * row.residual);
            for (q, &a) in cols.iter().enumerate() {
                let a = a as usize;
                let ja = w * j[a];
                self.dense_gradient[a] += wr * j[a];
                let line = &mut self.dense[a * p..(a + 1) * p];
                // Columns are ascending, so the lower triangle is `cols[..=q]`.
                for &b in &cols[..=q] {
                    line[b as usize] += ja * j[b as usize];
                }
            }
        }
        self.copy_dense();
    }
}
