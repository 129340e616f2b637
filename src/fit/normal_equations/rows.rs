//! The global block of the normal equations built residual by residual, for problems whose only
//! free unknowns are global (beta, theta, translation: the model-only and pose stages). Each
//! data residual's Jacobian is one row `J = sum_c coefficient_c n^T D_c` over the free global
//! columns (D_c: vertex c's global Jacobian); `H += omega J^T J`, `g += omega r J`. With few
//! residuals per vertex (subsampled scans) this costs far less than the per-vertex products of
//! [`NormalEquations::assemble`].

use super::NormalEquations;
use crate::fit::vertex_system::ResidualRow;
use crate::model::{BodyJacobian, BodyModel, JointMask, PosedBody};
use glam::DVec3;

/// [`NormalEquations::slot_of`] of a vertex no row touches.
pub(super) const NO_SLOT: u32 = u32::MAX;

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
        // Each touched vertex's Jacobian once, packed in order of first use: rows come in scan
        // order, so the Jacobians a run of rows reads lie together in memory.
        self.slot_of.clear();
        self.slot_of.resize(n, NO_SLOT);
        let jac = BodyJacobian::new(model, posed);
        let mut used = 0;
        for row in rows {
            for (&v, &c) in row.vertices.iter().zip(&row.coefficients) {
                let v = v as usize;
                if c != 0.0 && self.slot_of[v] == NO_SLOT {
                    self.slot_of[v] = used as u32;
                    if self.jacobians.len() < (used + 1) * p {
                        self.jacobians.resize((used + 1) * p, DVec3::ZERO);
                    }
                    jac.write_vertex(v, &mut self.jacobians[used * p..(used + 1) * p]);
                    used += 1;
                }
            }
        }
        // Rows come in scan order (spatially sorted), so consecutive rows mostly share their
        // columns: their products are summed in a compact block over those columns (contiguous,
        // vectorisable) that is added to the dense block when the columns change.
        let mut block = CompactBlock::default();
        let mut j = Vec::with_capacity(p);
        for row in rows {
            // The row's columns: its vertices' free pose joints, then shape and translation.
            let mut mask = 0;
            for (&v, &c) in row.vertices.iter().zip(&row.coefficients) {
                if c != 0.0 {
                    mask |= self.vertex_masks[v as usize];
                }
            }
            mask &= free_pose;
            if block.mask != Some(mask) {
                block.flush_into(&mut self.dense, &mut self.dense_gradient, p);
                block.start(mask, shape_start, p);
            }
            let cols = &block.cols;
            j.clear();
            j.resize(cols.len(), 0.0);
            for (&v, &c) in row.vertices.iter().zip(&row.coefficients) {
                if c == 0.0 {
                    continue;
                }
                let slot = self.slot_of[v as usize] as usize;
                let d = &self.jacobians[slot * p..(slot + 1) * p];
                let n = row.direction * c;
                for (jq, &col) in j.iter_mut().zip(cols) {
                    *jq += n.dot(d[col as usize]);
                }
            }
            block.add_row(&j, row.omega, row.omega * row.residual);
        }
        block.flush_into(&mut self.dense, &mut self.dense_gradient, p);
        self.copy_dense();
    }
}

/// `sum omega J^T J` and `sum omega r J` of consecutive rows with the same columns, in compact
/// form (lower triangle, row-major over the block's columns).
#[derive(Default)]
struct CompactBlock {
    /// The pose-joint mask the columns come from (`None` before the first row).
    mask: Option<JointMask>,
    /// The global columns, ascending.
    cols: Vec<u16>,
    hessian: Vec<f64>,
    gradient: Vec<f64>,
}

impl CompactBlock {
    /// Starts an empty block over the columns of `mask`'s joints, then `shape_start..p`.
    fn start(&mut self, mask: JointMask, shape_start: usize, p: usize) {
        self.mask = Some(mask);
        self.cols.clear();
        let mut bits = mask;
        while bits != 0 {
            let joint = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            self.cols
                .extend((3 * joint..3 * joint + 3).map(|c| c as u16));
        }
        self.cols.extend((shape_start..p).map(|c| c as u16));
        let nc = self.cols.len();
        self.hessian.clear();
        self.hessian.resize(nc * nc, 0.0);
        self.gradient.clear();
        self.gradient.resize(nc, 0.0);
    }

    /// Adds one row `j` (over the block's columns) with weight `w` and `wr = w r`.
    #[inline]
    fn add_row(&mut self, j: &[f64], w: f64, wr: f64) {
        let nc = j.len();
        for (q, &jq) in j.iter().enumerate() {
            let ja = w * jq;
            self.gradient[q] += wr * jq;
            let line = &mut self.hessian[q * nc..q * nc + q + 1];
            for (h, &jb) in line.iter_mut().zip(&j[..=q]) {
                *h += ja * jb;
            }
        }
    }

    /// Adds the block into the dense `p x p` block (lower part) and gradient.
    fn flush_into(&mut self, dense: &mut [f64], dense_gradient: &mut [f64], p: usize) {
        if self.mask.is_none() {
            return;
        }
        let nc = self.cols.len();
        for (q, &a) in self.cols.iter().enumerate() {
            let a = a as usize;
            dense_gradient[a] += self.gradient[q];
            let line = &mut dense[a * p..(a + 1) * p];
            for (&b, &h) in self.cols[..=q].iter().zip(&self.hessian[q * nc..]) {
                line[b as usize] += h;
            }
        }
    }
}
