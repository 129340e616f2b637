//! The registration error of section 6.2: zero for the ground truth against itself, analytic
//! values for offset surfaces, independent of frame order, clear errors for unusable results.

use bodyfuse::eval::metric::ErrorStats;
use bodyfuse::eval::poser::{GroundTruthPoser, KnownPoses, NoPoser};
use bodyfuse::eval::{registration, registration_error, EvalError, EvalReport, FrameReport};
use bodyfuse::geometry::shapes::icosphere;
use bodyfuse::geometry::TriMesh;
use bodyfuse::model::default_model::default_model;
use bodyfuse::model::normals::vertex_normals;
use bodyfuse::model::presets::preset_pose;
use bodyfuse::model::{PosedBody, Template};
use glam::DVec3;

/// A closed cube of half-size `h` (12 triangles) and a surface grid of points on it.
fn cube(h: f64) -> TriMesh {
    let v: Vec<DVec3> = (0..8)
        .map(|i| {
            DVec3::new(
                if i & 1 == 0 { -h } else { h },
                if i & 2 == 0 { -h } else { h },
                if i & 4 == 0 { -h } else { h },
            )
        })
        .collect();
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let tris = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    TriMesh::new(v, tris).unwrap()
}

fn cube_surface_points(h: f64, n: usize) -> Vec<DVec3> {
    let mut out = Vec::new();
    for i in 0..=n {
        for j in 0..=n {
            let (a, b) = (
                -h + 2.0 * h * i as f64 / n as f64,
                -h + 2.0 * h * j as f64 / n as f64,
            );
            for s in [-h, h] {
                out.extend([
                    DVec3::new(s, a, b),
                    DVec3::new(a, s, b),
                    DVec3::new(a, b, s),
                ]);
            }
        }
    }
    out
}

#[test]
fn ground_truth_against_itself_is_zero() {
    let model = default_model();
    let pose = preset_pose(model, "walk").unwrap();
    let posed = PosedBody::new(model, Template::Model, &[0.5, -0.3], &pose).vertices;
    let mesh = TriMesh::new(posed.clone(), model.data().triangles.clone()).unwrap();
    let (d, stats) = registration_error(&posed, &mesh, "self").unwrap();
    assert_eq!(d.len(), model.n_vertices());
    assert_eq!(stats.rms, 0.0);
    assert_eq!(stats.max, 0.0);
}

#[test]
fn a_cube_inside_a_larger_cube_is_off_by_the_difference() {
    // Every point of the small cube's surface is exactly 0.5 from the big cube's surface.
    let points = cube_surface_points(1.0, 8);
    let (d, stats) = registration_error(&points, &cube(1.5), "cube").unwrap();
    assert!(d.iter().all(|x| (x - 0.5).abs() < 1e-12));
    assert!((stats.rms - 0.5).abs() < 1e-12 && (stats.mean - 0.5).abs() < 1e-12);
}

#[test]
fn a_sphere_inside_a_larger_sphere_is_off_by_the_radius_difference() {
    // Vertices of the small sphere lie exactly on it; the large one is a fine tessellation
    // whose faces lie within R (1 - cos(edge angle)) of the true sphere.
    let small = icosphere(3, 1.0);
    let large = icosphere(5, 1.25);
    let (_, stats) = registration_error(small.positions(), &large, "sphere").unwrap();
    assert!((stats.rms - 0.25).abs() < 2e-3, "{}", stats.rms);
    assert!(stats.max <= 0.25 + 1e-9 && stats.median < 0.25 + 1e-9);
}

#[test]
fn offsets_are_positive_where_the_result_stands_outside_the_truth() {
    let (small, large) = (icosphere(3, 1.0), icosphere(5, 1.25));
    // The truth inside a larger result: every vertex is inside it, +0.25.
    let too_big = registration(small.positions(), &large, "large").unwrap();
    assert!(too_big.offsets.iter().all(|o| (o - 0.25).abs() < 2e-3));
    assert_eq!(too_big.offsets.len(), too_big.distances.len());
    // The truth around a smaller result: -0.25, the distances unsigned as before.
    let (small_fine, large_coarse) = (icosphere(5, 1.0), icosphere(3, 1.25));
    let too_small = registration(large_coarse.positions(), &small_fine, "small").unwrap();
    assert!(too_small.offsets.iter().all(|o| (o + 0.25).abs() < 2e-3));
    for (d, o) in too_small.distances.iter().zip(&too_small.offsets) {
        assert_eq!(*d, o.abs());
    }
}

#[test]
fn a_body_offset_along_its_normals_is_off_by_the_offset() {
    let model = default_model();
    let v = PosedBody::new(
        model,
        Template::Model,
        &[],
        &preset_pose(model, "a-pose").unwrap(),
    )
    .vertices;
    let n = vertex_normals(&v, &model.data().triangles);
    let offset: Vec<DVec3> = v.iter().zip(&n).map(|(p, n)| *p + *n * 0.005).collect();
    let result = TriMesh::new(offset, model.data().triangles.clone()).unwrap();
    let (_, stats) = registration_error(&v, &result, "offset").unwrap();
    // Concave creases make a few distances shorter than the offset, never longer.
    assert!(stats.max <= 0.005 + 1e-9, "{}", stats.max);
    assert!(stats.median > 0.0049 && stats.rms > 0.0045, "{stats:?}");
}

#[test]
fn the_average_does_not_depend_on_frame_order() {
    let frame = |name: &str, d: &[f64]| FrameReport {
        name: name.into(),
        error_mm: ErrorStats::new(d),
        joint_error_mm: Some(d[0]),
    };
    let frames = vec![
        frame("a", &[1.0, 2.0, 3.0]),
        frame("b", &[0.5, 0.5]),
        frame("c", &[4.0, 0.0, 1.0, 2.0]),
    ];
    let mut reversed = frames.clone();
    reversed.reverse();
    let (x, y) = (
        EvalReport::new(frames, None, "known"),
        EvalReport::new(reversed, None, "known"),
    );
    assert!((x.mean_rms_mm - y.mean_rms_mm).abs() < 1e-12);
    assert!((x.pooled_rms_mm - y.pooled_rms_mm).abs() < 1e-12);
    assert_eq!(x.mean_joint_error_mm, y.mean_joint_error_mm);
    // Pooled RMS is the RMS of all nine distances.
    let all = [1.0, 2.0, 3.0, 0.5, 0.5, 4.0, 0.0, 1.0, 2.0f64];
    let pooled = (all.iter().map(|d| d * d).sum::<f64>() / 9.0).sqrt();
    assert!((x.pooled_rms_mm - pooled).abs() < 1e-12);
    assert!(x.table().contains("average of 3 frames"));
}

#[test]
fn point_clouds_and_missing_poses_are_errors_not_panics() {
    let points = TriMesh::new(vec![DVec3::ZERO, DVec3::X], Vec::new()).unwrap();
    assert!(matches!(
        registration_error(&[DVec3::ZERO], &points, "cloud.ply"),
        Err(EvalError::NoSurface(name)) if name == "cloud.ply"
    ));
    let mesh = cube(1.0);
    let rest = vec![DVec3::ZERO; 3];
    let err = NoPoser
        .pose_ground_truth(&rest, &mesh, "f.000001")
        .unwrap_err();
    assert!(err.to_string().contains("f.000001"));
    let known = KnownPoses {
        frames: vec![("f.000001".into(), vec![DVec3::ONE; 3])],
    };
    assert_eq!(
        known.pose_ground_truth(&rest, &mesh, "f.000001").unwrap()[0],
        DVec3::ONE
    );
    assert!(known.pose_ground_truth(&rest, &mesh, "other").is_err());
    assert!(known
        .pose_ground_truth(&rest[..2], &mesh, "f.000001")
        .is_err());
}
