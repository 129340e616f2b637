//! Writes a body model, optionally posed as an instance, as a `.glb` that standard viewers open
//! (skinned mesh, shape morph targets, joint hierarchy) and that [`super::read_model`] reads back.

use super::{EXTRAS_KEY, FORMAT_NAME, FORMAT_VERSION};
use crate::model::kinematics::Pose;
use crate::model::normals::vertex_normals;
use crate::model::parts::Part;
use crate::model::pose_correctives::{add_pose_correctives, pose_features};
use crate::model::rotation::rodrigues;
use crate::model::shape::joints;
use crate::model::BodyModel;
use glam::{DQuat, DVec3};
use serde_json::{json, Value};

const FLOAT: u32 = 5126;
const UBYTE: u32 = 5121;
const UINT: u32 = 5125;
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;

/// A posed instance to bake into the file: viewers show it, the model data stays complete.
#[derive(Clone, Debug)]
pub struct Instance {
    /// Shape coefficients (the morph target weights).
    pub beta: Vec<f64>,
    /// Joint rotations (node rotations) and translation (on the root joint).
    pub pose: Pose,
}

/// One binary buffer with a view per accessor, each 4-byte aligned.
#[derive(Default)]
struct Builder {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Builder {
    fn push(
        &mut self,
        bytes: &[u8],
        component: u32,
        ty: &str,
        count: usize,
        target: Option<u32>,
        bounds: Option<(Vec<f32>, Vec<f32>)>,
    ) -> usize {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        let mut view =
            json!({"buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len()});
        if let Some(t) = target {
            view["target"] = json!(t);
        }
        self.bin.extend_from_slice(bytes);
        self.views.push(view);
        let mut acc = json!({"bufferView": self.views.len() - 1, "componentType": component, "count": count, "type": ty});
        if let Some((min, max)) = bounds {
            acc["min"] = json!(min);
            acc["max"] = json!(max);
        }
        self.accessors.push(acc);
        self.accessors.len() - 1
    }

    /// `f32` data with `width` components per element (`ty` names it).
    fn floats(
        &mut self,
        data: &[f32],
        width: usize,
        ty: &str,
        target: Option<u32>,
        bounds: bool,
    ) -> usize {
        let count = data.len() / width;
        let b = bounds.then(|| {
            let mut min = vec![f32::INFINITY; width];
            let mut max = vec![f32::NEG_INFINITY; width];
            for e in data.chunks_exact(width) {
                for c in 0..width {
                    min[c] = min[c].min(e[c]);
                    max[c] = max[c].max(e[c]);
                }
            }
            (min, max)
        });
        self.push(bytemuck::cast_slice(data), FLOAT, ty, count, target, b)
    }

    fn vec3s(&mut self, data: &[DVec3], target: Option<u32>, bounds: bool) -> usize {
        let flat: Vec<f32> = data.iter().flat_map(|v| v.as_vec3().to_array()).collect();
        self.floats(&flat, 3, "VEC3", target, bounds)
    }

    fn finish(mut self, mut doc: Value) -> Vec<u8> {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        doc["accessors"] = Value::Array(self.accessors);
        doc["bufferViews"] = Value::Array(self.views);
        doc["buffers"] = json!([{"byteLength": self.bin.len()}]);
        let mut text = serde_json::to_vec(&doc).expect("JSON values serialise");
        while text.len() % 4 != 0 {
            text.push(b' ');
        }
        let total = 12 + 8 + text.len() + 8 + self.bin.len();
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(text.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&text);
        out.extend_from_slice(&(self.bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&self.bin);
        out
    }
}

/// Serialises `model` in the bodyfuse body model format; with `instance`, the file also shows
/// that shape (morph weights) and pose (joint node rotations, plus a baked `pose_correctives`
/// morph target for models that have them) in any viewer.
pub fn write_model(model: &BodyModel, instance: Option<&Instance>) -> Vec<u8> {
    let d = model.data();
    let n = model.n_vertices();
    let nj = model.n_joints();
    let k = model.n_shape();
    let mut g = Builder::default();

    let beta: Vec<f64> = instance.map(|i| i.beta.clone()).unwrap_or_default();
    let rest_joints = joints(model, &beta);
    let mut attributes = serde_json::Map::new();
    attributes.insert(
        "POSITION".into(),
        json!(g.vec3s(&d.template, Some(ARRAY_BUFFER), true)),
    );
    let normals = vertex_normals(&d.template, &d.triangles);
    attributes.insert(
        "NORMAL".into(),
        json!(g.vec3s(&normals, Some(ARRAY_BUFFER), false)),
    );

    let max_infl = (0..n).map(|i| d.skin.row(i).count()).max().unwrap_or(1);
    let sets = max_infl.div_ceil(4);
    for s in 0..sets {
        let mut js = Vec::with_capacity(4 * n);
        let mut ws = Vec::with_capacity(4 * n);
        for i in 0..n {
            let row: Vec<(usize, f64)> = d.skin.row(i).skip(4 * s).take(4).collect();
            for e in 0..4 {
                let (j, w) = row.get(e).copied().unwrap_or((0, 0.0));
                js.push(j as u8);
                ws.push(w as f32);
            }
        }
        let ji = g.push(&js, UBYTE, "VEC4", n, Some(ARRAY_BUFFER), None);
        attributes.insert(format!("JOINTS_{s}"), json!(ji));
        attributes.insert(
            format!("WEIGHTS_{s}"),
            json!(g.floats(&ws, 4, "VEC4", Some(ARRAY_BUFFER), false)),
        );
    }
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
    let flat_tris: Vec<u32> = d.triangles.iter().flatten().copied().collect();
    let indices = g.push(
        bytemuck::cast_slice(&flat_tris),
        UINT,
        "SCALAR",
        flat_tris.len(),
        Some(ELEMENT_ARRAY_BUFFER),
        None,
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

    let mut ibm = Vec::with_capacity(16 * nj);
    for j in &rest_joints {
        let t = -j.as_vec3();
        ibm.extend_from_slice(&[
            1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0., t.x, t.y, t.z, 1.,
        ]);
    }
    let ibm_acc = g.floats(&ibm, 16, "MAT4", None, false);

    let mut nodes = vec![json!({"name": "body", "mesh": 0, "skin": 0})];
    for j in 0..nj {
        let parent = model.skeleton().parent(j);
        let mut offset = rest_joints[j] - parent.map_or(DVec3::ZERO, |p| rest_joints[p]);
        let mut node = json!({"name": d.skeleton.names()[j]});
        if let Some(inst) = instance {
            if parent.is_none() {
                offset += inst.pose.translation;
            }
            let q = DQuat::from_scaled_axis(inst.pose.rotations[j]).normalize();
            if inst.pose.rotations[j] != DVec3::ZERO {
                node["rotation"] = json!(q.as_quat().to_array());
            }
        }
        node["translation"] = json!(offset.as_vec3().to_array());
        let children: Vec<usize> = model.skeleton().children(j).map(|c| c + 1).collect();
        if !children.is_empty() {
            node["children"] = json!(children);
        }
        nodes.push(node);
    }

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
        "skins": [{"joints": (1..=nj).collect::<Vec<_>>(), "inverseBindMatrices": ibm_acc, "skeleton": 1}],
    });
    g.finish(doc)
}
