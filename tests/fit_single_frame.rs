//! Single-frame fits (section 4.1) from the automatic initialisation: minimal-clothing scans
//! sampled on posed synthetic subjects (with personal detail off the shape space), clothed scans
//! from `synth`, determinism and clear failures.

use bodyfuse::fit::synthetic_scan::sample_surface;
use bodyfuse::fit::*;
use bodyfuse::geometry::{SurfaceIndex, TriMesh};
use bodyfuse::model::default_model::default_model;
use bodyfuse::model::{BodyModel, PosedBody};
use bodyfuse::synth::{fit_labels, Generator, SynthConfig, SynthFrame};
use glam::{DMat3, DVec3};
use std::ops::ControlFlow;

fn frame(model: &BodyModel, outfit: &str, motion: &str, k: usize, points: usize) -> SynthFrame {
    let config = SynthConfig::scanned(outfit, motion, 8, points);
    Generator::new(model, config).unwrap().frame(k)
}

fn vertex_rms_mm(a: &[DVec3], b: &[DVec3]) -> f64 {
    (a.iter()
        .zip(b)
        .map(|(x, y)| (*x - *y).length_squared())
        .sum::<f64>()
        / a.len() as f64)
        .sqrt()
        * 1e3
}

/// The paper's registration error (section 6.2): ground-truth vertices to the result surface.
fn surface_rms_mm(model: &BodyModel, result: &[DVec3], gt: &[DVec3]) -> f64 {
    let index =
        SurfaceIndex::new(TriMesh::new(result.to_vec(), model.data().triangles.clone()).unwrap())
            .unwrap();
    let d2: f64 = gt
        .iter()
        .map(|p| index.closest_point(*p).unwrap().distance_squared)
        .sum();
    (d2 / gt.len() as f64).sqrt() * 1e3
}

fn posed(model: &BodyModel, s: &FitState) -> Vec<DVec3> {
    PosedBody::new(model, s.template_ref(), &s.beta, &s.pose).vertices
}

#[test]
fn minimal_clothing_from_automatic_initialisation_under_2mm() {
    let model = default_model();
    for (motion, k, yaw_deg) in [("hips", 3, 0.0), ("shoulders_mill", 2, 130.0)] {
        let truth = frame(model, "minimal", motion, k, 1000);
        let rot = DMat3::from_rotation_y(f64::to_radians(yaw_deg));
        let gt: Vec<DVec3> = truth.body.iter().map(|&p| rot * p).collect();
        let points = sample_surface(&gt, &model.data().triangles, 8000, 0.001, 11);
        let scan = FitScan::all_skin(&points).unwrap();
        let fit = fit_single_frame(
            model,
            &scan,
            &SingleFrameOptions::default(),
            &mut NoProgress,
        )
        .unwrap();
        let full = vertex_rms_mm(&fit.posed, &gt);
        let model_only = vertex_rms_mm(&posed(model, &fit.model_only), &gt);
        eprintln!("{motion}: posed vertex RMS {full:.2} mm (model-only {model_only:.2} mm)");
        assert!(full < 2.0, "{motion}: {full:.2} mm");
        assert!(
            full < model_only,
            "{motion}: free-form {full:.2} vs model-only {model_only:.2}"
        );
        // Bare feet: the scan hugs them, so they may reach its lowest points.
        assert_eq!(
            fit.footwear,
            Footwear::Barefoot,
            "{motion}: {:?}",
            fit.feet_gap
        );
        let init = fit.init.unwrap();
        let yaw_error = (init.yaw.to_degrees() - yaw_deg).rem_euclid(360.0);
        assert!(
            yaw_error.min(360.0 - yaw_error) <= 45.0,
            "{motion}: yaw {:.0}",
            init.yaw.to_degrees()
        );
    }
}

#[test]
fn clothed_body_stays_inside_the_cloth_and_beats_a_naive_fit() {
    let model = default_model();
    for (outfit, motion, k) in [("soccer", "hips", 3), ("shortlong", "tilt_twist_left", 4)] {
        let truth = frame(model, outfit, motion, k, 20_000);
        let labels = fit_labels(&truth.scan.labels);
        let scan = FitScan::new(&truth.scan.positions, Some(&labels)).unwrap();
        let fit = fit_single_frame(
            model,
            &scan,
            &SingleFrameOptions::default(),
            &mut NoProgress,
        )
        .unwrap();
        // Labelled skin and cloth: both coarse fits ran, and the lower end under the labelled
        // objective won.
        let coarse = fit
            .init
            .as_ref()
            .unwrap()
            .coarse_energies
            .expect("two coarse fits");
        assert!(
            coarse.labelled.is_finite() && coarse.all_skin.is_finite(),
            "{coarse:?}"
        );
        // The scan's floor is found and only its points (and the lowest centimetre of the
        // feet) dropped.
        let floor = fit.floor.expect("the synthetic floor is found");
        let floor_points = truth.scan.labels.iter().filter(|&&l| l == 2).count();
        assert!(
            floor.points >= floor_points * 9 / 10 && floor.points < floor_points + 400,
            "{outfit}: {} dropped, {floor_points} on the floor",
            floor.points
        );
        // Both outfits wear shoes, whose uppers stand off the feet: the feet keep a sole's
        // height above the scan's lowest points.
        let gap = fit.feet_gap.expect("the feet are seen");
        assert_eq!(fit.footwear, Footwear::Shoes, "{outfit}: {gap}");
        let lowest_scan = (truth.scan.positions.iter().zip(&truth.scan.labels))
            .filter(|(_, &l)| l != 2)
            .map(|(p, _)| p.y)
            .fold(f64::INFINITY, f64::min);
        let lowest_body = fit.posed.iter().map(|v| v.y).fold(f64::INFINITY, f64::min);
        assert!(
            lowest_body > lowest_scan + 0.5 * footwear::SHOE_SOLE,
            "{outfit}: body {:.1} mm above the scan's lowest points",
            (lowest_body - lowest_scan) * 1e3
        );
        let full = surface_rms_mm(model, &fit.posed, &truth.body);
        let model_only = surface_rms_mm(model, &posed(model, &fit.model_only), &truth.body);
        // Naive baseline: the model fitted to every point as if it were skin.
        let naive_scan = FitScan::all_skin(&truth.scan.positions).unwrap();
        let mut ws = Workspace::new();
        let (naive, _) = initialise(
            model,
            &naive_scan,
            &InitOptions::default(),
            &mut ws,
            &mut NoProgress,
        )
        .unwrap();
        let naive = surface_rms_mm(model, &posed(model, &naive), &truth.body);
        eprintln!(
            "{outfit}/{motion}: surface RMS {full:.2} mm (model-only {model_only:.2}, all-skin model {naive:.2}); cloth inside {:.2} %, E_outside {:.2e} of {:.2e}",
            100.0 * fit.inside_fraction, fit.energies.outside, fit.energies.total()
        );
        assert!(
            fit.inside_fraction < 0.08,
            "{outfit}: {:.3} of the cloth inside",
            fit.inside_fraction
        );
        assert!(fit.energies.outside < 0.05 * fit.energies.total());
        assert!(
            full < 0.8 * naive,
            "{outfit}: {full:.2} mm vs all-skin {naive:.2} mm"
        );
    }
}

#[test]
fn fits_are_deterministic() {
    let model = default_model();
    let truth = frame(model, "minimal", "atu_squat", 5, 1000);
    let points = sample_surface(&truth.body, &model.data().triangles, 3000, 0.001, 5);
    let scan = FitScan::all_skin(&points).unwrap();
    let mut options = SingleFrameOptions::default();
    options.free_form_solver.max_iterations = 3;
    let a = fit_single_frame(model, &scan, &options, &mut NoProgress).unwrap();
    let b = fit_single_frame(model, &scan, &options, &mut NoProgress).unwrap();
    assert_eq!(a.posed, b.posed);
    assert_eq!(a.state, b.state);
}

#[test]
fn bad_scans_fail_with_a_reason() {
    let model = default_model();
    let options = SingleFrameOptions::default();
    assert_eq!(
        FitScan::new(&[DVec3::NAN; 10], None).unwrap_err(),
        FitError::EmptyScan
    );
    let few = FitScan::all_skin(&[DVec3::ZERO; 50]).unwrap();
    assert!(matches!(
        fit_single_frame(model, &few, &options, &mut NoProgress),
        Err(FitError::TooFewPoints { got: 50, .. })
    ));
    // A body in millimetres read as metres.
    let truth = frame(model, "minimal", "hips", 0, 1000);
    let mm: Vec<DVec3> = sample_surface(&truth.body, &model.data().triangles, 2000, 0.001, 1)
        .iter()
        .map(|p| *p * 1000.0)
        .collect();
    let err = fit_single_frame(
        model,
        &FitScan::all_skin(&mm).unwrap(),
        &options,
        &mut NoProgress,
    )
    .unwrap_err();
    assert!(matches!(err, FitError::Implausible(_)), "{err}");
    // A filled box of person height: nothing explains it.
    let mut rng = bodyfuse::model::synthetic::SplitMix(3);
    let cube: Vec<DVec3> = (0..4000)
        .map(|_| {
            DVec3::new(
                rng.uniform(-0.8, 0.8),
                rng.uniform(0.0, 1.7),
                rng.uniform(-0.8, 0.8),
            )
        })
        .collect();
    let err = fit_single_frame(
        model,
        &FitScan::all_skin(&cube).unwrap(),
        &options,
        &mut NoProgress,
    )
    .unwrap_err();
    assert!(matches!(err, FitError::InitialisationFailed(_)), "{err}");
    // A start far beside the scan: the robust terms cannot pull the body back, and the
    // finished fit says so instead of returning it.
    let good = FitScan::all_skin(&sample_surface(
        &truth.body,
        &model.data().triangles,
        3000,
        0.001,
        4,
    ))
    .unwrap();
    let mut beside = FitState::rest(model);
    beside.pose.translation = DVec3::new(1.5, 0.0, 0.0);
    let err = fit_from_state(
        model,
        &good,
        beside,
        &options,
        &mut Workspace::new(),
        &mut NoProgress,
    )
    .unwrap_err();
    assert!(matches!(err, FitError::PoorFit(_)), "{err}");
    assert!(err.to_string().contains("mm away"), "{err}");
    // Cancel from the progress callback.
    let scan = FitScan::all_skin(&sample_surface(
        &truth.body,
        &model.data().triangles,
        2000,
        0.001,
        2,
    ))
    .unwrap();
    let mut calls = 0;
    let mut cancel = |e: &FitEvent| {
        if matches!(e, FitEvent::Iteration(_)) {
            calls += 1;
        }
        if calls >= 3 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    };
    assert_eq!(
        fit_single_frame(model, &scan, &options, &mut cancel).unwrap_err(),
        FitError::Cancelled
    );
}

/// A deep-squat scan from nothing: the standing hypotheses take it for a short person bent
/// over; the crouch hypothesis (`InitOptions::crouch`) starts it crouching, much closer.
#[test]
fn a_deep_squat_is_initialised_crouching() {
    let model = default_model();
    let config = SynthConfig {
        subject: "female-petite".into(),
        seed: 4,
        ..SynthConfig::scanned("soccer", "atu_squat", 12, 20_000)
    };
    let truth = Generator::new(model, config).unwrap().frame(8);
    let body_points: Vec<DVec3> = truth
        .scan
        .positions
        .iter()
        .zip(&truth.scan.labels)
        .filter(|(_, &label)| label != 2)
        .map(|(p, _)| *p)
        .collect();
    let scan = FitScan::all_skin(&body_points).unwrap();
    let init = |crouch| {
        let options = InitOptions {
            crouch,
            ..InitOptions::default()
        };
        let (state, report) = initialise(
            model,
            &scan,
            &options,
            &mut Workspace::new(),
            &mut NoProgress,
        )
        .unwrap();
        let error = surface_rms_mm(model, &posed(model, &state), &truth.body);
        (error, report)
    };
    let (crouched, report) = init(true);
    let (standing, plain) = init(false);
    eprintln!(
        "deep squat: initialised {crouched:.2} mm with the crouch hypothesis (won: {}), {standing:.2} mm without",
        report.crouched
    );
    assert!(report.crouched && !plain.crouched);
    // Every point is skin: one coarse fit, nothing to judge between.
    assert!(report.coarse_energies.is_none());
    assert!(report.crouch_energy.is_some() && plain.crouch_energy.is_none());
    // Measured: 8.3 mm against 16.0 (the model-only start; the free-form stages follow).
    assert!(
        crouched < 10.0 && crouched < 0.65 * standing,
        "{crouched:.2} mm vs {standing:.2} mm"
    );
}

/// With the arms out of place (the shoulders mill) a body facing backwards, its feet pointing
/// back out of the scan, can win the facings' short fits. The facings near the lowest also try
/// the arm stances (`InitOptions::rival_ratio`) and the right one wins; the backward body fails
/// the agreement check on a foot the scan does not cover.
#[test]
fn a_facing_close_behind_the_lowest_also_tries_the_arm_stances() {
    let model = default_model();
    let config = SynthConfig::scanned("shortlong", "shoulders_mill", 30, 20_000);
    let truth = Generator::new(model, config).unwrap().frame(6);
    let labels = fit_labels(&truth.scan.labels);
    let scan = FitScan::new(&truth.scan.positions, Some(&labels)).unwrap();
    let fit = |rival_ratio| {
        let mut options = SingleFrameOptions::default();
        options.init.rival_ratio = rival_ratio;
        fit_single_frame(model, &scan, &options, &mut NoProgress)
    };
    let lowest_only = fit(1.0).unwrap_err().to_string();
    assert!(
        lowest_only.contains("outside the scan at the") && lowest_only.contains("foot"),
        "{lowest_only}"
    );
    let with_rivals = fit(InitOptions::default().rival_ratio).unwrap();
    let error = surface_rms_mm(model, &with_rivals.posed, &truth.body);
    // Measured: 2.81 mm (release, `fit_sweep`).
    assert!(error < 4.0, "{error:.2} mm");
}
