//! Unposing (inverse skinning): brings posed points back to the rest pose with the skinning of
//! Eq. (1) inverted per vertex, as section 4.2 does to gather cloth alignments into the fusion scan.

use super::pose_correctives::add_pose_correctives;
use super::skinning::PosedBody;
use super::BodyModel;
use glam::{DMat3, DVec3};

/// Blended rotations with `|det|` below this are treated as degenerate.
const MIN_DET: f64 = 1e-6;

/// The rest-pose position of `x`, a posed point moving with vertex `i`:
/// `T = M_i^-1 (x - b_i) - B_p,i(theta)`. Falls back to the inverse of vertex `i`'s dominant joint
/// rotation where blending makes `M_i` (nearly) singular.
pub fn unpose_point(model: &BodyModel, posed: &PosedBody, i: usize, x: DVec3) -> DVec3 {
    let m = posed.blended_rotations[i];
    let inverse = if m.determinant().abs() > MIN_DET {
        m.inverse()
    } else {
        let (js, ws) = model.data().skin.row_slices(i);
        let n = (0..ws.len())
            .max_by(|&a, &b| ws[a].total_cmp(&ws[b]))
            .unwrap_or(0);
        posed.kinematics.global_rotations[js[n] as usize].transpose()
    };
    let mut t = inverse * (x - posed.blended_offsets[i]);
    if model.has_pose_correctives() {
        let mut correction = DVec3::ZERO;
        add_pose_correctives(model, &posed.pose_features, i, &mut correction);
        t -= correction;
    }
    t
}

/// Unposes a mesh with the model's topology (e.g. a cloth alignment `T_cloth^k` posed by
/// `posed`): vertex `i` is inverted with vertex `i`'s skinning.
pub fn unpose_vertices(model: &BodyModel, posed: &PosedBody, positions: &[DVec3]) -> Vec<DVec3> {
    assert_eq!(
        positions.len(),
        model.n_vertices(),
        "one position per model vertex"
    );
    positions
        .iter()
        .enumerate()
        .map(|(i, &x)| unpose_point(model, posed, i, x))
        .collect()
}

/// The rigid world transform of vertex `i`'s skinning, `x = M_i T + b_i` (for callers that
/// transform normals or many points at once).
pub fn vertex_transform(posed: &PosedBody, i: usize) -> (DMat3, DVec3) {
    (posed.blended_rotations[i], posed.blended_offsets[i])
}
