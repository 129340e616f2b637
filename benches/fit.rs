//! One full single-frame fit (section 4.1, automatic initialisation included) of a 150k-point
//! synthetic minimal-clothing scan, natively and as WebAssembly (`--target wasm32-wasip1`).
//! Before the timed runs it prints the stages, iterations and the per-iteration time split.

use bodyfuse::fit::synthetic_scan::sample_surface;
use bodyfuse::fit::*;
use bodyfuse::model::default_model::default_model;
use bodyfuse::synth::scanner::ScannerConfig;
use bodyfuse::synth::{Generator, SynthConfig};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use glam::DMat3;

/// This thread's CPU time in seconds where the system reports it (Linux: scheduler statistics,
/// nanoseconds on CPU), so that figures on a shared machine are not inflated by waiting.
fn thread_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = stat.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

fn bench(c: &mut Criterion) {
    let model = default_model();
    let config = SynthConfig {
        outfit: "minimal".into(),
        motion: "hips".into(),
        frames: 8,
        scanner: ScannerConfig {
            points: 1000,
            ..ScannerConfig::default()
        },
        ..SynthConfig::default()
    };
    let truth = Generator::new(model, config).unwrap().frame(3);
    let rot = DMat3::from_rotation_y(0.6);
    let body: Vec<_> = truth.body.iter().map(|&p| rot * p).collect();
    let points = sample_surface(&body, &model.data().triangles, 150_000, 0.001, 1);
    let scan = FitScan::all_skin(&points).unwrap();
    let options = SingleFrameOptions::default();

    let watch = std::time::Instant::now();
    let cpu = thread_cpu_seconds();
    let fit = fit_single_frame(model, &scan, &options, &mut NoProgress).unwrap();
    let total = watch.elapsed().as_secs_f64();
    let cpu = cpu.zip(thread_cpu_seconds()).map(|(a, b)| b - a);
    let rms = (fit
        .posed
        .iter()
        .zip(&body)
        .map(|(a, b)| (*a - *b).length_squared())
        .sum::<f64>()
        / body.len() as f64)
        .sqrt();
    eprintln!(
        "single-frame fit of {} points: {total:.2} s{}, posed vertex RMS {:.2} mm",
        scan.len(),
        cpu.map_or(String::new(), |c| format!(" ({c:.2} s on the CPU)")),
        rms * 1e3
    );
    for stage in &fit.stages {
        let n = stage.iterations.len().max(1) as f64;
        let t = &stage.timings;
        eprintln!(
            "  {:?} ({} points): {} iterations, {:.0} ms; per iteration closest points {:.1} ms, assembly {:.1} ms, factorisation {:.1} ms, solve {:.1} ms",
            stage.stage,
            stage.iterations.first().map_or(0, |i| i.points),
            stage.iterations.len(),
            t.total * 1e3,
            t.closest_points * 1e3 / n,
            t.assembly * 1e3 / n,
            t.factorization * 1e3 / n,
            t.solve * 1e3 / n
        );
    }
    c.bench_function("single-frame fit, 150k points, automatic init", |b| {
        b.iter(|| fit_single_frame(model, black_box(&scan), &options, &mut NoProgress).unwrap())
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).warm_up_time(std::time::Duration::from_millis(100)).measurement_time(std::time::Duration::from_secs(20));
    targets = bench
}
criterion_main!(benches);
