//! A user's own SMPL-layout model (SMPL, SMPL+H or SMPL-X body) from an smplx-style `.npz`:
//! `v_template (N,3)`, `f (F,3)`, `shapedirs (N,3,K)`, `J_regressor (J,N)`, `weights (N,J)`,
//! `kintree_table (2,J)` and optionally `posedirs (N,3,9(J-1))`. Joints come from
//! `J_regressor @ (v_template + shapedirs beta)`, i.e. linear in `beta` (stored as `J(beta)`).
//! Every shape, dtype and index is checked; nothing is allocated from an unchecked size.

use super::npy::{read_npy, NpyArray, NpyData};
use super::parts::{parts_from_dominant_joints, Part};
use super::prior::PosePrior;
use super::skeleton::Skeleton;
use super::skin_weights::SkinWeights;
use super::{BodyModel, BodyModelData, ModelError};
use glam::DVec3;
use std::io::{Cursor, Read};

/// Largest uncompressed array accepted (SMPL-X's largest is about 120 MB).
const MAX_ENTRY_BYTES: u64 = 1 << 30;
/// Skin weights below this are dropped (rows are renormalised).
const MIN_WEIGHT: f64 = 1e-5;

fn err(msg: impl Into<String>) -> ModelError {
    ModelError::Npz(msg.into())
}

fn entry(
    archive: &mut zip::ZipArchive<Cursor<&[u8]>>,
    key: &str,
) -> Result<Option<NpyArray>, ModelError> {
    let name = format!("{key}.npy");
    let mut file = match archive.by_name(&name) {
        Ok(f) => f,
        Err(zip::result::ZipError::FileNotFound) => return Ok(None),
        Err(e) => return Err(err(format!("{name}: {e}"))),
    };
    if file.size() > MAX_ENTRY_BYTES {
        return Err(err(format!("{name}: {} bytes is too large", file.size())));
    }
    let mut bytes = Vec::new();
    (&mut file)
        .take(MAX_ENTRY_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| err(format!("{name}: {e}")))?;
    if bytes.len() as u64 > MAX_ENTRY_BYTES {
        return Err(err(format!("{name}: too large")));
    }
    read_npy(&bytes)
        .map(Some)
        .map_err(|e| err(format!("{name}: {e}")))
}

fn required(
    archive: &mut zip::ZipArchive<Cursor<&[u8]>>,
    key: &str,
) -> Result<NpyArray, ModelError> {
    entry(archive, key)?.ok_or_else(|| err(format!("missing key '{key}'")))
}

fn floats(
    a: NpyArray,
    key: &str,
    shape: &[Option<usize>],
) -> Result<(Vec<usize>, Vec<f64>), ModelError> {
    check_shape(&a, key, shape)?;
    match a.data {
        NpyData::Float(v) if v.iter().all(|x| x.is_finite()) => Ok((a.shape, v)),
        NpyData::Float(_) => Err(err(format!("'{key}' has non-finite values"))),
        NpyData::Int(_) => Err(err(format!(
            "'{key}' must be floating point, got {}",
            a.descr
        ))),
    }
}

fn ints(
    a: NpyArray,
    key: &str,
    shape: &[Option<usize>],
) -> Result<(Vec<usize>, Vec<i128>), ModelError> {
    check_shape(&a, key, shape)?;
    match a.data {
        NpyData::Int(v) => Ok((a.shape, v)),
        NpyData::Float(_) => Err(err(format!("'{key}' must be integer, got {}", a.descr))),
    }
}

fn check_shape(a: &NpyArray, key: &str, shape: &[Option<usize>]) -> Result<(), ModelError> {
    let ok = a.shape.len() == shape.len()
        && a.shape
            .iter()
            .zip(shape)
            .all(|(&d, s)| s.is_none_or(|s| s == d));
    if ok {
        Ok(())
    } else {
        let want: Vec<String> = shape
            .iter()
            .map(|s| s.map_or("*".to_string(), |d| d.to_string()))
            .collect();
        Err(err(format!(
            "'{key}' has shape {:?}, expected ({})",
            a.shape,
            want.join(", ")
        )))
    }
}

/// Joint names by joint count: SMPL (24), SMPL+H (52), SMPL-X (55); `joint_i` otherwise.
fn joint_names(n: usize) -> Vec<String> {
    let mut names: Vec<String> = Skeleton::SMPL_NAMES
        .iter()
        .take(22.min(n))
        .map(|s| s.to_string())
        .collect();
    let hands = |names: &mut Vec<String>| {
        for side in ["left", "right"] {
            names.extend((1..=15).map(|i| format!("{side}_hand_{i}")));
        }
    };
    match n {
        24 => names.extend(["left_hand".to_string(), "right_hand".to_string()]),
        52 => hands(&mut names),
        55 => {
            names.extend(["jaw", "left_eye", "right_eye"].map(String::from));
            hands(&mut names);
        }
        _ => return (0..n).map(|j| format!("joint_{j}")).collect(),
    }
    names
}

/// Reads an smplx-style `.npz` model (see the module docs). The rest pose is SMPL's T-pose.
pub fn read_smpl_npz(bytes: &[u8]) -> Result<BodyModel, ModelError> {
    let mut archive = zip::ZipArchive::new(Cursor::new(bytes))
        .map_err(|e| err(format!("not a zip archive: {e}")))?;
    let (_, v) = floats(
        required(&mut archive, "v_template")?,
        "v_template",
        &[None, Some(3)],
    )?;
    let n = v.len() / 3;
    if n == 0 {
        return Err(err("'v_template' has no vertices"));
    }
    let (_, f) = ints(required(&mut archive, "f")?, "f", &[None, Some(3)])?;
    if let Some(bad) = f.iter().find(|&&i| i < 0 || i >= n as i128) {
        return Err(err(format!("'f' indexes vertex {bad} of {n}")));
    }
    let (sd_shape, sd) = floats(
        required(&mut archive, "shapedirs")?,
        "shapedirs",
        &[Some(n), Some(3), None],
    )?;
    let k = sd_shape[2];
    let (jr_shape, jr) = floats(
        required(&mut archive, "J_regressor")?,
        "J_regressor",
        &[None, Some(n)],
    )?;
    let nj = jr_shape[0];
    if nj == 0 || nj > super::skeleton::MAX_JOINTS {
        return Err(err(format!(
            "{nj} joints (1 to {} supported)",
            super::skeleton::MAX_JOINTS
        )));
    }
    let (_, w) = floats(
        required(&mut archive, "weights")?,
        "weights",
        &[Some(n), Some(nj)],
    )?;
    let (_, kt) = ints(
        required(&mut archive, "kintree_table")?,
        "kintree_table",
        &[Some(2), Some(nj)],
    )?;
    let pose_dirs = match entry(&mut archive, "posedirs")? {
        None => None,
        Some(a) => {
            let p = 9 * (nj - 1);
            let (_, pd) = floats(a, "posedirs", &[Some(n), Some(3), Some(p)])?;
            Some(pd.iter().map(|&x| x as f32).collect::<Vec<f32>>())
        }
    };

    let parents = (0..nj)
        .map(|j| {
            let p = kt[j];
            if j == 0 {
                // The root's parent is -1 (or 2^32 - 1 when stored unsigned).
                Ok(None)
            } else if p >= 0 && (p as usize) < j {
                Ok(Some(p as usize))
            } else {
                Err(err(format!("kintree_table: joint {j} has parent {p}")))
            }
        })
        .collect::<Result<Vec<_>, _>>()?;
    let skeleton = Skeleton::new(joint_names(nj), parents)?;

    let template: Vec<DVec3> = v
        .chunks_exact(3)
        .map(|c| DVec3::new(c[0], c[1], c[2]))
        .collect();
    // J(0) = R v_template; dJ_j/dbeta_k = sum_v R[j, v] shapedirs[v, :, k].
    let mut joint_template = vec![DVec3::ZERO; nj];
    let mut joint_shape_dirs = vec![DVec3::ZERO; nj * k];
    for j in 0..nj {
        for vi in 0..n {
            let r = jr[j * n + vi];
            if r == 0.0 {
                continue;
            }
            joint_template[j] += template[vi] * r;
            for c in 0..3 {
                let row = &sd[(vi * 3 + c) * k..(vi * 3 + c + 1) * k];
                for (kk, &s) in row.iter().enumerate() {
                    joint_shape_dirs[j * k + kk][c] += r * s;
                }
            }
        }
    }
    let rows = (0..n).map(|i| {
        w[i * nj..(i + 1) * nj]
            .iter()
            .enumerate()
            .filter(|(_, &x)| x >= MIN_WEIGHT)
            .map(|(j, &x)| (j, x))
            .collect::<Vec<_>>()
    });
    let skin = SkinWeights::from_rows(rows, nj).map_err(|e| err(format!("weights: {e}")))?;
    let parts = parts_from_dominant_joints(&skeleton, &skin.dominant_joints());
    let coupling = parts.iter().map(|p: &Part| p.default_coupling()).collect();
    let pose_prior = PosePrior::anatomical(&skeleton, &joint_template);
    let triangles = f
        .chunks_exact(3)
        .map(|t| [t[0] as u32, t[1] as u32, t[2] as u32])
        .collect();
    BodyModel::new(BodyModelData {
        name: "smpl-npz".into(),
        version: "user".into(),
        description: format!(
            "user-supplied SMPL-layout model ({n} vertices, {nj} joints, {k} shape components)"
        ),
        rest_pose: "T-pose".into(),
        template,
        triangles,
        shape_dirs: sd.iter().map(|&x| x as f32).collect(),
        n_shape: k,
        shape_std: vec![1.0; k],
        shape_variance_explained: Vec::new(),
        pose_dirs,
        skeleton,
        joint_template,
        joint_shape_dirs,
        skin,
        parts,
        coupling,
        pose_prior,
        build_report: None,
    })
}
