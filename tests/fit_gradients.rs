//! The single-frame objective's analytic gradient (Gauss-Newton right-hand side) against central
//! finite differences of the energy, term by term, for every kind of unknown and for scan points
//! whose closest feature is a face, an edge or a vertex.

use bodyfuse::fit::prior_term::SHAPE_BOUND;
use bodyfuse::fit::synthetic_scan::sample_surface;
use bodyfuse::fit::*;
use bodyfuse::geometry::{Feature, SurfaceIndex, TriMesh};
use bodyfuse::model::default_model::default_model;
use bodyfuse::model::presets::preset_pose;
use bodyfuse::model::{BodyModel, PosedBody};
use glam::DVec3;

fn subject(model: &BodyModel) -> FitState {
    let mut state = FitState::rest(model);
    state.beta[0] = 0.5;
    state.beta[2] = -0.4;
    state.pose = preset_pose(model, "walk").unwrap();
    state.pose.rotations[0] = DVec3::new(0.1, 0.5, -0.05);
    state.pose.translation = DVec3::new(0.05, 0.0, -0.1);
    state
}

/// Scan points near the body: off faces, and beyond convex edges and corners.
fn scan_near(model: &BodyModel, state: &FitState, n: usize, cloth: bool) -> FitScan {
    let posed = PosedBody::new(model, state.template_ref(), &state.beta, &state.pose);
    let mut pts = sample_surface(&posed.vertices, &model.data().triangles, n, 0.006, 3);
    // Points straight out of vertices (closest feature: a vertex or an edge).
    let mesh = TriMesh::new(posed.vertices.clone(), model.data().triangles.clone()).unwrap();
    let index = SurfaceIndex::new(mesh).unwrap();
    for i in (0..model.n_vertices()).step_by(model.n_vertices() / 40) {
        let cp = index.closest_point(posed.vertices[i]).unwrap();
        let normal = index.normal_at(&cp);
        pts.push(posed.vertices[i] + normal * 0.004);
    }
    let labels: Vec<PointLabel> = (0..pts.len())
        .map(|i| {
            if cloth && i % 2 == 0 {
                PointLabel::Cloth
            } else {
                PointLabel::Skin
            }
        })
        .collect();
    FitScan::new(&pts, Some(&labels)).unwrap()
}

fn check(
    model: &BodyModel,
    scan: &FitScan,
    objective: Objective,
    free: FreeVariables,
    state: &FitState,
    template_probe: &[usize],
) {
    let problem = Problem {
        model,
        scan,
        objective,
        free,
        stage: FitStage::FreeForm,
    };
    let mut ws = Workspace::new();
    let eq = ws.linearize_at(&problem, state).unwrap();
    let layout = eq.layout.clone();
    let grad: Vec<f64> = eq.gradient.iter().map(|g| 2.0 * g).collect();
    let mut probes: Vec<usize> = template_probe
        .iter()
        .flat_map(|&v| (0..3).map(move |a| 3 * v + a))
        .filter(|&u| u < layout.n_template)
        .collect();
    probes.extend(layout.n_template..layout.len());
    let h = 1e-6;
    let mut worst = 0.0f64;
    let scale = grad.iter().fold(0.0f64, |m, g| m.max(g.abs()));
    for &u in &probes {
        let mut delta = vec![0.0; layout.len()];
        delta[u] = h;
        let mut plus = state.clone();
        layout.apply(&mut plus, &delta, 1.0);
        let mut minus = state.clone();
        layout.apply(&mut minus, &delta, -1.0);
        let ep = ws.evaluate(&problem, &plus).unwrap().total();
        let em = ws.evaluate(&problem, &minus).unwrap().total();
        let e0 = ws.evaluate(&problem, state).unwrap().total();
        let fd = (ep - em) / (2.0 * h);
        // Where a scan point sits on the medial axis, dist has a kink: the one-sided differences
        // disagree by the kink and any value between them is a valid (sub)gradient.
        let kink = ((ep - e0) / h - (e0 - em) / h).abs();
        let err =
            ((fd - grad[u]).abs() - kink).max(0.0) / (1e-3 * scale + grad[u].abs().max(fd.abs()));
        worst = worst.max(err);
        assert!(
            err < 2e-3,
            "unknown {u}: analytic {} vs finite difference {fd}",
            grad[u]
        );
    }
    assert!(worst.is_finite());
}

fn weights_only(w: impl Fn(&mut Weights)) -> Objective<'static> {
    let mut weights = Weights {
        skin: 0.0,
        outside: 0.0,
        fit: 0.0,
        coupling: 0.0,
        prior: 0.0,
        shape_prior: 0.0,
        shape_bound: 0.0,
        model_to_scan: 0.0,
        floor: 0.0,
        foot_flat: 0.0,
    };
    w(&mut weights);
    Objective {
        weights,
        ..Objective::default()
    }
}

#[test]
fn scan_points_reach_faces_edges_and_vertices() {
    let model = default_model();
    let state = subject(model);
    let scan = scan_near(model, &state, 300, false);
    let posed = PosedBody::new(model, state.template_ref(), &state.beta, &state.pose);
    let index =
        SurfaceIndex::new(TriMesh::new(posed.vertices, model.data().triangles.clone()).unwrap())
            .unwrap();
    let (mut f, mut e, mut v) = (0, 0, 0);
    for p in scan.points() {
        match index.closest_point(*p).unwrap().feature {
            Feature::Face(_) => f += 1,
            Feature::Edge(..) => e += 1,
            Feature::Vertex(_) => v += 1,
        }
    }
    assert!(f > 0 && e > 0 && v > 0, "faces {f} edges {e} vertices {v}");
}

#[test]
fn skin_term_gradient_model_only() {
    let model = default_model();
    let state = subject(model);
    let scan = scan_near(model, &state, 300, false);
    check(
        model,
        &scan,
        weights_only(|w| w.skin = 100.0),
        FreeVariables::model_only(model),
        &state,
        &[],
    );
}

#[test]
fn skin_outside_fit_gradients_free_form() {
    let model = default_model();
    let mut state = subject(model).with_free_form(model);
    // Some detail off the shape space, so coupling is active.
    for (i, t) in state.template.as_mut().unwrap().iter_mut().enumerate() {
        t.x += 0.003 * ((i as f64) * 0.37).sin();
    }
    let scan = scan_near(model, &state, 300, true);
    let mut probe: Vec<usize> = (0..model.n_vertices()).step_by(997).collect();
    // The floor term: a plane 3 cm above the lowest posed vertex, probed at a vertex below it.
    let posed = PosedBody::new(model, state.template_ref(), &state.beta, &state.pose).vertices;
    let lowest = (0..posed.len())
        .min_by(|&a, &b| posed[a].y.total_cmp(&posed[b].y))
        .unwrap();
    probe.push(lowest);
    let floor = Objective {
        floor: Some(posed[lowest].y + 0.03),
        ..weights_only(|w| w.floor = 100.0)
    };
    // A shoe's sole: the floor 1 cm under the lowest posed vertex (which no vertex reaches), the
    // feet kept 5 cm above it, so only foot vertices are charged.
    let shod_floor = Objective {
        floor: Some(posed[lowest].y - 0.01),
        sole: 0.05,
        ..weights_only(|w| w.floor = 100.0)
    };
    // The flat-foot term: both feet within reach of a floor at the lowest posed vertex.
    let foot_flat = Objective {
        floor: Some(posed[lowest].y),
        ..weights_only(|w| w.foot_flat = 100.0)
    };
    let energies = |objective: Objective| {
        let problem = Problem {
            model,
            scan: &scan,
            objective,
            free: FreeVariables::full(model),
            stage: FitStage::FreeForm,
        };
        Workspace::new().evaluate(&problem, &state).unwrap()
    };
    let shod = energies(shod_floor);
    assert!(shod.floor > 0.0, "{shod:?}");
    let barefoot = energies(Objective {
        sole: 0.0,
        ..shod_floor
    });
    assert_eq!(barefoot.floor, 0.0, "{barefoot:?}");
    let flat_energy = energies(foot_flat);
    assert!(flat_energy.foot_flat > 0.0, "{flat_energy:?}");
    // The model-to-scan term beyond an allowance: some vertices within theirs (free), some
    // beyond (charged for the excess only).
    let allowance: Vec<f64> = (0..model.n_vertices())
        .map(|i| [0.0, 0.002, 0.004, 0.001, 0.003][i % 5])
        .collect();
    let beyond_allowance = Objective {
        model_to_scan_allowance: Some(&allowance),
        ..weights_only(|w| w.model_to_scan = 10.0)
    };
    let charged = energies(beyond_allowance);
    assert!(charged.model_to_scan > 0.0, "{charged:?}");
    // The shape prior about a mean other than zero (the alignment's pull toward the previous
    // frame's beta): no energy at the mean, some away from it.
    let shape_mean: Vec<f64> = (0..state.beta.len())
        .map(|k| 0.3 - 0.1 * k as f64)
        .collect();
    let about_mean = Objective {
        shape_mean: Some(&shape_mean),
        ..weights_only(|w| w.shape_prior = 0.5)
    };
    assert!(energies(about_mean).shape_prior > 0.0);
    let at_mean = Objective {
        shape_mean: Some(&state.beta),
        ..about_mean
    };
    assert_eq!(energies(at_mean).shape_prior, 0.0);
    for objective in [
        about_mean,
        floor,
        shod_floor,
        foot_flat,
        beyond_allowance,
        weights_only(|w| w.skin = 100.0),
        weights_only(|w| w.outside = 100.0),
        weights_only(|w| w.fit = 3.0),
        weights_only(|w| w.coupling = 1.0),
        weights_only(|w| {
            w.prior = 1.0;
            w.shape_prior = 0.5
        }),
        Objective {
            weights: Weights {
                model_to_scan: 10.0,
                ..Weights::default()
            },
            ..Objective::default()
        },
    ] {
        check(
            model,
            &scan,
            objective,
            FreeVariables::full(model),
            &state,
            &probe,
        );
    }
    // The shape bound: free within SHAPE_BOUND standard deviations, a hinge beyond them (two
    // components out, on either side).
    let bound = weights_only(|w| w.shape_bound = 1.0);
    assert_eq!(energies(bound).shape_prior, 0.0, "within the bound");
    let mut far = state.clone();
    far.beta[0] = SHAPE_BOUND + 2.0;
    far.beta[3] = -SHAPE_BOUND - 1.5;
    let mut ws = Workspace::new();
    let problem = Problem {
        model,
        scan: &scan,
        objective: bound,
        free: FreeVariables::full(model),
        stage: FitStage::FreeForm,
    };
    let beyond = ws.evaluate(&problem, &far).unwrap().shape_prior;
    assert!(
        (beyond - (2.0f64.powi(2) + 1.5f64.powi(2))).abs() < 1e-9,
        "{beyond}"
    );
    check(
        model,
        &scan,
        bound,
        FreeVariables::full(model),
        &far,
        &probe,
    );
}

#[test]
fn coupling_to_a_fixed_template_and_tracking_mask() {
    let model = default_model();
    let state = subject(model).with_free_form(model);
    let mut target = state.template.clone().unwrap();
    for (i, t) in target.iter_mut().enumerate() {
        t.y += 0.002 * ((i as f64) * 0.11).cos();
    }
    let scan = scan_near(model, &state, 200, true);
    let objective = Objective {
        coupling: CouplingTarget::Fixed(&target),
        ..Objective::default()
    };
    let probe: Vec<usize> = (0..model.n_vertices()).step_by(1511).collect();
    check(
        model,
        &scan,
        objective,
        FreeVariables::tracking(model),
        &state,
        &probe,
    );
    check(
        model,
        &scan,
        Objective::default(),
        FreeVariables::fusion(),
        &state,
        &probe,
    );
}

/// The assembled Gauss-Newton matrix equals `sum omega J^T J` built point by point from the
/// model's point Jacobians (`BodyJacobian::add_point`, `template_block`).
#[test]
fn normal_matrix_matches_point_by_point_assembly() {
    use bodyfuse::model::BodyJacobian;
    let model = default_model();
    let state = subject(model).with_free_form(model);
    let scan = scan_near(model, &state, 150, false);
    let objective = weights_only(|w| w.skin = 100.0);
    let free = FreeVariables::full(model);
    let problem = Problem {
        model,
        scan: &scan,
        objective,
        free,
        stage: FitStage::FreeForm,
    };
    let mut ws = Workspace::new();
    let eq = ws.linearize_at(&problem, &state).unwrap().clone();
    let layout = eq.layout.clone();
    let n = layout.len();
    let x: Vec<f64> = (0..n).map(|i| ((i as f64) * 0.731).sin()).collect();
    let mut hx = vec![0.0; n];
    eq.multiply(&x, &mut hx);

    let posed = PosedBody::new(model, state.template_ref(), &state.beta, &state.pose);
    let jac = BodyJacobian::new(model, &posed);
    let index = ws.data.surface().unwrap();
    let scale = objective
        .normalisation
        .scale(scan.len(), model.n_vertices());
    let sigma = objective.scales.skin;
    let mut reference = vec![0.0; n];
    let p = layout.params.len();
    let mut cols = vec![DVec3::ZERO; p];
    for s in scan.points() {
        let cp = index.closest_point(*s).unwrap();
        let d = cp.distance();
        let nrm = (*s - cp.point) / d;
        let omega = 100.0 * scale * (sigma * sigma / (sigma * sigma + d * d)).powi(2);
        let tri = model.data().triangles[cp.triangle as usize];
        let mut row = vec![0.0; n];
        for c in 0..3 {
            let m = jac.template_block(tri[c] as usize);
            let r = -(m.transpose() * nrm) * cp.barycentric[c];
            for a in 0..3 {
                row[3 * tri[c] as usize + a] += r[a];
            }
        }
        cols.fill(DVec3::ZERO);
        jac.add_point(tri, cp.barycentric, &mut cols);
        for (u, &col) in layout.global_column.iter().enumerate() {
            row[layout.n_template + u] = -nrm.dot(cols[col]);
        }
        let rx: f64 = row.iter().zip(&x).map(|(a, b)| a * b).sum();
        for k in 0..n {
            reference[k] += omega * row[k] * rx;
        }
    }
    let norm = reference.iter().map(|v| v * v).sum::<f64>().sqrt();
    let diff = reference
        .iter()
        .zip(&hx)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt();
    assert!(diff < 1e-9 * norm, "|H x - J^T W J x| = {diff} of {norm}");
}

#[test]
fn point_weights_scale_each_points_terms_and_their_gradient() {
    let model = default_model();
    let state = subject(model).with_free_form(model);
    let scan = scan_near(model, &state, 300, true);
    let inputs = *scan.source_indices().iter().max().unwrap() as usize + 1;
    let uneven: Vec<f64> = (0..inputs).map(|i| 0.25 + (i % 4) as f64).collect();
    let weighted = scan.clone().with_point_weights(&uneven).unwrap();
    let objective = weights_only(|w| {
        w.skin = 100.0;
        w.outside = 100.0;
        w.fit = 3.0;
    });
    let probe: Vec<usize> = (0..model.n_vertices()).step_by(997).collect();
    check(
        model,
        &weighted,
        objective,
        FreeVariables::full(model),
        &state,
        &probe,
    );
    let energies = |scan: &FitScan| {
        let problem = Problem {
            model,
            scan,
            objective,
            free: FreeVariables::full(model),
            stage: FitStage::FreeForm,
        };
        Workspace::new().evaluate(&problem, &state).unwrap()
    };
    // Every weight doubled: every data term doubles.
    let doubled: Vec<f64> = uneven.iter().map(|w| 2.0 * w).collect();
    let (one, two) = (
        energies(&weighted),
        energies(&scan.clone().with_point_weights(&doubled).unwrap()),
    );
    for (a, b) in [
        (one.skin, two.skin),
        (one.outside, two.outside),
        (one.fit, two.fit),
    ] {
        assert!(
            a > 0.0 && (b - 2.0 * a).abs() <= 1e-12 * b,
            "{one:?} {two:?}"
        );
    }
    // The cloth points weighted 0: no cloth term is left; the skin term is unchanged.
    let cloth: Vec<bool> = {
        let mut by_input = vec![false; inputs];
        for (&i, &l) in scan.source_indices().iter().zip(scan.labels()) {
            by_input[i as usize] = l == PointLabel::Cloth;
        }
        by_input
    };
    let skin_only: Vec<f64> = uneven
        .iter()
        .zip(&cloth)
        .map(|(&w, &c)| if c { 0.0 } else { w })
        .collect();
    let e = energies(&scan.clone().with_point_weights(&skin_only).unwrap());
    assert_eq!((e.outside, e.fit), (0.0, 0.0));
    assert!((e.skin - one.skin).abs() <= 1e-12 * one.skin);
    // One weight per input point, each finite and non-negative.
    assert!(scan
        .clone()
        .with_point_weights(&uneven[..inputs - 1])
        .is_err());
    let mut negative = uneven.clone();
    negative[0] = -1.0;
    assert!(scan.clone().with_point_weights(&negative).is_err());
}
