//! What the segmentation tests and benchmark share: the outfits, the subject wearing each, and
//! their synthetic sequences.

use bodyfuse::model::default_model::default_model;
use bodyfuse::random::SplitMix;
use bodyfuse::synth::scanner::ScannerConfig;
use bodyfuse::synth::{Generator, SynthConfig, SynthFrame};

/// Each outfit and the subject wearing it (light to dark skin).
pub const OUTFITS: [(&str, &str); 4] = [
    ("shortlong", "male-average"),
    ("soccer", "female-curvy"),
    ("skirt", "female-average"),
    ("minimal", "male-tall"),
];

/// `frames` frames of `subject` in `outfit` performing the hips motion, scanned by `scanner`.
pub fn hips_sequence(
    outfit: &str,
    subject: &str,
    frames: usize,
    scanner: ScannerConfig,
    seed: u64,
) -> Vec<SynthFrame> {
    let config = SynthConfig {
        outfit: outfit.into(),
        subject: subject.into(),
        motion: "hips".into(),
        frames,
        scanner,
        seed,
        ..SynthConfig::default()
    };
    let generator = Generator::new(default_model(), config).expect("valid configuration");
    (0..frames).map(|k| generator.frame(k)).collect()
}

/// The frames' colours with about `fraction` of the points given uniformly random colours
/// (mis-textured points), drawn from `seed`.
pub fn stray_colours(frames: &[SynthFrame], fraction: f64, seed: u64) -> Vec<Vec<[u8; 3]>> {
    let mut rng = SplitMix::new(seed);
    frames
        .iter()
        .map(|f| {
            f.scan
                .colours
                .iter()
                .map(|&c| {
                    if rng.unit() < fraction {
                        let x = rng.next_u64().to_le_bytes();
                        [x[0], x[1], x[2]]
                    } else {
                        c
                    }
                })
                .collect()
        })
        .collect()
}
