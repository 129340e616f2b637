//! A user's SMPL-layout `.npz`: a synthetic file in SMPL's layout (random values, never real SMPL
//! data) loads, poses like SMPL's own formulas (pose correctives included), and bad files are
//! clear errors.

use bodyfuse::model::synthetic::SplitMix;
use bodyfuse::model::{load_model, BodyJacobian, ModelError, Pose, PosedBody, Skeleton, Template};
use glam::{DMat3, DQuat, DVec3};
use std::io::Write;

const N: usize = 40;
const J: usize = 24;
const K: usize = 5;

fn npy(descr: &str, shape: &[usize], payload: Vec<u8>) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let shape = if shape.len() == 1 {
        format!("({},)", dims[0])
    } else {
        format!("({})", dims.join(", "))
    };
    let mut h = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    while (10 + h.len() + 1) % 64 != 0 {
        h.push(' ');
    }
    h.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(h.len() as u16).to_le_bytes());
    out.extend_from_slice(h.as_bytes());
    out.extend(payload);
    out
}

fn f8(values: &[f64], shape: &[usize]) -> Vec<u8> {
    npy(
        "<f8",
        shape,
        values.iter().flat_map(|v| v.to_le_bytes()).collect(),
    )
}

struct Smpl {
    v: Vec<f64>,
    f: Vec<u32>,
    shapedirs: Vec<f64>,
    posedirs: Vec<f64>,
    jreg: Vec<f64>,
    weights: Vec<f64>,
    kintree: Vec<u32>,
}

fn synthetic_smpl() -> Smpl {
    let mut rng = SplitMix(42);
    let v: Vec<f64> = (0..3 * N).map(|_| rng.uniform(-0.8, 0.8)).collect();
    let f: Vec<u32> = (0..N as u32 - 2).flat_map(|i| [i, i + 1, i + 2]).collect();
    let shapedirs = (0..3 * N * K).map(|_| rng.uniform(-0.03, 0.03)).collect();
    let posedirs = (0..3 * N * 9 * (J - 1))
        .map(|_| rng.uniform(-0.01, 0.01))
        .collect();
    let mut jreg = vec![0.0; J * N];
    for j in 0..J {
        for _ in 0..3 {
            jreg[j * N + rng.next_u64() as usize % N] += 1.0 / 3.0;
        }
    }
    let mut weights = vec![0.0; N * J];
    for i in 0..N {
        let a = i % J;
        let b = Skeleton::SMPL_PARENTS[a].max(0) as usize;
        let w = rng.uniform(0.5, 1.0);
        weights[i * J + a] += w;
        weights[i * J + b] += 1.0 - w;
    }
    let mut kintree: Vec<u32> = Skeleton::SMPL_PARENTS.iter().map(|&p| p as u32).collect(); // root: 2^32 - 1
    kintree.extend(0..J as u32);
    Smpl {
        v,
        f,
        shapedirs,
        posedirs,
        jreg,
        weights,
        kintree,
    }
}

fn npz(entries: &[(&str, Vec<u8>)], deflate: bool) -> Vec<u8> {
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let method = if deflate {
        zip::CompressionMethod::Deflated
    } else {
        zip::CompressionMethod::Stored
    };
    let options = zip::write::SimpleFileOptions::default().compression_method(method);
    for (name, bytes) in entries {
        zip.start_file(format!("{name}.npy"), options).unwrap();
        zip.write_all(bytes).unwrap();
    }
    zip.finish().unwrap().into_inner()
}

fn entries(s: &Smpl) -> Vec<(&'static str, Vec<u8>)> {
    vec![
        ("v_template", f8(&s.v, &[N, 3])),
        (
            "f",
            npy(
                "<u4",
                &[N - 2, 3],
                s.f.iter().flat_map(|v| v.to_le_bytes()).collect(),
            ),
        ),
        ("shapedirs", f8(&s.shapedirs, &[N, 3, K])),
        ("posedirs", f8(&s.posedirs, &[N, 3, 9 * (J - 1)])),
        ("J_regressor", f8(&s.jreg, &[J, N])),
        ("weights", f8(&s.weights, &[N, J])),
        (
            "kintree_table",
            npy(
                "<u4",
                &[2, J],
                s.kintree.iter().flat_map(|v| v.to_le_bytes()).collect(),
            ),
        ),
    ]
}

/// SMPL's forward model written out directly (independent of the library's code path).
fn reference(s: &Smpl, beta: &[f64], pose: &Pose) -> Vec<DVec3> {
    let vs: Vec<DVec3> = (0..N)
        .map(|i| {
            let mut p = DVec3::from_slice(&s.v[3 * i..]);
            for c in 0..3 {
                p[c] += (0..K)
                    .map(|k| s.shapedirs[(3 * i + c) * K + k] * beta[k])
                    .sum::<f64>();
            }
            p
        })
        .collect();
    let joints: Vec<DVec3> = (0..J)
        .map(|j| (0..N).map(|i| vs[i] * s.jreg[j * N + i]).sum())
        .collect();
    let rot: Vec<DMat3> = pose
        .rotations
        .iter()
        .map(|&w| DMat3::from_quat(DQuat::from_scaled_axis(w)))
        .collect();
    let mut feat = Vec::new();
    for r in &rot[1..] {
        let m = *r - DMat3::IDENTITY;
        for row in 0..3 {
            for col in 0..3 {
                feat.push(m.col(col)[row]);
            }
        }
    }
    let mut g = vec![DMat3::IDENTITY; J];
    let mut p = vec![DVec3::ZERO; J];
    for j in 0..J {
        let parent = Skeleton::SMPL_PARENTS[j];
        if parent < 0 {
            g[j] = rot[j];
            p[j] = joints[j] + pose.translation;
        } else {
            let q = parent as usize;
            g[j] = g[q] * rot[j];
            p[j] = p[q] + g[q] * (joints[j] - joints[q]);
        }
    }
    let pn = 9 * (J - 1);
    (0..N)
        .map(|i| {
            let mut v = vs[i];
            for c in 0..3 {
                v[c] += (0..pn)
                    .map(|q| s.posedirs[(3 * i + c) * pn + q] * feat[q])
                    .sum::<f64>();
            }
            (0..J)
                .map(|j| (g[j] * (v - joints[j]) + p[j]) * s.weights[i * J + j])
                .sum()
        })
        .collect()
}

#[test]
fn synthetic_smpl_file_poses_like_smpl_with_correctives() {
    let s = synthetic_smpl();
    for deflate in [false, true] {
        let model = load_model(&npz(&entries(&s), deflate)).expect("loads");
        assert_eq!(
            (model.n_vertices(), model.n_joints(), model.n_shape()),
            (N, J, K)
        );
        assert!(model.has_pose_correctives());
        assert_eq!(model.data().rest_pose, "T-pose");
        assert_eq!(model.skeleton().names()[15], "head");
        let mut rng = SplitMix(9);
        let beta: Vec<f64> = (0..K).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let pose = Pose {
            rotations: (0..J).map(|_| rng.vec3(0.8)).collect(),
            translation: rng.vec3(0.3),
        };
        let posed = PosedBody::new(&model, Template::Model, &beta, &pose);
        let expected = reference(&s, &beta, &pose);
        for (a, b) in posed.vertices.iter().zip(&expected) {
            assert!((*a - *b).length() < 1e-6, "{a} vs {b}");
        }
        // Pose correctives make every joint's columns non-zero.
        let jac = BodyJacobian::new(&model, &posed);
        let mut out = vec![DVec3::ZERO; jac.layout().len()];
        assert_eq!(jac.write_vertex(0, &mut out), (1u64 << J) - 1);
    }
}

fn error_of(entries: Vec<(&str, Vec<u8>)>) -> String {
    match load_model(&npz(&entries, false)) {
        Err(ModelError::Npz(e)) => e,
        other => panic!("expected an npz error, got {:?}", other.map(|_| ())),
    }
}

#[test]
fn bad_files_are_clear_errors() {
    let s = synthetic_smpl();
    let without = |key: &str| {
        entries(&s)
            .into_iter()
            .filter(|(k, _)| *k != key)
            .collect::<Vec<_>>()
    };
    let with = |key: &'static str, bytes: Vec<u8>| {
        let mut e = without(key);
        e.push((key, bytes));
        e
    };
    assert!(error_of(without("J_regressor")).contains("missing key 'J_regressor'"));
    assert!(error_of(with("v_template", f8(&s.v, &[N * 3]))).contains("'v_template' has shape"));
    assert!(error_of(with(
        "shapedirs",
        f8(&s.shapedirs[..3 * N * K - 3 * N], &[N - 1, 3, K])
    ))
    .contains("shapedirs"));
    assert!(
        error_of(with("weights", npy("<i8", &[N, J], vec![0; 8 * N * J])))
            .contains("must be floating point")
    );
    assert!(error_of(with("v_template", npy(">f8", &[N, 3], vec![0; 24 * N]))).contains("dtype"));
    let truncated = f8(&s.v, &[N, 3])[..100].to_vec();
    let e = error_of(with("v_template", truncated));
    assert!(e.contains("bytes") || e.contains("truncated"), "{e}");
    let bad_f: Vec<u8> = (0..3 * (N - 2))
        .flat_map(|i| (i as u32 * 100).to_le_bytes())
        .collect();
    assert!(error_of(with("f", npy("<u4", &[N - 2, 3], bad_f))).contains("indexes vertex"));
    let mut kt = s.kintree.clone();
    kt[5] = 9;
    let kt = npy(
        "<u4",
        &[2, J],
        kt.iter().flat_map(|v| v.to_le_bytes()).collect(),
    );
    assert!(error_of(with("kintree_table", kt)).contains("parent"));
    match load_model(b"PK\x03\x04 not really a zip") {
        Err(ModelError::Npz(e)) => assert!(e.contains("not a zip")),
        _ => panic!("expected an npz error"),
    }
}
