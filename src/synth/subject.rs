//! Subjects: a body in the model's shape space plus personal detail outside it (section 5.2:
//! BUFF's ground-truth shapes keep details a statistical model misses, so fitting the shape space
//! alone cannot reach zero error). The detail is a sum of smooth normal displacements (belly,
//! chest or breasts, buttocks, face, and a few random ones) of millimetres to centimetres.

use crate::model::normals::vertex_normals;
use crate::model::shape::{joints, shaped_vertices};
use crate::model::BodyModel;
use crate::synth::atlas::{region_weights, Landmarks, Region};
use crate::synth::rng::{dm, Rng};
use crate::synth::SynthError;
use glam::DVec3;
use serde::Serialize;

/// Sex of a subject (decides the default detail: breasts or pectorals, hair volume).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Sex {
    /// Male.
    Male,
    /// Female.
    Female,
}

/// One smooth displacement: `amplitude * exp(-|x - centre|^2 / (2 radius^2))` along the rest
/// normal, restricted to one body region (weighted by the vertex's skinning weight there).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Bump {
    /// What it models (`belly`, `left_breast`, `nose`, `random`, ...).
    pub name: String,
    /// The region it acts on.
    #[serde(skip)]
    pub region: Region,
    /// Region name, for the truth file.
    #[serde(rename = "region")]
    pub region_name: &'static str,
    /// Centre on the rest template of the shape-space body (metres, model frame).
    pub centre: DVec3,
    /// Gaussian radius (metres).
    pub radius: f64,
    /// Height along the outward normal (metres; negative pushes in).
    pub amplitude: f64,
}

/// A subject's recipe: what the generator records in the truth file.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SubjectSpec {
    /// Preset name, or `random-<seed>`.
    pub name: String,
    /// Sex.
    pub sex: Sex,
    /// Shape coefficients `beta` (Eq. 2).
    pub beta: Vec<f64>,
    /// Personal detail outside the shape space.
    pub bumps: Vec<Bump>,
    /// Skin colour (linear RGB, 0..1).
    pub skin_tone: [f64; 3],
    /// Hair colour (linear RGB, 0..1).
    pub hair_colour: [f64; 3],
    /// Hair thickness on the crown (metres).
    pub hair_volume: f64,
}

/// The named subjects [`SubjectSpec::preset`] knows (three male, three female, as in BUFF).
pub const SUBJECTS: [&str; 6] = [
    "male-average",
    "male-tall",
    "male-heavy",
    "female-average",
    "female-petite",
    "female-curvy",
];

/// Skin tones (linear RGB) from light to dark.
const SKIN_TONES: [[f64; 3]; 5] = [
    [0.80, 0.52, 0.40],
    [0.70, 0.43, 0.30],
    [0.56, 0.32, 0.21],
    [0.38, 0.21, 0.13],
    [0.22, 0.12, 0.075],
];

/// Hair colours (linear RGB).
const HAIR: [[f64; 3]; 4] = [
    [0.05, 0.035, 0.025],
    [0.16, 0.09, 0.045],
    [0.012, 0.011, 0.012],
    [0.30, 0.20, 0.10],
];

impl SubjectSpec {
    /// A named subject (see [`SUBJECTS`]) or `random` (drawn from `seed`).
    pub fn by_name(name: &str, seed: u64) -> Result<Self, SynthError> {
        if name == "random" {
            return Ok(Self::random(seed));
        }
        Self::preset(name).ok_or_else(|| SynthError::UnknownName {
            what: "subject",
            name: name.to_string(),
            known: SUBJECTS
                .iter()
                .copied()
                .chain(["random"])
                .collect::<Vec<_>>()
                .join(", "),
        })
    }

    /// A named preset.
    pub fn preset(name: &str) -> Option<Self> {
        // beta: 0 = height (negative taller), 1 = girth/weight, 2 = slim (negative stocky),
        // 3 = broad upper body; see docs/synthetic-data.md.
        let (sex, beta, tone, hair, detail): (Sex, &[f64], usize, usize, f64) = match name {
            "male-average" => (Sex::Male, &[-0.6, -0.4, 0.2, 1.0, 0.3, 0.0, 0.2], 1, 0, 1.0),
            "male-tall" => (
                Sex::Male,
                &[-1.8, -0.8, 0.8, 1.2, -0.2, 0.3, 0.0],
                0,
                3,
                0.8,
            ),
            "male-heavy" => (
                Sex::Male,
                &[-0.3, 1.6, -1.2, 0.8, 0.4, -0.3, 0.2],
                3,
                2,
                1.5,
            ),
            "female-average" => (
                Sex::Female,
                &[0.8, 0.3, 0.4, -1.2, 0.0, 0.2, -0.3],
                1,
                1,
                1.0,
            ),
            "female-petite" => (
                Sex::Female,
                &[1.8, -0.5, 1.0, -1.0, 0.3, 0.0, 0.2],
                2,
                2,
                0.8,
            ),
            "female-curvy" => (
                Sex::Female,
                &[0.5, 1.3, -0.6, -1.4, -0.3, 0.4, 0.0],
                4,
                0,
                1.4,
            ),
            _ => return None,
        };
        Some(Self::with_detail(
            name.to_string(),
            sex,
            beta.to_vec(),
            SKIN_TONES[tone],
            HAIR[hair],
            detail,
            &mut Rng::new(name.len() as u64 * 7919, 1),
        ))
    }

    /// A random subject: sex, shape (within about 1.5 standard deviations), tone and detail
    /// drawn from `seed`.
    pub fn random(seed: u64) -> Self {
        let mut rng = Rng::new(seed, 2);
        let sex = if rng.unit() < 0.5 {
            Sex::Male
        } else {
            Sex::Female
        };
        let mut beta: Vec<f64> = (0..10).map(|_| 0.7 * rng.normal()).collect();
        beta[3] = match sex {
            Sex::Male => rng.uniform(0.5, 1.5),
            Sex::Female => rng.uniform(-1.5, -0.5),
        };
        let tone = SKIN_TONES[rng.below(SKIN_TONES.len())];
        let hair = HAIR[rng.below(HAIR.len())];
        let detail = rng.uniform(0.7, 1.5);
        Self::with_detail(
            format!("random-{seed}"),
            sex,
            beta,
            tone,
            hair,
            detail,
            &mut rng,
        )
    }

    /// Builds the bump list. Centres are placed from the mean model's landmarks and projected on
    /// the subject's surface when the subject is built.
    fn with_detail(
        name: String,
        sex: Sex,
        beta: Vec<f64>,
        skin_tone: [f64; 3],
        hair_colour: [f64; 3],
        detail: f64,
        rng: &mut Rng,
    ) -> Self {
        let mut bumps = Vec::new();
        let mut add = |name: &str, region: Region, centre: DVec3, radius: f64, amplitude: f64| {
            bumps.push(Bump {
                name: name.to_string(),
                region,
                region_name: region_name(region),
                centre,
                radius,
                amplitude,
            })
        };
        // Anchors are relative to landmarks (resolved in `Subject::new`): x, y relative to
        // the pelvis joint, z = +1 front / -1 back (projected onto the surface there).
        let j = |v: f64| v * (0.85 + 0.3 * detail.min(1.5) / 1.5);
        add(
            "belly",
            Region::Torso,
            DVec3::new(0.0, 0.03, 1.0),
            0.085,
            j(0.012) * detail,
        );
        add(
            "lower_back",
            Region::Torso,
            DVec3::new(0.0, 0.12, -1.0),
            0.07,
            -0.004,
        );
        for (side, x) in [("left", 1.0), ("right", -1.0)] {
            match sex {
                Sex::Female => add(
                    &format!("{side}_breast"),
                    Region::Torso,
                    DVec3::new(x * 0.085, 0.30, 1.0),
                    0.055,
                    0.018 + 0.006 * detail,
                ),
                Sex::Male => add(
                    &format!("{side}_pectoral"),
                    Region::Torso,
                    DVec3::new(x * 0.075, 0.33, 1.0),
                    0.06,
                    0.005 * detail,
                ),
            }
            add(
                &format!("{side}_buttock"),
                if x > 0.0 {
                    Region::LeftLeg
                } else {
                    Region::RightLeg
                },
                DVec3::new(x * 0.075, -0.07, -1.0),
                0.07,
                0.010 + 0.004 * detail,
            );
            add(
                &format!("{side}_cheek"),
                Region::Head,
                DVec3::new(x * 0.04, 0.645, 1.0),
                0.022,
                0.003,
            );
        }
        add(
            "nose",
            Region::Head,
            DVec3::new(0.0, 0.665, 1.0),
            0.012,
            0.004,
        );
        add(
            "chin",
            Region::Head,
            DVec3::new(0.0, 0.605, 1.0),
            0.018,
            0.003,
        );
        // A few random bumps and dents on torso and limbs (2 to 8 mm).
        let regions = [
            Region::Torso,
            Region::LeftArm,
            Region::RightArm,
            Region::LeftLeg,
            Region::RightLeg,
        ];
        for k in 0..6 {
            let region = regions[k % regions.len()];
            let centre = if region == Region::Torso {
                let z = if rng.unit() < 0.5 { 1.0 } else { -1.0 };
                DVec3::new(rng.uniform(-0.12, 0.12), rng.uniform(-0.02, 0.38), z)
            } else {
                // Limbs: fraction along the first bone, angle around it.
                DVec3::new(rng.uniform(0.2, 0.9), rng.uniform(-3.1, 3.1), 0.0)
            };
            let amp = rng.uniform(0.002, 0.008) * if rng.unit() < 0.3 { -1.0 } else { 1.0 };
            add("random", region, centre, rng.uniform(0.03, 0.06), amp);
        }
        let hair_volume = match sex {
            Sex::Male => 0.010,
            Sex::Female => 0.022,
        };
        Self {
            name,
            sex,
            beta,
            bumps,
            skin_tone,
            hair_colour,
            hair_volume,
        }
    }
}

/// The region's name in truth files.
pub fn region_name(region: Region) -> &'static str {
    match region {
        Region::Torso => "torso",
        Region::Head => "head",
        Region::LeftArm => "left_arm",
        Region::RightArm => "right_arm",
        Region::LeftLeg => "left_leg",
        Region::RightLeg => "right_leg",
    }
}

/// A subject built on a model: the ground-truth rest body `T_GT` and what garments need.
#[derive(Clone, Debug)]
pub struct Subject {
    /// The recipe (bump centres resolved to rest positions).
    pub spec: SubjectSpec,
    /// `T_GT`: the shape-space body plus the personal detail, rest pose (metres).
    pub rest: Vec<DVec3>,
    /// Rest joints `J(beta)`.
    pub joints: Vec<DVec3>,
    /// Per-vertex region weights.
    pub region_weights: Vec<[f32; 6]>,
    /// Landmarks of the rest body.
    pub landmarks: Landmarks,
    /// Per-vertex displacement length that the detail adds (metres), for reports.
    pub detail: Vec<f64>,
}

impl Subject {
    /// Builds `spec` on `model`: resolves the bump anchors to surface points of the shaped body
    /// and adds the displacements along its normals.
    pub fn new(model: &BodyModel, mut spec: SubjectSpec) -> Result<Self, SynthError> {
        if spec.beta.len() > model.n_shape() {
            spec.beta.truncate(model.n_shape());
        }
        if spec.beta.iter().any(|b| !b.is_finite()) {
            return Err(SynthError::Invalid(
                "subject shape coefficients must be finite".into(),
            ));
        }
        let shaped = shaped_vertices(model, &spec.beta);
        let joints = joints(model, &spec.beta);
        let normals = vertex_normals(&shaped, &model.data().triangles);
        let weights = region_weights(model);
        let landmarks = Landmarks::new(model, joints.clone(), &shaped);
        let pelvis = landmarks.pelvis();
        let height = landmarks.head_top - landmarks.sole;
        let scale = height / 1.69;
        for bump in &mut spec.bumps {
            bump.centre = anchor(bump, &shaped, &weights, &normals, pelvis, scale, &landmarks);
        }
        let mut detail = vec![0.0; shaped.len()];
        let rest: Vec<DVec3> = shaped
            .iter()
            .enumerate()
            .map(|(i, &p)| {
                let mut d = 0.0;
                for b in &spec.bumps {
                    let w = weights[i][b.region as usize] as f64;
                    if w <= 0.0 {
                        continue;
                    }
                    let r2 = (p - b.centre).length_squared() / (2.0 * b.radius * b.radius);
                    if r2 < 12.0 {
                        d += w * b.amplitude * dm::exp(-r2);
                    }
                }
                detail[i] = d;
                p + normals[i] * d
            })
            .collect();
        Ok(Self {
            spec,
            rest,
            joints,
            region_weights: weights,
            landmarks,
            detail,
        })
    }
}

/// Resolves a bump's anchor to a surface vertex of its region. Surface anchors are (x, y relative
/// to the pelvis, scaled by height; z = +1 front or -1 back): the frontmost (or backmost) vertex
/// near that x, y. Limb anchors are (fraction along the limb's first bone, angle around it from
/// the front, 0): the vertex nearest that bone point whose normal faces that way.
fn anchor(
    bump: &Bump,
    shaped: &[DVec3],
    weights: &[[f32; 6]],
    normals: &[DVec3],
    pelvis: DVec3,
    scale: f64,
    landmarks: &Landmarks,
) -> DVec3 {
    let a = bump.centre;
    let limb = a.z == 0.0;
    let (bone_point, facing_dir) = if limb {
        let root = landmarks.chain_joint(bump.region, 0);
        let next = landmarks.chain_joint(bump.region, 1);
        let axis = (next - root).normalize_or(DVec3::NEG_Y);
        let e1 = (DVec3::Z - axis * axis.z).normalize_or(DVec3::X);
        let e2 = axis.cross(e1);
        (
            root + (next - root) * a.x,
            e1 * dm::cos(a.y) + e2 * dm::sin(a.y),
        )
    } else {
        (DVec3::ZERO, DVec3::Z * a.z.signum())
    };
    let target = DVec3::new(pelvis.x + a.x * scale, pelvis.y + a.y * scale, 0.0);
    let mut best: Option<(f64, usize)> = None;
    for (i, p) in shaped.iter().enumerate() {
        if weights[i][bump.region as usize] < 0.6 || normals[i].dot(facing_dir) < 0.3 {
            continue;
        }
        let score = if limb {
            (*p - bone_point).length_squared() - 0.02 * normals[i].dot(facing_dir)
        } else {
            (p.x - target.x).powi(2) + (p.y - target.y).powi(2) - 0.01 * p.z * a.z.signum()
        };
        if best.is_none_or(|(s, _)| score < s) {
            best = Some((score, i));
        }
    }
    best.map_or(a, |(_, i)| shaped[i])
}
