//! The embedded default model: figures, checksum, symmetry, parts, presets, prior, round trips.

use bodyfuse::model::default_model::{default_model, DEFAULT_MODEL_GLB, DEFAULT_MODEL_SHA256};
use bodyfuse::model::glb::{read_model, write_model, Instance};
use bodyfuse::model::presets::preset_pose;
use bodyfuse::model::shape::{joints, shaped_vertices};
use bodyfuse::model::synthetic::SplitMix;
use bodyfuse::model::unpose::unpose_vertices;
use bodyfuse::model::{load_model, ModelError, Part, Pose, PosedBody, Template};
use bodyfuse::output::body_export::{export_instance, BodyFormat};
use glam::DVec3;
use sha2::{Digest, Sha256};

#[test]
fn figures_and_checksum() {
    let m = default_model();
    assert_eq!(m.n_vertices(), 13380);
    assert_eq!(m.data().triangles.len(), 26756);
    assert_eq!(m.n_joints(), 24);
    assert!(m.n_shape() >= 16);
    assert!(!m.has_pose_correctives());
    let digest: String = Sha256::digest(DEFAULT_MODEL_GLB)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    assert_eq!(digest, DEFAULT_MODEL_SHA256);
    let explained = &m.data().shape_variance_explained;
    assert!(explained[9] > 0.99 && explained[15] > 0.999);
    let names = m.skeleton().names();
    assert_eq!(names[0], "pelvis");
    assert_eq!(names[23], "right_hand");
}

#[test]
fn gltf_crate_validates_the_asset() {
    let g = gltf::Gltf::from_slice(DEFAULT_MODEL_GLB).expect("valid glTF");
    assert_eq!(g.skins().next().unwrap().joints().count(), 24);
}

#[test]
fn rest_skeleton_and_height_are_plausible_and_symmetric() {
    let m = default_model();
    let j = &m.data().joint_template;
    // MakeHuman's mean body is symmetric to well under a millimetre.
    for a in 0..24 {
        let b = m.skeleton().mirror(a);
        let mirrored = DVec3::new(-j[b].x, j[b].y, j[b].z);
        assert!((j[a] - mirrored).length() < 1e-3, "joint {a} not mirrored");
    }
    let ys: Vec<f64> = m.data().template.iter().map(|v| v.y).collect();
    let height =
        ys.iter().cloned().fold(f64::MIN, f64::max) - ys.iter().cloned().fold(f64::MAX, f64::min);
    assert!((1.5..1.9).contains(&height), "height {height}");
    // A-pose: the upper arm hangs about 47 degrees below horizontal.
    let upper = j[18] - j[16];
    let below = (-upper.y).atan2(upper.x.hypot(upper.z)).to_degrees();
    assert!((35.0..55.0).contains(&below), "{below}");
}

#[test]
fn part_labels_sit_where_they_belong() {
    let m = default_model();
    let d = m.data();
    for (v, p) in d.template.iter().zip(&d.parts) {
        match p {
            Part::LeftHand => assert!(v.x > 0.35),
            Part::RightHand => assert!(v.x < -0.35),
            Part::LeftFoot => assert!(v.x > 0.0 && v.y < -0.6),
            Part::RightFoot => assert!(v.x < 0.0 && v.y < -0.6),
            p if p.is_head() => assert!(v.y > 0.5),
            _ => {}
        }
    }
    for p in [Part::MouthCavity, Part::LeftEyeCavity, Part::RightEyeCavity] {
        assert!(d.parts.contains(&p));
    }
    let hand = d.parts.iter().position(|p| p.is_hand()).unwrap();
    let torso = d.parts.iter().position(|&p| p == Part::Body).unwrap();
    assert!(d.coupling[hand] > d.coupling[torso]);
}

#[test]
fn rest_pose_reproduces_the_template_and_shape_moves_joints() {
    let m = default_model();
    let beta = [1.5, -1.0, 0.5];
    let posed = PosedBody::new(m, Template::Model, &beta, &Pose::zero(24));
    let shaped = shaped_vertices(m, &beta);
    for (a, b) in posed.vertices.iter().zip(&shaped) {
        assert!((*a - *b).length() < 1e-12);
    }
    let j0 = joints(m, &[]);
    let j1 = joints(m, &beta);
    assert!(j0.iter().zip(&j1).any(|(a, b)| (*a - *b).length() > 1e-3));
}

#[test]
fn unposing_inverts_posing() {
    let m = default_model();
    let mut rng = SplitMix(3);
    let pose = Pose {
        rotations: (0..24).map(|_| rng.vec3(0.5)).collect(),
        translation: rng.vec3(1.0),
    };
    let beta = [0.5, 1.0];
    let posed = PosedBody::new(m, Template::Model, &beta, &pose);
    let back = unpose_vertices(m, &posed, &posed.vertices);
    let rest = shaped_vertices(m, &beta);
    let worst = back
        .iter()
        .zip(&rest)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "{worst}");
}

#[test]
fn presets_do_what_they_say() {
    let m = default_model();
    let (sh, wr) = (16, 20);
    let t = PosedBody::new(m, Template::Model, &[], &preset_pose(m, "t-pose").unwrap());
    let arm = t.joints()[wr] - t.joints()[sh];
    assert!(
        arm.y.abs() < 1e-6 && arm.z.abs() < 1e-6 && arm.x > 0.4,
        "{arm}"
    );
    let a = PosedBody::new(m, Template::Model, &[], &preset_pose(m, "a-pose").unwrap());
    let arm = a.joints()[wr] - a.joints()[sh];
    assert!(((-arm.y).atan2(arm.x).to_degrees() - 45.0).abs() < 1e-6);
    let w = PosedBody::new(m, Template::Model, &[], &preset_pose(m, "walk").unwrap());
    // Left foot forward (+Z), right foot back.
    assert!(w.joints()[7].z > 0.1 && w.joints()[8].z < -0.05);
    assert!(preset_pose(m, "nope").is_none());
}

#[test]
fn prior_is_symmetric_and_prefers_a_bent_knee() {
    let m = default_model();
    let prior = &m.data().pose_prior;
    let mut rng = SplitMix(17);
    let sk = m.skeleton();
    for _ in 0..5 {
        let theta: Vec<f64> = (0..72).map(|_| rng.uniform(-0.7, 0.7)).collect();
        let mut mirrored = vec![0.0; 72];
        for j in 0..24 {
            let k = sk.mirror(j);
            mirrored[3 * k] = theta[3 * j];
            mirrored[3 * k + 1] = -theta[3 * j + 1];
            mirrored[3 * k + 2] = -theta[3 * j + 2];
        }
        // Equal up to the rest skeleton's sub-millimetre asymmetry.
        let (a, b) = (prior.energy(&theta), prior.energy(&mirrored));
        assert!((a - b).abs() < 1e-3 * a.max(1.0), "{a} vs {b}");
    }
    // Root orientation is free; the mean bends the knees so that the ankles move back.
    assert_eq!(
        prior.energy(&{
            let mut t = prior.mean().to_vec();
            t[0] = 2.0;
            t
        }),
        0.0
    );
    let pose = Pose::from_flat(prior.mean(), DVec3::ZERO);
    let posed = PosedBody::new(m, Template::Model, &[], &pose);
    assert!(posed.joints()[7].z < m.data().joint_template[7].z - 0.05);
    // Gauss-Newton residuals and gradient agree with the energy.
    let theta: Vec<f64> = (0..72).map(|_| rng.uniform(-0.5, 0.5)).collect();
    let mut g = vec![0.0; 72];
    prior.gradient(&theta, &mut g);
    let h = 1e-6;
    for c in [5, 13, 40] {
        let mut p = theta.clone();
        p[c] += h;
        let up = prior.energy(&p);
        p[c] -= 2.0 * h;
        let fd = (up - prior.energy(&p)) / (2.0 * h);
        assert!((fd - g[c]).abs() < 1e-4 * (1.0 + fd.abs()));
    }
}

#[test]
fn model_file_round_trips_and_instances_validate() {
    let m = default_model();
    let pose = preset_pose(m, "walk").unwrap();
    let bytes = write_model(
        m,
        Some(&Instance {
            beta: vec![1.0, -0.5],
            pose: pose.clone(),
        }),
    );
    let g = gltf::Gltf::from_slice(&bytes).expect("a valid glTF file");
    assert_eq!(g.meshes().next().unwrap().weights().unwrap()[0], 1.0);
    let back = read_model(&bytes).unwrap();
    let (a, b) = (m.data(), back.data());
    assert_eq!(a.template, b.template);
    assert_eq!(a.triangles, b.triangles);
    assert_eq!(a.shape_dirs, b.shape_dirs);
    assert_eq!(a.parts, b.parts);
    assert_eq!(a.skeleton, b.skeleton);
    assert_eq!(a.joint_template, b.joint_template);
    assert_eq!(a.skin.influences(), b.skin.influences());
    for (x, y) in a
        .pose_prior
        .precision()
        .iter()
        .zip(b.pose_prior.precision())
    {
        assert!((x - y).abs() < 1e-4 * x.abs().max(1.0));
    }
    for format in [BodyFormat::Ply, BodyFormat::Obj, BodyFormat::Glb] {
        assert!(!export_instance(m, &[0.5], &pose, format)
            .unwrap()
            .is_empty());
    }
}

#[test]
fn malformed_model_files_are_errors() {
    assert!(matches!(load_model(b"hello"), Err(ModelError::Format(_))));
    assert!(matches!(
        read_model(b"glTF\x02\0\0\0"),
        Err(ModelError::Gltf(_))
    ));
    let mut bytes = DEFAULT_MODEL_GLB.to_vec();
    bytes.truncate(bytes.len() / 2);
    assert!(read_model(&bytes).is_err());
    // A valid glTF file that is not a body model.
    let plain = br#"{"asset":{"version":"2.0"}}"#;
    let mut glb = b"glTF\x02\0\0\0".to_vec();
    let mut json = plain.to_vec();
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    glb.extend_from_slice(&((12 + 8 + json.len()) as u32).to_le_bytes());
    glb.extend_from_slice(&(json.len() as u32).to_le_bytes());
    glb.extend_from_slice(b"JSON");
    glb.extend_from_slice(&json);
    let e = read_model(&glb).unwrap_err().to_string();
    assert!(e.contains("binary chunk") || e.contains("extras"), "{e}");
    // Corrupt the extras: an accessor index out of range.
    let text = String::from_utf8_lossy(DEFAULT_MODEL_GLB);
    assert!(text.contains("\"joint_template\":"));
    let corrupted = replace_json(
        DEFAULT_MODEL_GLB,
        "\"shape_components\":16",
        "\"shape_components\":99",
    );
    assert!(read_model(&corrupted)
        .unwrap_err()
        .to_string()
        .contains("morph targets"));
}

/// Replaces text inside a glb's JSON chunk keeping its length (pads with spaces).
fn replace_json(glb: &[u8], from: &str, to: &str) -> Vec<u8> {
    assert_eq!(from.len(), to.len());
    let mut out = glb.to_vec();
    let pos = out
        .windows(from.len())
        .position(|w| w == from.as_bytes())
        .expect("present");
    out[pos..pos + to.len()].copy_from_slice(to.as_bytes());
    out
}
