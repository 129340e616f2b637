//! Garments laid on the body surface by region (section 5.2's clothing styles): where each one
//! covers the body, and how thick the cloth stands off the skin: a few millimetres where it is
//! tight, 4 cm and more where it is loose or hangs under gravity, plus wrinkles and folds
//! ([`super::wrinkles`]) and a lag behind the body's motion.

use crate::synth::atlas::{BodyCoord, Landmarks, Region};
use crate::synth::colour::Pattern;
use crate::synth::rng::dm;
use crate::synth::skirt::SkirtShape;

/// Thinnest cloth stand-off from the skin (metres): cloth never dips below this (before noise).
pub const MIN_THICKNESS: f64 = 0.0015;

/// Where a garment covers the body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Cover {
    /// A top: the torso above `hem` (height above the pelvis joint, metres), sleeves down to
    /// `sleeve` metres from the shoulder joint, open at the neck.
    Top {
        /// Hem height above the rest pelvis joint (negative: below it).
        hem: f64,
        /// Sleeve length from the shoulder joint (metres; 0 for sleeveless).
        sleeve: f64,
    },
    /// Trousers or shorts: the torso below `waist` and the legs down to `leg` metres from the
    /// hip joint (a negative value counts up from the ankle joint).
    Bottom {
        /// Waistband height above the rest pelvis joint.
        waist: f64,
        /// Leg length from the hip joint; negative: metres above the ankle joint.
        leg: f64,
    },
    /// Socks: the feet and the legs up to `top` metres above the ankle joint.
    Socks {
        /// Height of the sock's top above the ankle joint (along the shin).
        top: f64,
    },
    /// Shoes: the feet up to `top` metres above the ankle joint.
    Shoes {
        /// Height of the shoe's collar above the ankle joint.
        top: f64,
    },
    /// A sports top: the chest band between `low` and `high` (heights above the pelvis joint).
    Band {
        /// Lower edge.
        low: f64,
        /// Upper edge.
        high: f64,
    },
    /// Hair: the scalp above a hairline that runs `front` metres below the crown at the
    /// forehead and `back` metres below it at the nape.
    Hair {
        /// Hairline depth below the crown at the front.
        front: f64,
        /// Hairline depth below the crown at the back.
        back: f64,
    },
    /// A wide skirt: not laid on the skin but a surface of its own ([`super::skirt`]) that
    /// hangs from the waist and bridges between the legs.
    Skirt(SkirtShape),
}

/// How far the cloth stands off the skin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fit {
    /// Thickness where the garment is tight (metres).
    pub base: f64,
    /// Extra thickness where it is loose (metres, times the looseness field).
    pub ease: f64,
    /// Extra thickness where the skin faces down (metres, times the downward part of the
    /// normal to the power 1.5): loose cloth hangs off overhangs, soles of shoes.
    pub drape: f64,
    /// Wrinkle amplitude where loose (metres).
    pub wrinkle: f64,
    /// Lag of loose cloth behind the body's motion (seconds).
    pub lag: f64,
}

/// One garment of an outfit.
#[derive(Clone, Debug, PartialEq)]
pub struct Garment {
    /// Name (`t-shirt`, `pants`, `jersey`, `shorts`, `socks`, `skirt`, ...).
    pub name: &'static str,
    /// Where it covers the body.
    pub cover: Cover,
    /// Its stand-off from the skin.
    pub fit: Fit,
    /// Its colours.
    pub pattern: Pattern,
}

impl Garment {
    /// Whether the garment covers the rest point `c` (hard edge: the hem).
    pub fn covers(&self, c: &BodyCoord, lm: &Landmarks) -> bool {
        let limb_is_arm = matches!(c.region, Region::LeftArm | Region::RightArm);
        let limb_is_leg = matches!(c.region, Region::LeftLeg | Region::RightLeg);
        let ankle = |region| lm.limb_length(region, 2);
        match self.cover {
            Cover::Top { hem, sleeve } => match c.region {
                Region::Torso => c.s > hem && !self.in_neck_opening(c, lm),
                _ if limb_is_arm => c.s < sleeve,
                _ => false,
            },
            Cover::Bottom { waist, leg } => match c.region {
                Region::Torso => c.s < waist,
                _ if limb_is_leg => {
                    let end = if leg >= 0.0 {
                        leg
                    } else {
                        ankle(c.region) + leg
                    };
                    c.s < end
                }
                _ => false,
            },
            Cover::Socks { top } | Cover::Shoes { top } => {
                limb_is_leg && c.s > ankle(c.region) - top
            }
            Cover::Band { low, high } => c.region == Region::Torso && c.s > low && c.s < high,
            Cover::Hair { front, back } => {
                if c.region != Region::Head || c.part.is_cavity() {
                    return false;
                }
                let crown = lm.head_top - lm.pelvis().y;
                let depth = 0.5 * (front + back) + 0.5 * (front - back) * dm::cos(c.phi);
                c.s > crown - depth
            }
            Cover::Skirt(_) => false,
        }
    }

    /// A crew neck: the top leaves the base of the neck free, lower at the front.
    fn in_neck_opening(&self, c: &BodyCoord, lm: &Landmarks) -> bool {
        let neck = lm.chain_joint(Region::Head, 0) - lm.pelvis();
        let dx = c.rest.x - lm.pelvis().x;
        let front = (c.rest.z - lm.pelvis().z - neck.z).max(0.0);
        c.s > neck.y - 0.035 - 0.5 * front && dx.abs() < 0.085
    }

    /// The looseness field in [0, 1] at `c`: 0 where the cloth is tight (shoulders, waistband,
    /// socks), 1 where it hangs free (lower torso of a top, sleeve ends, trouser legs).
    pub fn looseness(&self, c: &BodyCoord, lm: &Landmarks) -> f64 {
        let smooth = |x: f64| {
            let x = x.clamp(0.0, 1.0);
            x * x * (3.0 - 2.0 * x)
        };
        match self.cover {
            Cover::Top { hem, sleeve } => match c.region {
                Region::Torso => {
                    let chest = lm.chain_joint(Region::Torso, 3).y - lm.pelvis().y;
                    0.25 + 0.75 * smooth((chest - c.s) / (chest - hem).max(0.05))
                }
                _ => 0.3 + 0.7 * smooth(c.s / sleeve.max(0.05)),
            },
            Cover::Bottom { waist, .. } => match c.region {
                Region::Torso => 0.15 * smooth((waist - c.s) / 0.15),
                _ => 0.25 + 0.75 * smooth(c.s / lm.limb_length(c.region, 2).max(0.1)),
            },
            Cover::Hair { .. } => 1.0,
            _ => 0.0,
        }
    }
}
