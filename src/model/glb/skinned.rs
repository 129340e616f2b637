//! The parts of a `.glb` that make a body a skinned mesh any viewer can pose: vertex attributes
//! with joint weights, the joint node hierarchy, inverse bind matrices and the skin. Shared by the
//! model file ([`super::write_model`]) and a fit's animated `result.glb`.

use crate::io::glb::{GlbBuilder, ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER, UBYTE, UINT};
use crate::model::kinematics::Pose;
use crate::model::normals::vertex_normals;
use crate::model::BodyModel;
use glam::{DQuat, DVec3};
use serde_json::{json, Map, Value};

/// `POSITION`, `NORMAL`, `JOINTS_n` / `WEIGHTS_n` (four influences per set) of a mesh with the
/// model's topology and skinning at rest positions `positions`; returns them with the index
/// accessor of the model's triangles.
pub(crate) fn skinned_attributes(
    g: &mut GlbBuilder,
    model: &BodyModel,
    positions: &[DVec3],
) -> (Map<String, Value>, usize) {
    let d = model.data();
    let n = model.n_vertices();
    let mut attributes = Map::new();
    attributes.insert(
        "POSITION".into(),
        json!(g.vec3s(positions, Some(ARRAY_BUFFER), true)),
    );
    let normals = vertex_normals(positions, &d.triangles);
    attributes.insert(
        "NORMAL".into(),
        json!(g.vec3s(&normals, Some(ARRAY_BUFFER), false)),
    );
    let max_influences = (0..n).map(|i| d.skin.row(i).count()).max().unwrap_or(1);
    for set in 0..max_influences.div_ceil(4) {
        let mut joints = Vec::with_capacity(4 * n);
        let mut weights = Vec::with_capacity(4 * n);
        for i in 0..n {
            let mut row = d.skin.row(i).skip(4 * set);
            for _ in 0..4 {
                let (j, w) = row.next().unwrap_or((0, 0.0));
                joints.push(j as u8);
                weights.push(w as f32);
            }
        }
        let ji = g.push(&joints, UBYTE, "VEC4", n, Some(ARRAY_BUFFER), None);
        attributes.insert(format!("JOINTS_{set}"), json!(ji));
        attributes.insert(
            format!("WEIGHTS_{set}"),
            json!(g.floats(&weights, 4, "VEC4", Some(ARRAY_BUFFER), false)),
        );
    }
    let flat: Vec<u32> = d.triangles.iter().flatten().copied().collect();
    let indices = g.push(
        bytemuck::cast_slice(&flat),
        UINT,
        "SCALAR",
        flat.len(),
        Some(ELEMENT_ARRAY_BUFFER),
        None,
    );
    (attributes, indices)
}

/// One translation-only inverse bind matrix per rest joint (every joint frame is the world frame
/// at rest); returns the accessor.
pub(crate) fn inverse_bind_matrices(g: &mut GlbBuilder, rest_joints: &[DVec3]) -> usize {
    let mut ibm = Vec::with_capacity(16 * rest_joints.len());
    for j in rest_joints {
        let t = -j.as_vec3();
        ibm.extend_from_slice(&[
            1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0., t.x, t.y, t.z, 1.,
        ]);
    }
    g.floats(&ibm, 16, "MAT4", None, false)
}

/// The joint nodes, numbered from 1 (node 0 is the mesh): each at its rest offset from its
/// parent, optionally rotated and (root) translated by `pose`.
pub(crate) fn joint_nodes(
    model: &BodyModel,
    rest_joints: &[DVec3],
    pose: Option<&Pose>,
) -> Vec<Value> {
    let skeleton = model.skeleton();
    (0..model.n_joints())
        .map(|j| {
            let parent = skeleton.parent(j);
            let mut offset = joint_offset(model, rest_joints, j);
            let mut node = json!({"name": model.data().skeleton.names()[j]});
            if let Some(pose) = pose {
                if parent.is_none() {
                    offset += pose.translation;
                }
                if pose.rotations[j] != DVec3::ZERO {
                    node["rotation"] = json!(joint_rotation(pose, j));
                }
            }
            node["translation"] = json!(offset.as_vec3().to_array());
            let children: Vec<usize> = skeleton.children(j).map(|c| c + 1).collect();
            if !children.is_empty() {
                node["children"] = json!(children);
            }
            node
        })
        .collect()
}

/// Joint `j`'s rest offset from its parent (from the origin for the root).
pub(crate) fn joint_offset(model: &BodyModel, rest_joints: &[DVec3], j: usize) -> DVec3 {
    rest_joints[j]
        - model
            .skeleton()
            .parent(j)
            .map_or(DVec3::ZERO, |p| rest_joints[p])
}

/// Joint `j`'s rotation in `pose` as a glTF quaternion `[x, y, z, w]`.
pub(crate) fn joint_rotation(pose: &Pose, j: usize) -> [f32; 4] {
    DQuat::from_scaled_axis(pose.rotations[j])
        .normalize()
        .as_quat()
        .to_array()
}

/// The skin over joint nodes `1..=n_joints` with its inverse bind matrices.
pub(crate) fn skin(n_joints: usize, inverse_bind_matrices: usize) -> Value {
    json!({"joints": (1..=n_joints).collect::<Vec<_>>(), "inverseBindMatrices": inverse_bind_matrices, "skeleton": 1})
}
