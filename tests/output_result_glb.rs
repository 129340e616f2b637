//! `result.glb`: a valid glTF file whose animation, skinned as glTF viewers skin it, reproduces
//! the model's posed free-form template frame by frame.

use bodyfuse::model::default_model::default_model;
use bodyfuse::model::synthetic::SplitMix;
use bodyfuse::model::{Pose, PosedBody, Template};
use bodyfuse::output::result_glb::{write_result_glb, AnimatedBody};
use glam::{DVec3, Mat4, Quat, Vec3};

fn random_pose(rng: &mut SplitMix, joints: usize) -> Pose {
    let mut pose = Pose::zero(joints);
    for r in &mut pose.rotations {
        *r = rng.vec3(0.4);
    }
    pose.translation = rng.vec3(0.3);
    pose
}

/// Skins the file's mesh at keyframe `k` the way glTF defines it: joint world matrices from the
/// node hierarchy with the animation's values, times the inverse bind matrices, blended by weight.
fn skin_keyframe(doc: &gltf::Document, blob: &[u8], k: usize) -> Vec<Vec3> {
    let nodes: Vec<gltf::Node> = doc.nodes().collect();
    let mut local: Vec<(Vec3, Quat)> = nodes
        .iter()
        .map(|n| {
            let (t, r, _) = n.transform().decomposed();
            (Vec3::from(t), Quat::from_array(r))
        })
        .collect();
    let animation = doc.animations().next().expect("an animation");
    for channel in animation.channels() {
        let reader = channel.reader(|_| Some(blob));
        let node = channel.target().node().index();
        match reader.read_outputs().unwrap() {
            gltf::animation::util::ReadOutputs::Rotations(r) => {
                local[node].1 = Quat::from_array(r.into_f32().nth(k).unwrap())
            }
            gltf::animation::util::ReadOutputs::Translations(t) => {
                local[node].0 = Vec3::from(t.into_iter().nth(k).unwrap())
            }
            _ => panic!("unexpected channel"),
        }
    }
    let mut world = vec![Mat4::IDENTITY; nodes.len()];
    fn visit(n: &gltf::Node, parent: Mat4, local: &[(Vec3, Quat)], world: &mut [Mat4]) {
        let (t, r) = local[n.index()];
        world[n.index()] = parent * Mat4::from_rotation_translation(r, t);
        for c in n.children() {
            visit(&c, world[n.index()], local, world);
        }
    }
    for root in doc.scenes().next().unwrap().nodes() {
        visit(&root, Mat4::IDENTITY, &local, &mut world);
    }
    let skin = doc.skins().next().unwrap();
    let ibm: Vec<Mat4> = skin
        .reader(|_| Some(blob))
        .read_inverse_bind_matrices()
        .unwrap()
        .map(|m| Mat4::from_cols_array_2d(&m))
        .collect();
    let joint_mats: Vec<Mat4> = skin
        .joints()
        .zip(&ibm)
        .map(|(j, b)| world[j.index()] * *b)
        .collect();
    let prim = doc.meshes().next().unwrap().primitives().next().unwrap();
    let reader = prim.reader(|_| Some(blob));
    let positions: Vec<Vec3> = reader.read_positions().unwrap().map(Vec3::from).collect();
    let mut skinned = vec![Vec3::ZERO; positions.len()];
    for set in 0.. {
        let (Some(js), Some(ws)) = (reader.read_joints(set), reader.read_weights(set)) else {
            break;
        };
        for ((i, j), w) in js.into_u16().enumerate().zip(ws.into_f32()) {
            for c in 0..4 {
                skinned[i] += w[c] * joint_mats[j[c] as usize].transform_point3(positions[i]);
            }
        }
    }
    skinned
}

#[test]
fn the_animation_reproduces_every_posed_frame() {
    let model = default_model();
    let mut rng = SplitMix(7);
    let beta: Vec<f64> = (0..model.n_shape())
        .map(|_| rng.uniform(-1.0, 1.0))
        .collect();
    let template: Vec<DVec3> =
        PosedBody::new(model, Template::Model, &beta, &Pose::zero(model.n_joints()))
            .vertices
            .iter()
            .map(|v| *v + rng.vec3(0.004))
            .collect();
    let poses: Vec<Pose> = (0..3)
        .map(|_| random_pose(&mut rng, model.n_joints()))
        .collect();
    let names: Vec<String> = (0..3).map(|k| format!("frame.{k:06}")).collect();
    let bytes = write_result_glb(&AnimatedBody {
        model,
        template: &template,
        beta: &beta,
        poses: &poses,
        times: &[0.0, 0.5, 1.0],
        frame_names: &names,
    })
    .unwrap();

    let glb = gltf::Glb::from_slice(&bytes).unwrap();
    let doc = gltf::Gltf::from_slice(&bytes)
        .expect("a valid glTF file")
        .document;
    let blob = glb.bin.expect("a binary chunk");
    assert_eq!(
        doc.animations().next().unwrap().channels().count(),
        model.n_joints() + 1
    );
    for (k, pose) in poses.iter().enumerate() {
        let expected = PosedBody::new(model, Template::FreeForm(&template), &beta, pose).vertices;
        let skinned = skin_keyframe(&doc, &blob, k);
        let worst = expected
            .iter()
            .zip(&skinned)
            .map(|(e, s)| (e.as_vec3() - *s).length())
            .fold(0.0_f32, f32::max);
        assert!(
            worst < 2e-4,
            "frame {k}: glTF skinning differs by {worst} m"
        );
    }
}

#[test]
fn bad_inputs_are_errors() {
    let model = default_model();
    let template = vec![DVec3::ZERO; 10];
    let poses = vec![Pose::zero(model.n_joints())];
    let names = vec!["a".to_string()];
    let body = AnimatedBody {
        model,
        template: &template,
        beta: &[],
        poses: &poses,
        times: &[0.0],
        frame_names: &names,
    };
    assert!(write_result_glb(&body).unwrap_err().contains("vertices"));
    let template = model.data().template.clone();
    let body = AnimatedBody {
        template: &template,
        times: &[0.0, 1.0],
        ..body
    };
    assert!(write_result_glb(&body).is_err());
}
