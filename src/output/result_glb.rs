//! `result.glb` of a fit: the fusion shape T_Fu (section 4.2) as a skinned mesh on the joints
//! J(beta), with the sequence's per-frame poses theta_k and translations as an animation, so any
//! glTF viewer plays the estimated body through the sequence. Metres, +Y up (glTF's frame).

use crate::io::glb::GlbBuilder;
use crate::model::glb::skinned::{
    inverse_bind_matrices, joint_nodes, joint_offset, joint_rotation, skin, skinned_attributes,
};
use crate::model::kinematics::Pose;
use crate::model::shape::joints;
use crate::model::BodyModel;
use glam::DVec3;
use serde_json::json;

/// What `result.glb` shows: a template in the model's topology and rest pose, posed per frame.
pub struct AnimatedBody<'a> {
    /// The body model whose skeleton and skinning weights pose the template.
    pub model: &'a BodyModel,
    /// Rest-pose vertices (T_Fu), one per model vertex.
    pub template: &'a [DVec3],
    /// Shape coefficients: the joints are J(beta).
    pub beta: &'a [f64],
    /// One pose per frame (theta_k and translation).
    pub poses: &'a [Pose],
    /// Each frame's time in seconds, increasing.
    pub times: &'a [f64],
    /// Each frame's name (its input stem), kept in the file's extras.
    pub frame_names: &'a [String],
}

/// The `.glb` bytes: mesh node 0, joint nodes from 1 (showing the first frame's pose), and one
/// animation `sequence` with a rotation channel per joint and the root's translation, linearly
/// interpolated between frames (rotations as quaternions, so viewers slerp). Pose correctives
/// of SMPL files are not representable in glTF skinning and are left out.
pub fn write_result_glb(body: &AnimatedBody) -> Result<Vec<u8>, String> {
    let model = body.model;
    let n_frames = body.poses.len();
    if body.template.len() != model.n_vertices() {
        return Err(format!(
            "the template has {} vertices, the model {}",
            body.template.len(),
            model.n_vertices()
        ));
    }
    if n_frames == 0 || body.times.len() != n_frames || body.frame_names.len() != n_frames {
        return Err("an animation needs one time and one name per pose, and a pose".into());
    }
    if body.times.windows(2).any(|t| t[1] <= t[0]) {
        return Err("frame times must increase".into());
    }
    if let Some(k) = body
        .poses
        .iter()
        .position(|p| p.rotations.len() != model.n_joints())
    {
        return Err(format!("pose {k} does not have one rotation per joint"));
    }

    let mut g = GlbBuilder::default();
    let rest_joints = joints(model, body.beta);
    let (attributes, indices) = skinned_attributes(&mut g, model, body.template);
    let ibm = inverse_bind_matrices(&mut g, &rest_joints);
    let mut nodes = vec![json!({"name": "body", "mesh": 0, "skin": 0})];
    nodes.extend(joint_nodes(model, &rest_joints, Some(&body.poses[0])));

    let times: Vec<f32> = body.times.iter().map(|&t| t as f32).collect();
    let input = g.floats(&times, 1, "SCALAR", None, true);
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    for j in 0..model.n_joints() {
        let rotations: Vec<f32> = body
            .poses
            .iter()
            .flat_map(|p| joint_rotation(p, j))
            .collect();
        let output = g.floats(&rotations, 4, "VEC4", None, false);
        channels.push(
            json!({"sampler": samplers.len(), "target": {"node": j + 1, "path": "rotation"}}),
        );
        samplers.push(json!({"input": input, "output": output, "interpolation": "LINEAR"}));
    }
    let root = model
        .skeleton()
        .parents()
        .iter()
        .position(Option::is_none)
        .unwrap_or(0);
    let root_offset = joint_offset(model, &rest_joints, root);
    let translations: Vec<DVec3> = body
        .poses
        .iter()
        .map(|p| root_offset + p.translation)
        .collect();
    let output = g.vec3s(&translations, None, false);
    channels.push(
        json!({"sampler": samplers.len(), "target": {"node": root + 1, "path": "translation"}}),
    );
    samplers.push(json!({"input": input, "output": output, "interpolation": "LINEAR"}));

    let doc = json!({
        "asset": {"version": "2.0", "generator": concat!("bodyfuse ", env!("CARGO_PKG_VERSION"))},
        "extras": {"bodyfuse_result": {
            "content": "fusion shape T_Fu, posed per frame",
            "model": model.data().name, "model_version": model.data().version,
            "units": "m", "up": "+Y", "beta": body.beta, "frames": body.frame_names,
        }},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": nodes,
        "meshes": [{"name": "fusion_shape", "primitives": [{"attributes": attributes, "indices": indices, "mode": 4}]}],
        "skins": [skin(model.n_joints(), ibm)],
        "animations": [{"name": "sequence", "samplers": samplers, "channels": channels}],
    });
    Ok(g.finish(doc))
}
