//! Writes a body model, optionally posed as an instance, as a `.glb` that standard viewers open
//! (skinned mesh, shape morph targets, joint hierarchy) and that [`super::read_model`] reads back.

use super::skinned::{inverse_bind_matrices, joint_nodes, skin, skinned_attributes};
use super::{EXTRAS_KEY, FORMAT_NAME, FORMAT_VERSION};
use crate::io::glb::{GlbBuilder, ARRAY_BUFFER};
use crate::model::kinematics::Pose;
use crate::model::parts::Part;
use crate::model::pose_correctives::{add_pose_correctives, pose_features};
use crate::model::rotation::rodrigues;
use crate::model::shape::joints;
use crate::model::BodyModel;
use glam::DVec3;
use serde_json::{json, Value};

/// A posed instance to bake into the file: viewers show it, the model data stays complete.
#[derive(Clone, Debug)]
pub struct Instance {
    /// Shape coefficients (the morph target weights).
    pub beta: Vec<f64>,
    /// Joint rotations (node rotations) and translation (on the root joint).
    pub pose: Pose,
}

/// Serialises `model` in the bodyfuse body model format; with `instance`, the file also shows
/// that shape (morph weights) and pose (joint node rotations, plus a baked `pose_correctives`
/// morph target for models that have them) in any viewer.
pub fn write_model(model: &BodyModel, instance: Option<&Instance>) -> Vec<u8> {
    let d = model.data();
    let n = model.n_vertices();
    let nj = model.n_joints();
    let k = model.n_shape();
    let mut g = GlbBuilder::default();

    let beta: Vec<f64> = instance.map(|i| i.beta.clone()).unwrap_or_default();
    let rest_joints = joints(model, &beta);
    let (mut attributes, indices) = skinned_attributes(&mut g, model, &d.template);
    let labels: Vec<f32> = d.parts.iter().map(|&p| p as u8 as f32).collect();
    attributes.insert(
        "_PART".into(),
        json!(g.floats(&labels, 1, "SCALAR", Some(ARRAY_BUFFER), false)),
    );
    let coupling: Vec<f32> = d.coupling.iter().map(|&w| w as f32).collect();
    attributes.insert(
        "_COUPLING".into(),
        json!(g.floats(&coupling, 1, "SCALAR", Some(ARRAY_BUFFER), false)),
    );

    let mut targets = Vec::with_capacity(k + 1);
    let mut names: Vec<String> = Vec::with_capacity(k + 1);
    for kk in 0..k {
        let t: Vec<f32> = (0..n)
            .flat_map(|i| {
                let dirs = model.shape_dirs_of(i);
                [dirs[kk], dirs[k + kk], dirs[2 * k + kk]]
            })
            .collect();
        targets.push(json!({"POSITION": g.floats(&t, 3, "VEC3", Some(ARRAY_BUFFER), true)}));
        names.push(format!("shape_{kk:02}"));
    }
    let mut weights: Vec<f64> = (0..k)
        .map(|kk| beta.get(kk).copied().unwrap_or(0.0))
        .collect();
    if let (Some(inst), true) = (instance, model.has_pose_correctives()) {
        let local: Vec<_> = inst.pose.rotations.iter().map(|&w| rodrigues(w)).collect();
        let features = pose_features(&local);
        let baked: Vec<DVec3> = (0..n)
            .map(|i| {
                let mut v = DVec3::ZERO;
                add_pose_correctives(model, &features, i, &mut v);
                v
            })
            .collect();
        targets.push(json!({"POSITION": g.vec3s(&baked, Some(ARRAY_BUFFER), true)}));
        names.push("pose_correctives".into());
        weights.push(1.0);
    }

    let ibm_acc = inverse_bind_matrices(&mut g, &rest_joints);
    let mut nodes = vec![json!({"name": "body", "mesh": 0, "skin": 0})];
    nodes.extend(joint_nodes(model, &rest_joints, instance.map(|i| &i.pose)));

    let prior = &d.pose_prior;
    let mean: Vec<f32> = prior.mean().iter().map(|&x| x as f32).collect();
    let prec: Vec<f32> = prior.precision().iter().map(|&x| x as f32).collect();
    let mut extras = json!({
        "format": FORMAT_NAME,
        "format_version": FORMAT_VERSION,
        "name": d.name,
        "version": d.version,
        "description": d.description,
        "rest_pose": d.rest_pose,
        "units": "m", "up": "+Y", "forward": "+Z",
        "mesh": 0, "skin": 0,
        "joint_names": d.skeleton.names(),
        "parents": d.skeleton.parents().iter().map(|p| p.map_or(-1, |p| p as i64)).collect::<Vec<_>>(),
        "joint_template": g.vec3s(&d.joint_template, None, false),
        "joint_shape_dirs": g.vec3s(&d.joint_shape_dirs, None, false),
        "shape_components": k,
        "shape_std": d.shape_std,
        "shape_variance_explained": d.shape_variance_explained,
        "part_names": Part::ALL.iter().map(|p| p.name()).collect::<Vec<_>>(),
        "part_labels_attribute": "_PART",
        "coupling_weights_attribute": "_COUPLING",
        "pose_prior": {
            "mean": g.floats(&mean, 1, "SCALAR", None, false),
            "precision": g.floats(&prec, 1, "SCALAR", None, false),
            "description": prior.description(),
        },
    });
    if let Some(p) = &d.pose_dirs {
        let pn = 9 * (nj - 1);
        let mut flat = Vec::with_capacity(p.len());
        for i in 0..n {
            for q in 0..pn {
                for c in 0..3 {
                    flat.push(p[(3 * i + c) * pn + q]);
                }
            }
        }
        extras["pose_dirs"] = json!(g.floats(&flat, 3, "VEC3", None, false));
    }
    if let Some(report) = d
        .build_report
        .as_deref()
        .and_then(|r| serde_json::from_str::<Value>(r).ok())
    {
        extras["build"] = report;
    }
    if let Some(inst) = instance {
        extras["instance"] = json!({
            "beta": inst.beta,
            "pose": inst.pose.to_flat(),
            "translation": inst.pose.translation.to_array(),
        });
    }
    let doc = json!({
        "asset": {"version": "2.0", "generator": concat!("bodyfuse ", env!("CARGO_PKG_VERSION"))},
        "extras": {EXTRAS_KEY: extras},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": nodes,
        "meshes": [{
            "name": "body",
            "primitives": [{"attributes": attributes, "indices": indices, "mode": 4, "targets": targets}],
            "weights": weights,
            "extras": {"targetNames": names},
        }],
        "skins": [skin(nj, ibm_acc)],
    });
    g.finish(doc)
}
