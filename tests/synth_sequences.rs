//! The synthetic sequences: every outfit and motion generates; points lie outside the naked body
//! except for sensor noise on skin; same seed, same bytes; labels agree with colours; the
//! personal detail lies outside the shape space; truth and label files read back.

use bodyfuse::geometry::{SurfaceIndex, TriMesh};
use bodyfuse::model::default_model::default_model;
use bodyfuse::synth::files::{labels_bin, read_labels, scan_ply};
use bodyfuse::synth::motion::MOTIONS;
use bodyfuse::synth::outfit::OUTFITS;
use bodyfuse::synth::scanner::{PointLabel, ScannerConfig};
use bodyfuse::synth::truth::Truth;
use bodyfuse::synth::{Generator, SynthConfig, SynthError};

fn config(outfit: &str, motion: &str, points: usize) -> SynthConfig {
    SynthConfig {
        outfit: outfit.into(),
        motion: motion.into(),
        frames: 4,
        scanner: ScannerConfig {
            points,
            ..ScannerConfig::default()
        },
        seed: 11,
        ..SynthConfig::default()
    }
}

#[test]
fn every_outfit_and_motion_generates() {
    let model = default_model();
    for (k, outfit) in OUTFITS.iter().enumerate() {
        for (m, motion) in MOTIONS.iter().enumerate() {
            let g = Generator::new(model, config(outfit, motion, 600)).unwrap();
            let f = g.frame((k + m) % 4);
            assert_eq!(f.scan.positions.len(), 600, "{outfit} {motion}");
            assert_eq!(f.stem, format!("{outfit}_{motion}.{:06}", (k + m) % 4));
            let skin = f
                .scan
                .labels
                .iter()
                .filter(|&&l| l == PointLabel::Skin as u8)
                .count();
            let cloth = f
                .scan
                .labels
                .iter()
                .filter(|&&l| l == PointLabel::Cloth as u8)
                .count();
            assert!(
                skin > 20 && cloth > 20,
                "{outfit} {motion}: skin {skin} cloth {cloth}"
            );
            assert!(f.scan.positions.iter().all(|p| p.is_finite()));
        }
    }
}

#[test]
fn scan_points_lie_outside_the_body_except_noise_on_skin() {
    let model = default_model();
    for (outfit, motion) in [
        ("shortlong", "hips"),
        ("skirt", "atu_squat"),
        ("soccer", "shoulders_mill"),
    ] {
        let mut c = config(outfit, motion, 4000);
        c.subject = "female-curvy".into();
        let g = Generator::new(model, c).unwrap();
        let f = g.frame(2);
        let body = SurfaceIndex::new(
            TriMesh::new(f.body.clone(), model.data().triangles.clone()).unwrap(),
        )
        .unwrap();
        let noise = g.config().scanner.noise;
        let (mut inside_cloth, mut far_skin, mut cloth_n) = (0, 0, 0);
        for (p, &l) in f.scan.positions.iter().zip(&f.scan.labels) {
            let c = body.closest_point(*p).unwrap();
            let d = body.signed_distance(*p, &c);
            if l == PointLabel::Skin as u8 {
                if d.abs() > 5.0 * noise {
                    far_skin += 1;
                }
            } else if l == PointLabel::Cloth as u8 {
                cloth_n += 1;
                // Cloth stands at least 1.5 mm off the skin: below -5 sigma only by noise.
                assert!(
                    d > -5.0 * noise,
                    "{outfit}: cloth point {d} m inside the body"
                );
                if d < 0.0 {
                    inside_cloth += 1;
                }
            }
        }
        assert_eq!(far_skin, 0, "{outfit}: skin points off the body surface");
        assert!(
            (inside_cloth as f64) < 0.01 * cloth_n as f64,
            "{outfit}: {inside_cloth} of {cloth_n} inside"
        );
    }
}

#[test]
fn the_same_seed_gives_the_same_bytes() {
    let model = default_model();
    let a = Generator::new(model, config("soccer", "tilt_twist_left", 1500))
        .unwrap()
        .frame(1);
    let b = Generator::new(model, config("soccer", "tilt_twist_left", 1500))
        .unwrap()
        .frame(1);
    assert_eq!(scan_ply(&a.scan, "x"), scan_ply(&b.scan, "x"));
    assert_eq!(labels_bin(&a.scan), labels_bin(&b.scan));
    let mut other = config("soccer", "tilt_twist_left", 1500);
    other.seed = 12;
    let c = Generator::new(model, other).unwrap().frame(1);
    assert_ne!(scan_ply(&a.scan, "x"), scan_ply(&c.scan, "x"));
}

#[test]
fn labels_agree_with_colours() {
    let model = default_model();
    for outfit in OUTFITS {
        let g = Generator::new(model, config(outfit, "hips", 3000)).unwrap();
        let f = g.frame(0);
        let truth = g.truth(vec![g.frame_truth(&f)]);
        // Chromaticity (r, g) / (r + g + b) of the unlit palette; shading scales all channels.
        let chroma = |c: [u8; 3]| {
            let s = (c[0] as f64 + c[1] as f64 + c[2] as f64).max(1.0);
            (c[0] as f64 / s, c[1] as f64 / s)
        };
        let skin = chroma(truth.subject.skin_srgb);
        let mut agree = 0;
        let mut total = 0;
        for ((c, &l), &g_id) in f
            .scan
            .colours
            .iter()
            .zip(&f.scan.labels)
            .zip(&f.scan.garments)
        {
            if l > PointLabel::Cloth as u8 {
                continue;
            }
            let p = chroma(*c);
            let d = |q: (f64, f64)| (p.0 - q.0).hypot(p.1 - q.1);
            let skin_d = d(skin);
            let cloth_d = truth
                .outfit
                .garments
                .iter()
                .flat_map(|gar| gar.colours_srgb.iter().map(|&c| d(chroma(c))))
                .fold(f64::INFINITY, f64::min);
            let says_skin = skin_d < cloth_d;
            total += 1;
            if says_skin == (l == PointLabel::Skin as u8) {
                agree += 1;
            }
            assert_eq!(
                l == PointLabel::Skin as u8,
                g_id == 0,
                "skin has no garment, cloth has one"
            );
        }
        assert!(
            agree as f64 > 0.9 * total as f64,
            "{outfit}: {agree} of {total}"
        );
    }
}

#[test]
fn personal_detail_lies_outside_the_shape_space() {
    let model = default_model();
    let g = Generator::new(model, config("minimal", "hips", 200)).unwrap();
    let rest = g.rest_body();
    // Least-squares fit of M(beta, 0) = T_mu + B beta to the ground-truth rest body.
    let d = model.data();
    let k = model.n_shape();
    let mut ata = vec![0.0; k * k];
    let mut atb = vec![0.0; k];
    for (i, (p, t)) in rest.iter().zip(&d.template).enumerate() {
        let dirs = model.shape_dirs_of(i);
        for c in 0..3 {
            let r = p[c] - t[c];
            for a in 0..k {
                let x = dirs[c * k + a] as f64;
                atb[a] += x * r;
                for b in 0..k {
                    ata[a * k + b] += x * dirs[c * k + b] as f64;
                }
            }
        }
    }
    let beta = solve(ata, atb, k);
    let fitted = bodyfuse::model::shape::shaped_vertices(model, &beta);
    let rms = (fitted
        .iter()
        .zip(rest)
        .map(|(a, b)| (*a - *b).length_squared())
        .sum::<f64>()
        / rest.len() as f64)
        .sqrt();
    assert!(rms > 0.001, "shape space explains the detail to {rms} m");
    let truth = g.truth(Vec::new());
    assert!(truth.subject.displacement_max_mm > 10.0);
}

/// Gaussian elimination with partial pivoting (small dense systems).
fn solve(mut a: Vec<f64>, mut b: Vec<f64>, n: usize) -> Vec<f64> {
    for col in 0..n {
        let pivot = (col..n)
            .max_by(|&i, &j| a[i * n + col].abs().total_cmp(&a[j * n + col].abs()))
            .unwrap();
        for c in 0..n {
            a.swap(col * n + c, pivot * n + c);
        }
        b.swap(col, pivot);
        for row in col + 1..n {
            let f = a[row * n + col] / a[col * n + col];
            for c in col..n {
                a[row * n + c] -= f * a[col * n + c];
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = vec![0.0; n];
    for row in (0..n).rev() {
        let s: f64 = (row + 1..n).map(|c| a[row * n + c] * x[c]).sum();
        x[row] = (b[row] - s) / a[row * n + row];
    }
    x
}

#[test]
fn truth_and_labels_read_back() {
    let model = default_model();
    let g = Generator::new(model, config("skirt", "hips", 500)).unwrap();
    let f = g.frame(0);
    let truth = g.truth(vec![g.frame_truth(&f)]);
    let text = serde_json::to_string_pretty(&truth).unwrap();
    assert_eq!(Truth::from_json(&text).unwrap(), truth);
    assert_eq!(truth.frames[0].pose.len(), 3 * model.n_joints());
    assert_eq!(truth.frames[0].label_counts.iter().sum::<usize>(), 500);
    assert_eq!(truth.units, "mm");
    let (labels, garments) = read_labels(&labels_bin(&f.scan)).unwrap();
    assert_eq!(
        (labels, garments),
        (f.scan.labels.clone(), f.scan.garments.clone())
    );
    assert!(read_labels(b"BFLABEL1\x05\0\0\0\0\0\0\0").is_err());
    assert!(Truth::from_json("{}").is_err());
}

#[test]
fn bad_settings_are_named_errors() {
    let model = default_model();
    let err = |c: SynthConfig| Generator::new(model, c).err().unwrap();
    match err(config("tuxedo", "hips", 500)) {
        SynthError::UnknownName { what, name, .. } => {
            assert_eq!((what, name.as_str()), ("outfit", "tuxedo"))
        }
        e => panic!("{e}"),
    }
    assert!(err(config("soccer", "moonwalk", 500))
        .to_string()
        .contains("moonwalk"));
    let mut c = config("soccer", "hips", 500);
    c.subject = "nobody".into();
    assert!(err(c).to_string().contains("nobody"));
    let mut c = config("soccer", "hips", 500);
    c.frames = 0;
    assert!(matches!(err(c), SynthError::Invalid(_)));
    assert!(matches!(
        err(config("soccer", "hips", 5)),
        SynthError::Invalid(_)
    ));
}

#[test]
fn mesh_mode_writes_visible_triangles() {
    let model = default_model();
    let mut c = config("shortlong", "hips", 500);
    c.mesh = true;
    let g = Generator::new(model, c).unwrap();
    let f = g.frame(0);
    assert!(f.scan.triangles.len() > 10_000);
    assert_eq!(f.scan.labels.len(), f.scan.positions.len());
    let n = f.scan.positions.len() as u32;
    assert!(f.scan.triangles.iter().all(|t| t.iter().all(|&i| i < n)));
}
