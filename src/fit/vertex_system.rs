//! The data terms' Gauss-Newton system in posed-vertex space.
//!
//! Every data term of section 4.1 depends on the unknowns only through the posed vertices v_i of
//! M(T_Est, theta). A point on triangle (a, b, c) with barycentric weights b and unit direction n
//! from its closest point has d(dist)/dv_c = -b_c n (see `ClosestPoint`), so its IRLS row adds
//! `omega b_c b_c' n n^T` to the 3x3 block of the vertex pair (c, c') (a vertex or a mesh edge) and
//! `-omega b_c (s - q)` to vertex c's right-hand side. The normal equations over T_Est, beta,
//! theta and translation follow by the chain rule once per vertex (`normal_equations.rs`), so the
//! per-point work is independent of the number of global parameters.

use glam::DVec3;

/// A symmetric 3x3 block stored as (xx, xy, xz, yy, yz, zz).
pub type Sym3 = [f64; 6];

/// One scalar residual `r` of the data terms with `d r / d v_c = coefficient_c n` for up to
/// three posed vertices (a point-to-surface distance, or one coordinate of a vertex).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResidualRow {
    /// The vertices it depends on (`coefficient` 0 for unused slots).
    pub vertices: [u32; 3],
    /// `d r / d v_c` along `direction`, per vertex.
    pub coefficients: [f64; 3],
    /// The unit direction of the derivative.
    pub direction: DVec3,
    /// The residual.
    pub residual: f64,
    /// Its IRLS weight.
    pub omega: f64,
}

/// Gauss-Newton blocks over posed vertices: `H = sum omega J^T J`, `g = sum omega r J` (so the
/// quadratic model of the data energy is `E + 2 g.dv + dv^T H dv`).
///
/// In row mode ([`VertexSystem::reset_rows`]) the residuals are kept as [`ResidualRow`]s
/// instead: when only the global parameters are free and the residuals are few, building the
/// global block row by row is cheaper than through the per-vertex blocks.
#[derive(Clone, Debug, Default)]
pub struct VertexSystem {
    /// Block (i, i) per vertex.
    pub diagonal: Vec<Sym3>,
    /// Block (a, b) = block (b, a) per mesh edge (the topology's edge numbering).
    pub edges: Vec<Sym3>,
    /// `g` per vertex.
    pub gradient: Vec<DVec3>,
    /// The residuals, in row mode.
    pub rows: Vec<ResidualRow>,
    /// Whether residuals are kept as rows (no blocks).
    pub row_mode: bool,
}

impl VertexSystem {
    /// Zeroed blocks for `vertices` vertices and `edges` edges (reusing the buffers).
    pub fn reset(&mut self, vertices: usize, edges: usize) {
        self.row_mode = false;
        self.rows.clear();
        self.diagonal.clear();
        self.diagonal.resize(vertices, [0.0; 6]);
        self.edges.clear();
        self.edges.resize(edges, [0.0; 6]);
        self.gradient.clear();
        self.gradient.resize(vertices, DVec3::ZERO);
    }

    /// Row mode: no blocks, residuals kept as rows.
    pub fn reset_rows(&mut self) {
        self.row_mode = true;
        self.rows.clear();
        self.diagonal.clear();
        self.edges.clear();
        self.gradient.clear();
    }

    /// Adds one point-to-surface residual `dist = |offset|` with `offset = s - q`, the closest
    /// point q on `triangle` (corner vertices `corners`, edge ids `edges`, local edge k from
    /// corner k to k + 1) at barycentric `bary`, with IRLS weight `omega`.
    #[inline]
    pub fn add_point(
        &mut self,
        corners: [u32; 3],
        edges: [u32; 3],
        bary: DVec3,
        offset: DVec3,
        omega: f64,
    ) {
        let d2 = offset.length_squared();
        if !(d2 > 1e-24) || omega == 0.0 {
            return;
        }
        if self.row_mode {
            let d = d2.sqrt();
            self.rows.push(ResidualRow {
                vertices: corners,
                coefficients: (-bary).to_array(),
                direction: offset / d,
                residual: d,
                omega,
            });
            return;
        }
        // omega n n^T with n = offset / |offset|.
        let s = omega / d2;
        let o = offset;
        let nn = [
            s * o.x * o.x,
            s * o.x * o.y,
            s * o.x * o.z,
            s * o.y * o.y,
            s * o.y * o.z,
            s * o.z * o.z,
        ];
        let b = bary.to_array();
        for c in 0..3 {
            if b[c] == 0.0 {
                continue;
            }
            let v = corners[c] as usize;
            add_scaled(&mut self.diagonal[v], &nn, b[c] * b[c]);
            self.gradient[v] -= o * (omega * b[c]);
            let c2 = (c + 1) % 3;
            if b[c2] != 0.0 {
                add_scaled(&mut self.edges[edges[c] as usize], &nn, b[c] * b[c2]);
            }
        }
    }

    /// Adds a point-to-point residual vector `offset = v_i - p` on vertex `i` with weight
    /// `omega` (energy `omega |offset|^2`; the model-to-scan term).
    #[inline]
    pub fn add_vertex_offset(&mut self, i: usize, offset: DVec3, omega: f64) {
        if self.row_mode {
            for axis in 0..3 {
                self.add_vertex_axis(i, axis, offset[axis], omega);
            }
            return;
        }
        let d = &mut self.diagonal[i];
        d[0] += omega;
        d[3] += omega;
        d[5] += omega;
        self.gradient[i] += offset * omega;
    }
}

impl VertexSystem {
    /// Adds a residual along one coordinate axis of vertex `i`: `r = v_i[axis] - target`
    /// given as `offset`, with weight `omega` (energy `omega r^2`; the floor term).
    #[inline]
    pub fn add_vertex_axis(&mut self, i: usize, axis: usize, offset: f64, omega: f64) {
        if self.row_mode {
            let mut direction = DVec3::ZERO;
            direction[axis] = 1.0;
            self.rows.push(ResidualRow {
                vertices: [i as u32, 0, 0],
                coefficients: [1.0, 0.0, 0.0],
                direction,
                residual: offset,
                omega,
            });
            return;
        }
        const DIAGONAL: [usize; 3] = [0, 3, 5];
        self.diagonal[i][DIAGONAL[axis]] += omega;
        self.gradient[i][axis] += offset * omega;
    }
}

#[inline]
fn add_scaled(block: &mut Sym3, add: &Sym3, scale: f64) {
    for k in 0..6 {
        block[k] += add[k] * scale;
    }
}

/// The block as a matrix.
pub fn sym3_to_mat(s: &Sym3) -> glam::DMat3 {
    glam::DMat3::from_cols(
        DVec3::new(s[0], s[1], s[2]),
        DVec3::new(s[1], s[3], s[4]),
        DVec3::new(s[2], s[4], s[5]),
    )
}
