//! Reads a body model `.glb` into a [`BodyModel`], checking every size and index.

use super::accessor::Accessors;
use super::{EXTRAS_KEY, FORMAT_NAME, FORMAT_VERSION};
use crate::model::parts::Part;
use crate::model::prior::PosePrior;
use crate::model::skeleton::Skeleton;
use crate::model::skin_weights::SkinWeights;
use crate::model::{BodyModel, BodyModelData, ModelError};
use glam::DVec3;
use gltf::json::accessor::Type;
use gltf::json::mesh::{Mode, Semantic};
use gltf::json::validation::Checked;
use serde::Deserialize;

fn err(msg: impl Into<String>) -> ModelError {
    ModelError::Format(msg.into())
}

#[derive(Deserialize)]
struct PriorRef {
    mean: usize,
    precision: usize,
    #[serde(default)]
    description: String,
}

#[derive(Deserialize)]
struct Extras {
    format: String,
    format_version: u32,
    name: String,
    version: String,
    #[serde(default)]
    description: String,
    #[serde(default)]
    license: String,
    #[serde(default)]
    rest_pose: String,
    #[serde(default)]
    units: Option<String>,
    #[serde(default)]
    up: Option<String>,
    #[serde(default)]
    forward: Option<String>,
    mesh: usize,
    joint_names: Vec<String>,
    parents: Vec<i64>,
    joint_template: usize,
    joint_shape_dirs: usize,
    shape_components: usize,
    shape_std: Vec<f64>,
    #[serde(default)]
    shape_variance_explained: Vec<f64>,
    part_names: Vec<String>,
    part_labels_attribute: String,
    coupling_weights_attribute: String,
    #[serde(default)]
    pose_prior: Option<PriorRef>,
    #[serde(default)]
    pose_dirs: Option<usize>,
    #[serde(default)]
    build: Option<serde_json::Value>,
}

fn vec3s(v: &[f32]) -> Vec<DVec3> {
    v.chunks_exact(3)
        .map(|c| DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64))
        .collect()
}

/// Parses a bodyfuse body model `.glb` (format version 1). Any malformed, inconsistent or
/// foreign file is an error naming what is wrong.
pub fn read_model(bytes: &[u8]) -> Result<BodyModel, ModelError> {
    let gltf = gltf::Gltf::from_slice(bytes).map_err(|e| ModelError::Gltf(e.to_string()))?;
    let bin = gltf
        .blob
        .as_deref()
        .ok_or_else(|| err("the glb has no binary chunk"))?;
    let root = gltf.document.as_json();
    let raw = root
        .extras
        .as_ref()
        .ok_or_else(|| err("no bodyfuse extras (a plain glTF file?)"))?;
    let value: serde_json::Value =
        serde_json::from_str(raw.get()).map_err(|e| err(format!("extras: {e}")))?;
    let value = value
        .get(EXTRAS_KEY)
        .ok_or_else(|| err(format!("no extras.{EXTRAS_KEY} (a plain glTF file?)")))?;
    let x: Extras =
        serde_json::from_value(value.clone()).map_err(|e| err(format!("extras: {e}")))?;
    if x.format != FORMAT_NAME || x.format_version != FORMAT_VERSION {
        return Err(err(format!(
            "format {} version {} (this build reads {FORMAT_NAME} version {FORMAT_VERSION})",
            x.format, x.format_version
        )));
    }
    for (field, got, want) in [
        ("units", &x.units, "m"),
        ("up", &x.up, "+Y"),
        ("forward", &x.forward, "+Z"),
    ] {
        if got.as_deref().is_some_and(|g| g != want) {
            return Err(err(format!("{field} must be {want}")));
        }
    }
    let acc = Accessors { root, bin };

    let parents = x
        .parents
        .iter()
        .enumerate()
        .map(|(j, &p)| match p {
            -1 if j == 0 => Ok(None),
            p if p >= 0 => Ok(Some(p as usize)),
            p => Err(err(format!("joint {j} has parent {p}"))),
        })
        .collect::<Result<Vec<_>, _>>()?;
    let skeleton = Skeleton::new(x.joint_names.clone(), parents)?;
    let nj = skeleton.len();
    let k = x.shape_components;

    let mesh = root
        .meshes
        .get(x.mesh)
        .ok_or_else(|| err(format!("no mesh {}", x.mesh)))?;
    let prim = mesh
        .primitives
        .first()
        .ok_or_else(|| err("the body mesh has no primitive"))?;
    if !matches!(prim.mode, Checked::Valid(Mode::Triangles)) {
        return Err(err("the body primitive must be triangles"));
    }
    let attr = |sem: Semantic| prim.attributes.get(&Checked::Valid(sem)).map(|i| i.value());
    let pos = attr(Semantic::Positions).ok_or_else(|| err("the body mesh has no POSITION"))?;
    let template = vec3s(&acc.f32s(pos, "POSITION", Type::Vec3, None)?);
    let n = template.len();
    if n == 0 {
        return Err(err("the body mesh has no vertices"));
    }

    let indices = prim
        .indices
        .ok_or_else(|| err("the body mesh has no indices"))?;
    let idx = acc.uints(indices.value(), "indices", Type::Scalar, None)?;
    if idx.len() % 3 != 0 {
        return Err(err("index count is not a multiple of 3"));
    }
    let triangles: Vec<[u32; 3]> = idx.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();

    let targets = prim.targets.as_deref().unwrap_or(&[]);
    if targets.len() < k {
        return Err(err(format!(
            "{} morph targets for {k} shape components",
            targets.len()
        )));
    }
    let mut shape_dirs = vec![0f32; 3 * n * k];
    for (kk, target) in targets[..k].iter().enumerate() {
        let t = target
            .positions
            .ok_or_else(|| err(format!("morph target {kk} has no POSITION")))?;
        let d = acc.f32s(t.value(), "shape morph target", Type::Vec3, Some(n))?;
        for i in 0..n {
            for c in 0..3 {
                shape_dirs[(3 * i + c) * k + kk] = d[3 * i + c];
            }
        }
    }

    let mut rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
    for set in 0.. {
        let (Some(ji), Some(wi)) = (attr(Semantic::Joints(set)), attr(Semantic::Weights(set)))
        else {
            if set == 0 {
                return Err(err("the body mesh has no JOINTS_0 / WEIGHTS_0"));
            }
            break;
        };
        let joints = acc.uints(ji, "JOINTS", Type::Vec4, Some(n))?;
        let weights = acc.f32s(wi, "WEIGHTS", Type::Vec4, Some(n))?;
        for (e, (&j, &w)) in joints.iter().zip(&weights).enumerate() {
            if w != 0.0 {
                rows[e / 4].push((j as usize, w as f64));
            }
        }
    }
    let skin = SkinWeights::from_rows(rows, nj)?;

    let custom = |name: &str| -> Result<Vec<f32>, ModelError> {
        let key = name.strip_prefix('_').unwrap_or(name).to_string();
        let i = attr(Semantic::Extras(key)).ok_or_else(|| err(format!("no {name} attribute")))?;
        acc.f32s(i, name, Type::Scalar, Some(n))
    };
    let part_names = x
        .part_names
        .iter()
        .map(|s| Part::from_name(s).ok_or_else(|| err(format!("unknown part {s}"))))
        .collect::<Result<Vec<_>, _>>()?;
    let parts = custom(&x.part_labels_attribute)?
        .iter()
        .map(|&p| {
            part_names
                .get(p as usize)
                .copied()
                .filter(|_| p >= 0.0 && p.fract() == 0.0)
                .ok_or_else(|| err(format!("part label {p} out of range")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let coupling = custom(&x.coupling_weights_attribute)?
        .iter()
        .map(|&w| w as f64)
        .collect();

    let joint_template =
        vec3s(&acc.f32s(x.joint_template, "joint_template", Type::Vec3, Some(nj))?);
    let joint_shape_dirs = vec3s(&acc.f32s(
        x.joint_shape_dirs,
        "joint_shape_dirs",
        Type::Vec3,
        Some(nj * k),
    )?);

    let pose_dirs = match x.pose_dirs {
        None => None,
        Some(i) => {
            let p = 9 * (nj - 1);
            let d = acc.f32s(i, "pose_dirs", Type::Vec3, Some(n * p))?;
            let mut out = vec![0f32; 3 * n * p];
            for i in 0..n {
                for q in 0..p {
                    for c in 0..3 {
                        out[(3 * i + c) * p + q] = d[3 * (i * p + q) + c];
                    }
                }
            }
            Some(out)
        }
    };

    let pose_prior = match &x.pose_prior {
        None => PosePrior::anatomical(&skeleton, &joint_template),
        Some(r) => {
            let m = 3 * nj;
            let mean = acc.f32s(r.mean, "pose prior mean", Type::Scalar, Some(m))?;
            let prec = acc.f32s(
                r.precision,
                "pose prior precision",
                Type::Scalar,
                Some(m * m),
            )?;
            PosePrior::new(
                mean.iter().map(|&v| v as f64).collect(),
                prec.iter().map(|&v| v as f64).collect(),
                r.description.clone(),
            )?
        }
    };

    let description = if x.license.is_empty() {
        x.description
    } else {
        format!("{} ({})", x.description, x.license)
    };
    BodyModel::new(BodyModelData {
        name: x.name,
        version: x.version,
        description,
        rest_pose: x.rest_pose,
        template,
        triangles,
        shape_dirs,
        n_shape: k,
        shape_std: x.shape_std,
        shape_variance_explained: x.shape_variance_explained,
        pose_dirs,
        skeleton,
        joint_template,
        joint_shape_dirs,
        skin,
        parts,
        coupling,
        pose_prior,
        build_report: x.build.map(|b| b.to_string()),
    })
}
