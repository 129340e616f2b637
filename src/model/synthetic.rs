//! A small random body model (a few joints and vertices, with pose correctives) for tests and
//! examples: every code path of the real models, at a size finite differences can afford.

use super::parts::Part;
use super::prior::PosePrior;
use super::skeleton::Skeleton;
use super::skin_weights::SkinWeights;
use super::{BodyModel, BodyModelData};
use glam::DVec3;

pub use crate::random::SplitMix;

/// A random model: `joints` joints in a branching tree, `vertices` vertices, `k` shape components,
/// with pose correctives when `correctives` is set.
pub fn synthetic_model(
    seed: u64,
    joints: usize,
    vertices: usize,
    k: usize,
    correctives: bool,
) -> BodyModel {
    let mut rng = SplitMix(seed);
    let parents: Vec<Option<usize>> = (0..joints)
        .map(|j| if j == 0 { None } else { Some((j - 1) / 2) })
        .collect();
    let names = (0..joints).map(|j| format!("joint_{j}")).collect();
    let skeleton = Skeleton::new(names, parents.clone()).expect("valid tree");
    let mut joint_template = Vec::with_capacity(joints);
    for p in &parents {
        let base = p.map(|p| joint_template[p]).unwrap_or(DVec3::ZERO);
        joint_template.push(base + rng.vec3(0.3));
    }
    let template: Vec<DVec3> = (0..vertices)
        .map(|i| joint_template[i % joints] + rng.vec3(0.1))
        .collect();
    let rows: Vec<Vec<(usize, f64)>> = (0..vertices)
        .map(|i| {
            let j = i % joints;
            let mut row = vec![(j, rng.uniform(0.5, 1.0))];
            if let Some(p) = parents[j] {
                row.push((p, rng.uniform(0.0, 0.5)));
            }
            if i % 3 == 0 {
                row.push((rng.next_u64() as usize % joints, rng.uniform(0.0, 0.3)));
            }
            row
        })
        .collect();
    let skin = SkinWeights::from_rows(rows, joints).expect("valid weights");
    let shape_dirs = (0..3 * vertices * k)
        .map(|_| rng.uniform(-0.02, 0.02) as f32)
        .collect();
    let joint_shape_dirs = (0..joints * k).map(|_| rng.vec3(0.02)).collect();
    let pose_dirs = correctives.then(|| {
        (0..3 * vertices * 9 * (joints - 1))
            .map(|_| rng.uniform(-0.01, 0.01) as f32)
            .collect()
    });
    let triangles = (0..vertices.saturating_sub(2) as u32)
        .map(|i| [i, i + 1, i + 2])
        .collect();
    let pose_prior = PosePrior::anatomical(&skeleton, &joint_template);
    BodyModel::new(BodyModelData {
        name: "synthetic".into(),
        version: "0".into(),
        description: "random test model".into(),
        rest_pose: "random".into(),
        template,
        triangles,
        shape_dirs,
        n_shape: k,
        shape_std: vec![1.0; k],
        shape_variance_explained: Vec::new(),
        pose_dirs,
        skeleton,
        joint_template,
        joint_shape_dirs,
        skin,
        parts: vec![Part::Body; vertices],
        coupling: vec![1.0; vertices],
        pose_prior,
        build_report: None,
    })
    .expect("valid synthetic model")
}
