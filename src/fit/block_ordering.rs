//! A fill-reducing ordering of the normal equations computed on their block graph.
//!
//! The free-form template's unknowns come in 3x3 blocks (x, y, z of one vertex of T_Est,
//! section 4.1), whose rows and columns share one pattern. Approximate minimum degree on the
//! graph of blocks (one node per vertex, one per global unknown) costs about a ninth of AMD on
//! the scalar pattern and orders each block's unknowns together, which the supernodal
//! factorisation prefers anyway. The permutation is then expanded back to scalar unknowns.

use super::error::FitError;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::amd;
use faer::sparse::SymbolicSparseColMatRef;

/// The block AMD ordering of a symmetric matrix given by the CSC pattern of its lower triangle
/// (`col_ptr`, `row_idx`, `n` unknowns) and the partition of its unknowns into consecutive
/// blocks (`block_starts`: ascending, from 0, ending at `n`). Returns the permutation and its
/// inverse (`perm[k]` is the unknown eliminated k-th).
pub fn block_amd(
    col_ptr: &[usize],
    row_idx: &[usize],
    block_starts: &[usize],
) -> Result<(Vec<usize>, Vec<usize>), FitError> {
    let n = col_ptr.len() - 1;
    let nb = block_starts.len() - 1;
    let mut block_of = vec![0usize; n];
    for b in 0..nb {
        block_of[block_starts[b]..block_starts[b + 1]].fill(b);
    }
    // The block pattern's lower triangle, sorted and deduplicated per block column.
    let mut b_col_ptr = Vec::with_capacity(nb + 1);
    let mut b_row_idx = Vec::new();
    let mut mark = vec![usize::MAX; nb];
    b_col_ptr.push(0);
    for b in 0..nb {
        let start = b_row_idx.len();
        for c in block_starts[b]..block_starts[b + 1] {
            for &r in &row_idx[col_ptr[c]..col_ptr[c + 1]] {
                let rb = block_of[r];
                if rb >= b && mark[rb] != b {
                    mark[rb] = b;
                    b_row_idx.push(rb);
                }
            }
        }
        b_row_idx[start..].sort_unstable();
        b_col_ptr.push(b_row_idx.len());
    }
    let pattern = SymbolicSparseColMatRef::new_checked(nb, nb, &b_col_ptr, None, &b_row_idx);
    let mut b_perm = vec![0usize; nb];
    let mut b_inv = vec![0usize; nb];
    let req = amd::order_scratch::<usize>(nb, b_row_idx.len());
    let mut buffer = MemBuffer::try_new(req)
        .map_err(|_| FitError::LinearSolve("out of memory for the ordering".into()))?;
    amd::order(
        &mut b_perm,
        &mut b_inv,
        pattern,
        amd::Control::default(),
        MemStack::new(&mut buffer),
    )
    .map_err(|e| FitError::LinearSolve(format!("ordering: {e:?}")))?;
    let mut perm = Vec::with_capacity(n);
    for &b in &b_perm {
        perm.extend(block_starts[b]..block_starts[b + 1]);
    }
    let mut inv = vec![0usize; n];
    for (k, &c) in perm.iter().enumerate() {
        inv[c] = k;
    }
    Ok((perm, inv))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_blocks_together_and_is_a_permutation() {
        // A path of three 2-unknown blocks plus one unknown coupled to all (lower CSC).
        let n = 7;
        let mut col_ptr = vec![0];
        let mut row_idx = Vec::new();
        for c in 0..n {
            let b = c / 2;
            for r in c..n {
                let rb = r / 2;
                if rb == b || rb == b + 1 || r == 6 {
                    row_idx.push(r);
                }
            }
            col_ptr.push(row_idx.len());
        }
        let (perm, inv) = block_amd(&col_ptr, &row_idx, &[0, 2, 4, 6, 7]).unwrap();
        let mut sorted = perm.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..n).collect::<Vec<_>>());
        for (k, &c) in perm.iter().enumerate() {
            assert_eq!(inv[c], k);
        }
        for a in [0, 2, 4] {
            assert_eq!(inv[a + 1], inv[a] + 1, "block at {a} split");
        }
    }
}
