//! Assembly of the Gauss-Newton normal equations `H delta = -g` over the free unknowns.
//!
//! The sparsity pattern is fixed per mesh and variable mask: 3x3 blocks on every vertex and mesh
//! edge of T_Est, each vertex's rows of the global parameters it can touch (the pose joints on
//! its and its neighbours' skinning chains, beta, translation), and a dense global block. The
//! matrix is stored as the lower triangle in CSC, built once; every iteration writes its values
//! in place, vertex by vertex, from the posed-vertex system of the data terms (chain rule
//! through `dv_i/dT_i = M_i` and the vertex's global Jacobian), the coupling term's constant
//! blocks (Eq. 5) and the priors (Eq. 6).

mod rows;

use super::coupling_term::Coupling;
use super::variables::{FreeVariables, UnknownLayout};
use super::vertex_system::{sym3_to_mat, VertexSystem};
use crate::geometry::MeshTopology;
use crate::model::{BodyJacobian, BodyModel, JointMask, PosedBody};
use glam::{DMat3, DVec3};

/// The normal equations with their fixed pattern and reusable buffers.
#[derive(Clone, Debug)]
pub struct NormalEquations {
    /// Where the unknowns sit.
    pub layout: UnknownLayout,
    free: FreeVariables,
    n_vertices: usize,
    /// CSC column starts of the lower triangle.
    pub col_ptr: Vec<usize>,
    /// CSC row indices (sorted within each column, the diagonal first).
    pub row_idx: Vec<usize>,
    /// CSC values of `H`.
    pub values: Vec<f64>,
    /// The half-gradient `g` (`dE/dx = 2 g`).
    pub gradient: Vec<f64>,
    /// Per vertex: its neighbours with the edge id, sorted by neighbour.
    nbr_offsets: Vec<usize>,
    nbrs: Vec<(u32, u32)>,
    /// Per vertex: how many neighbours have a larger index (their blocks are in its columns).
    n_upper: Vec<u32>,
    /// Per vertex: global unknown indices of its rows.
    grow_offsets: Vec<usize>,
    grow: Vec<u32>,
    /// Per vertex: the joints whose rotation moves it.
    vertex_masks: Vec<JointMask>,
    /// Per vertex: the union of its and its neighbours' masks.
    union_masks: Vec<JointMask>,
    jacobians: Vec<DVec3>,
    scratch: Vec<DVec3>,
    /// Dense `P x P` global block (row-major, lower part used) and gradient over all columns.
    dense: Vec<f64>,
    dense_gradient: Vec<f64>,
    /// Per vertex: where its Jacobian starts in `jacobians`, in units of `P` columns (row
    /// assembly), or [`rows::NO_SLOT`].
    slot_of: Vec<u32>,
}

impl NormalEquations {
    /// Builds the pattern for `model`'s mesh `topology` and the free variables.
    pub fn new(model: &BodyModel, topology: &MeshTopology, free: FreeVariables) -> Self {
        let layout = UnknownLayout::new(model, &free);
        let n = model.n_vertices();
        let p = layout.params.len();
        let all = FreeVariables::all_joints(model);
        let vertex_masks: Vec<JointMask> = (0..n)
            .map(|i| {
                if model.has_pose_correctives() {
                    all
                } else {
                    model.chain_mask(i)
                }
            })
            .collect();
        let mut adjacency: Vec<Vec<(u32, u32)>> = vec![Vec::new(); n];
        for (e, &[a, b]) in topology.edges().iter().enumerate() {
            adjacency[a as usize].push((b, e as u32));
            adjacency[b as usize].push((a, e as u32));
        }
        let mut nbr_offsets = vec![0];
        let mut nbrs = Vec::new();
        let mut n_upper = Vec::with_capacity(n);
        let mut union_masks = Vec::with_capacity(n);
        for (i, list) in adjacency.iter_mut().enumerate() {
            list.sort_unstable();
            list.dedup_by_key(|x| x.0);
            n_upper.push(list.iter().filter(|&&(j, _)| j as usize > i).count() as u32);
            let mut mask = vertex_masks[i];
            for &(j, _) in list.iter() {
                mask |= vertex_masks[j as usize];
            }
            union_masks.push(mask);
            nbrs.extend_from_slice(list);
            nbr_offsets.push(nbrs.len());
        }
        let nt = layout.n_template;
        let ng = layout.n_global();
        let mut grow_offsets = vec![0];
        let mut grow = Vec::new();
        let mut col_ptr = vec![0usize];
        let mut row_idx = Vec::new();
        if nt > 0 {
            for i in 0..n {
                for (u, &col) in layout.global_column.iter().enumerate() {
                    let touches =
                        col >= 3 * layout.params.n_joints || union_masks[i] & (1 << (col / 3)) != 0;
                    if touches {
                        grow.push(u as u32);
                    }
                }
                grow_offsets.push(grow.len());
                let upper = &nbrs[nbr_offsets[i]..nbr_offsets[i + 1]];
                for c in 0..3 {
                    row_idx.extend((c..3).map(|r| 3 * i + r));
                    for &(j, _) in upper.iter().filter(|&&(j, _)| j as usize > i) {
                        row_idx.extend((0..3).map(|r| 3 * j as usize + r));
                    }
                    row_idx.extend(
                        grow[grow_offsets[i]..grow_offsets[i + 1]]
                            .iter()
                            .map(|&u| nt + u as usize),
                    );
                    col_ptr.push(row_idx.len());
                }
            }
        }
        for u in 0..ng {
            row_idx.extend((u..ng).map(|r| nt + r));
            col_ptr.push(row_idx.len());
        }
        let values = vec![0.0; row_idx.len()];
        Self {
            gradient: vec![0.0; nt + ng],
            layout,
            free,
            n_vertices: n,
            col_ptr,
            row_idx,
            values,
            nbr_offsets,
            nbrs,
            n_upper,
            grow_offsets,
            grow,
            vertex_masks,
            union_masks,
            jacobians: Vec::new(),
            scratch: vec![DVec3::ZERO; p],
            dense: vec![0.0; p * p],
            dense_gradient: vec![0.0; p],
            slot_of: Vec::new(),
        }
    }

    /// The free variables this pattern was built for.
    pub fn free(&self) -> FreeVariables {
        self.free
    }

    /// Number of unknowns.
    pub fn len(&self) -> usize {
        self.layout.len()
    }

    /// Whether there are no unknowns.
    pub fn is_empty(&self) -> bool {
        self.layout.is_empty()
    }

    /// Position of the diagonal entry of column `c` in [`Self::values`].
    pub fn diagonal_position(&self, c: usize) -> usize {
        self.col_ptr[c]
    }

    /// Writes `H` and `g` from the data terms' posed-vertex `system`, the coupling term (for a
    /// free template; its half-gradients `coupling_grad_t` per vertex and `coupling_grad_beta`
    /// over K) and the prior blocks `prior_hessian` / `prior_gradient` over the global columns.
    #[allow(clippy::too_many_arguments)]
    pub fn assemble(
        &mut self,
        model: &BodyModel,
        posed: &PosedBody,
        system: &VertexSystem,
        coupling: Option<(&Coupling, &[DVec3], &[f64], bool)>,
        prior_hessian: &[f64],
        prior_gradient: &[f64],
    ) {
        let n = self.n_vertices;
        let p = self.layout.params.len();
        let nj = self.layout.params.n_joints;
        let k = self.layout.params.n_shape;
        let nt = self.layout.n_template;
        let any_global = self.layout.n_global() > 0;
        // Pose joints whose columns are free: the others' Jacobian columns are never read.
        let free_pose = self.free.pose;
        self.values.fill(0.0);
        self.gradient.fill(0.0);
        self.dense.copy_from_slice(prior_hessian);
        self.dense_gradient.copy_from_slice(prior_gradient);
        let jac = BodyJacobian::new(model, posed);
        // A vertex no data row touches has a zero diagonal block (every point on a triangle adds
        // to its corners' diagonal blocks) and zero edge blocks: skip its global rows.
        let touched =
            |i: usize| system.diagonal[i] != [0.0; 6] || system.gradient[i] != DVec3::ZERO;
        if any_global {
            self.jacobians.resize(n * p, DVec3::ZERO);
            for i in (0..n).filter(|&i| touched(i)) {
                jac.write_vertex(i, &mut self.jacobians[i * p..(i + 1) * p]);
            }
        }
        let shape_start = 3 * nj;
        for i in 0..n {
            let m_i = posed.blended_rotations[i];
            let s_ii = sym3_to_mat(&system.diagonal[i]);
            let h_i = system.gradient[i];
            let nbr = self.nbr_offsets[i]..self.nbr_offsets[i + 1];
            if any_global && touched(i) {
                // E_i = sum_j S_ij D_j over the non-zero columns (untouched j have S_ij = 0).
                let scratch = &mut self.scratch;
                scratch.fill(DVec3::ZERO);
                let mut add_vertex = |s: &DMat3, j: usize, jacs: &[DVec3]| {
                    let d = &jacs[j * p..(j + 1) * p];
                    let mut bits = self.vertex_masks[j] & free_pose;
                    while bits != 0 {
                        let joint = bits.trailing_zeros() as usize;
                        bits &= bits - 1;
                        for col in 3 * joint..3 * joint + 3 {
                            scratch[col] += *s * d[col];
                        }
                    }
                    for col in shape_start..p {
                        scratch[col] += *s * d[col];
                    }
                };
                add_vertex(&s_ii, i, &self.jacobians);
                for &(j, e) in &self.nbrs[nbr.clone()] {
                    let block = &system.edges[e as usize];
                    if *block != [0.0; 6] {
                        add_vertex(&sym3_to_mat(block), j as usize, &self.jacobians);
                    }
                }
                // Dense block (lower) += D_i^T E_i, gradient += D_i^T h_i.
                let d = &self.jacobians[i * p..(i + 1) * p];
                let umask = self.union_masks[i] & free_pose;
                let mut cols_d = [0u16; 256];
                let mut nd = 0;
                let mut bits = self.vertex_masks[i] & free_pose;
                while bits != 0 {
                    let joint = bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    for col in 3 * joint..3 * joint + 3 {
                        cols_d[nd] = col as u16;
                        nd += 1;
                    }
                }
                for col in shape_start..p {
                    cols_d[nd] = col as u16;
                    nd += 1;
                }
                for &a in &cols_d[..nd] {
                    let a = a as usize;
                    let da = d[a];
                    self.dense_gradient[a] += da.dot(h_i);
                    let row = &mut self.dense[a * p..a * p + a + 1];
                    let mut bits = umask;
                    while bits != 0 {
                        let joint = bits.trailing_zeros() as usize;
                        bits &= bits - 1;
                        for b in 3 * joint..(3 * joint + 3).min(a + 1) {
                            row[b] += da.dot(scratch[b]);
                        }
                    }
                    for b in shape_start..a + 1 {
                        row[b] += da.dot(scratch[b]);
                    }
                }
            }
            if nt == 0 {
                continue;
            }
            if any_global && !touched(i) {
                self.scratch.fill(DVec3::ZERO);
            }
            // Template blocks.
            let mut h_diag = m_i.transpose() * s_ii * m_i;
            let mut g_t = m_i.transpose() * h_i;
            let mut cpl_shape: Option<&[f64]> = None;
            if let Some((c, grad_t, _, with_shape)) = coupling {
                h_diag += DMat3::from_diagonal(DVec3::splat(c.vertex_weight[i]));
                g_t += grad_t[i];
                if with_shape {
                    cpl_shape = Some(&c.shape_block[3 * k * i..3 * k * (i + 1)]);
                }
            }
            for a in 0..3 {
                self.gradient[3 * i + a] = g_t[a];
            }
            let upper = self.n_upper[i] as usize;
            let grows = &self.grow[self.grow_offsets[i]..self.grow_offsets[i + 1]];
            // H_TB rows for this vertex: M_i^T E_i (+ coupling shape block).
            let mut base = [0usize; 3];
            for c in 0..3 {
                base[c] = self.col_ptr[3 * i + c];
                let mut pos = base[c];
                for r in c..3 {
                    self.values[pos] = h_diag.col(c)[r];
                    pos += 1;
                }
                base[c] = pos;
            }
            for &(j, e) in self.nbrs[nbr].iter().filter(|&&(j, _)| j as usize > i) {
                let j = j as usize;
                let s = sym3_to_mat(&system.edges[e as usize]);
                let mut b = m_i.transpose() * s * posed.blended_rotations[j];
                if let Some((c, ..)) = coupling {
                    b -= DMat3::from_diagonal(DVec3::splat(c.edge_weight[e as usize]));
                }
                // Entry (row 3j + r, column 3i + c) = B[c][r].
                for c in 0..3 {
                    for r in 0..3 {
                        self.values[base[c] + r] = b.col(r)[c];
                    }
                    base[c] += 3;
                }
            }
            debug_assert!(base[0] == self.col_ptr[3 * i] + 3 + 3 * upper);
            for (q, &u) in grows.iter().enumerate() {
                let col = self.layout.global_column[u as usize];
                let mut v = m_i.transpose() * self.scratch[col];
                if let Some(block) = cpl_shape {
                    if col >= shape_start && col < shape_start + k {
                        let kk = col - shape_start;
                        v += DVec3::new(block[kk], block[k + kk], block[2 * k + kk]);
                    }
                }
                for c in 0..3 {
                    self.values[base[c] + q] = v[c];
                }
            }
        }
        if let Some((c, _, grad_beta, with_shape)) = coupling {
            if with_shape {
                for a in 0..k {
                    self.dense_gradient[shape_start + a] += grad_beta[a];
                    for b in 0..=a {
                        self.dense[(shape_start + a) * p + shape_start + b] +=
                            c.shape_hessian[a * k + b];
                    }
                }
            }
        }
        self.copy_dense();
    }

    /// Copies the dense global block and gradient (lower triangle, all columns) into the free
    /// unknowns' entries.
    fn copy_dense(&mut self) {
        let p = self.layout.params.len();
        let nt = self.layout.n_template;
        let ng = self.layout.n_global();
        for u in 0..ng {
            let cu = self.layout.global_column[u];
            self.gradient[nt + u] = self.dense_gradient[cu];
            let start = self.col_ptr[nt + u];
            for (q, r) in (u..ng).enumerate() {
                let cr = self.layout.global_column[r];
                self.values[start + q] = self.dense[cr * p + cu];
            }
        }
    }

    /// `y = H x` with the stored lower triangle.
    pub fn multiply(&self, x: &[f64], y: &mut [f64]) {
        y.fill(0.0);
        for c in 0..self.col_ptr.len() - 1 {
            let xc = x[c];
            let mut acc = 0.0;
            for pos in self.col_ptr[c]..self.col_ptr[c + 1] {
                let r = self.row_idx[pos];
                let v = self.values[pos];
                if r == c {
                    acc += v * xc;
                } else {
                    acc += v * x[r];
                    y[r] += v * xc;
                }
            }
            y[c] += acc;
        }
    }

    /// The diagonal of `H`.
    pub fn diagonal(&self, out: &mut Vec<f64>) {
        out.clear();
        out.extend((0..self.len()).map(|c| self.values[self.col_ptr[c]]));
    }
}
