//! Outfits: named sets of garments, inner to outer (section 5.2: BUFF's "t-shirt and long pants"
//! and "soccer outfit", plus a wide skirt whose surface bridges between the legs, and the
//! minimal clothing BUFF's ground truth was captured in). Colours are drawn from a seed.

use crate::synth::colour::Pattern;
use crate::synth::garment::{Cover, Fit, Garment};
use crate::synth::rng::Rng;
use crate::synth::skirt::SkirtShape;
use crate::synth::subject::{Sex, SubjectSpec};
use crate::synth::SynthError;

/// The outfit names [`Outfit::by_name`] knows.
pub const OUTFITS: [&str; 4] = ["shortlong", "soccer", "skirt", "minimal"];

/// Accepted aliases (BUFF's and descriptive names).
const ALIASES: [(&str, &str); 3] = [
    ("tshirt-pants", "shortlong"),
    ("shortshort", "soccer"),
    ("dress", "skirt"),
];

/// An outfit: garments from the innermost to the outermost (an outer garment stands off at
/// least a millimetre above an inner one where both cover the skin).
#[derive(Clone, Debug, PartialEq)]
pub struct Outfit {
    /// Canonical name (used in file names).
    pub name: &'static str,
    /// Garments, inner to outer; hair is the first.
    pub garments: Vec<Garment>,
}

/// Garment colours that no skin tone resembles (linear RGB).
const TOPS: [[f64; 3]; 6] = [
    [0.30, 0.31, 0.34],
    [0.025, 0.04, 0.13],
    [0.03, 0.20, 0.21],
    [0.70, 0.71, 0.73],
    [0.06, 0.22, 0.07],
    [0.16, 0.05, 0.30],
];
const DENIM: [f64; 3] = [0.05, 0.09, 0.22];
const DARK: [[f64; 3]; 3] = [[0.02, 0.02, 0.025], [0.015, 0.03, 0.10], [0.06, 0.16, 0.05]];
const WHITE: [f64; 3] = [0.78, 0.79, 0.80];
const JERSEY: [[f64; 3]; 3] = [[0.55, 0.015, 0.03], [0.02, 0.10, 0.45], [0.03, 0.32, 0.06]];

fn fit(base: f64, ease: f64, drape: f64, wrinkle: f64, lag: f64) -> Fit {
    Fit {
        base,
        ease,
        drape,
        wrinkle,
        lag,
    }
}

impl Outfit {
    /// The outfit called `name` (or an alias) for `subject`, colours drawn from `seed`.
    pub fn by_name(name: &str, subject: &SubjectSpec, seed: u64) -> Result<Self, SynthError> {
        let canonical = ALIASES
            .iter()
            .find(|(alias, _)| *alias == name)
            .map_or(name, |(_, c)| c);
        let mut rng = Rng::new(seed, 3);
        let top = TOPS[rng.below(TOPS.len())];
        let dark = DARK[rng.below(DARK.len())];
        let hair = Garment {
            name: "hair",
            cover: Cover::Hair {
                front: 0.065,
                back: if subject.sex == Sex::Female {
                    0.17
                } else {
                    0.135
                },
            },
            fit: fit(0.003, subject.hair_volume, 0.0, 0.004, 0.0),
            pattern: Pattern::Solid(subject.hair_colour),
        };
        let shoes = |colour| Garment {
            name: "shoes",
            cover: Cover::Shoes { top: 0.02 },
            fit: fit(0.007, 0.0, 0.04, 0.0, 0.0),
            pattern: Pattern::Solid(colour),
        };
        let briefs = |colour| Garment {
            name: "briefs",
            cover: Cover::Bottom {
                waist: 0.02,
                leg: 0.06,
            },
            fit: fit(0.0018, 0.0, 0.0, 0.0004, 0.0),
            pattern: Pattern::Solid(colour),
        };
        let garments = match canonical {
            "shortlong" => vec![
                hair,
                shoes(DARK[0]),
                Garment {
                    name: "pants",
                    cover: Cover::Bottom {
                        waist: 0.10,
                        leg: -0.035,
                    },
                    fit: fit(0.003, 0.022, 0.012, 0.005, 0.03),
                    pattern: Pattern::Twill(DENIM),
                },
                Garment {
                    name: "t-shirt",
                    cover: Cover::Top {
                        hem: -0.06,
                        sleeve: 0.15,
                    },
                    fit: fit(0.004, 0.026, 0.02, 0.006, 0.06),
                    pattern: Pattern::Solid(top),
                },
            ],
            "soccer" => {
                let jersey = JERSEY[rng.below(JERSEY.len())];
                vec![
                    hair,
                    Garment {
                        name: "socks",
                        cover: Cover::Socks { top: 0.31 },
                        fit: fit(0.0025, 0.0, 0.0, 0.0005, 0.0),
                        pattern: Pattern::Hoops {
                            a: WHITE,
                            b: jersey,
                            period: 0.09,
                        },
                    },
                    shoes(dark),
                    Garment {
                        name: "shorts",
                        cover: Cover::Bottom {
                            waist: 0.09,
                            leg: 0.17,
                        },
                        fit: fit(0.004, 0.032, 0.015, 0.007, 0.06),
                        pattern: Pattern::Solid(if rng.unit() < 0.5 { WHITE } else { DARK[0] }),
                    },
                    Garment {
                        name: "jersey",
                        cover: Cover::Top {
                            hem: -0.05,
                            sleeve: 0.17,
                        },
                        fit: fit(0.005, 0.03, 0.024, 0.007, 0.07),
                        pattern: Pattern::Stripes {
                            a: jersey,
                            b: WHITE,
                            count: 7.0,
                        },
                    },
                ]
            }
            "skirt" => vec![
                hair,
                shoes(dark),
                briefs(WHITE),
                Garment {
                    name: "skirt",
                    cover: Cover::Skirt(SkirtShape {
                        waist: 0.09,
                        length: 0.55,
                        flare: 0.16,
                        ease: 0.025,
                        folds: 11,
                        fold_depth: 0.018,
                        lag: 0.12,
                    }),
                    fit: fit(0.002, 0.0, 0.0, 0.0, 0.12),
                    pattern: Pattern::Solid(dark),
                },
                Garment {
                    name: "top",
                    cover: Cover::Top {
                        hem: 0.02,
                        sleeve: 0.07,
                    },
                    fit: fit(0.003, 0.02, 0.02, 0.005, 0.05),
                    pattern: Pattern::Solid(top),
                },
            ],
            "minimal" => {
                let mut g = vec![hair, briefs(DARK[0])];
                if subject.sex == Sex::Female {
                    g.push(Garment {
                        name: "sports-top",
                        cover: Cover::Band {
                            low: 0.19,
                            high: 0.40,
                        },
                        fit: fit(0.002, 0.0, 0.006, 0.0004, 0.0),
                        pattern: Pattern::Solid(DARK[0]),
                    });
                }
                g
            }
            _ => {
                return Err(SynthError::UnknownName {
                    what: "outfit",
                    name: name.to_string(),
                    known: OUTFITS.join(", "),
                })
            }
        };
        let name = OUTFITS
            .iter()
            .copied()
            .find(|n| *n == canonical)
            .unwrap_or("shortlong");
        Ok(Self { name, garments })
    }
}
