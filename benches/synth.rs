//! Synthetic scan generation speed: one 150k-point frame of a clothed subject in motion (posing,
//! garments, ray-cast visibility, noise, colours), and its PLY and label encoding, natively and
//! as WebAssembly (`cargo bench --bench synth --target wasm32-wasip1`).

use bodyfuse::model::default_model::default_model;
use bodyfuse::synth::files::{labels_bin, scan_ply};
use bodyfuse::synth::{Generator, SynthConfig};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    let model = default_model();
    for (outfit, motion) in [("shortlong", "hips"), ("skirt", "atu_squat")] {
        let config = SynthConfig {
            outfit: outfit.into(),
            motion: motion.into(),
            frames: 8,
            ..SynthConfig::default()
        };
        let generator = Generator::new(model, config).expect("valid configuration");
        let mut k = 0;
        c.bench_function(
            &format!("synth frame, 150k points ({outfit}, {motion})"),
            |b| {
                b.iter(|| {
                    k = (k + 1) % 8;
                    black_box(generator.frame(black_box(k)).scan.positions.len())
                })
            },
        );
        let frame = generator.frame(3);
        c.bench_function(&format!("encode frame PLY + labels ({outfit})"), |b| {
            b.iter(|| {
                (
                    scan_ply(black_box(&frame.scan), "bench").len(),
                    labels_bin(&frame.scan).len(),
                )
            })
        });
    }
    c.bench_function("sequence setup (subject, outfit layout, stage)", |b| {
        b.iter(|| Generator::new(model, SynthConfig::default()).map(|g| g.frame_count()))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(4));
    targets = bench
}
criterion_main!(benches);
