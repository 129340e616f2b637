//! The entry point: [`segment_sequence`] labels every scan point of a sequence skin or cloth
//! from its colour (section 4: "scans with colour are split into skin and cloth"), with labels
//! smoothed over the alignment surface and over time; without colour everything is cloth.

use super::appearance::{AppearanceModel, AppearanceOptions};
use super::attach::{attach_sequence, Attachment, UNATTACHED};
use super::colour_space::srgb_to_lab;
use super::colour_table::ColourTable;
use super::error::SegmentError;
use super::input::FrameColours;
use super::label::{cloth_indices, Label};
use super::mrf::{solve_labels, vertex_evidence, MrfWeights};
use super::propagate::{point_labels, PointOverride};
use super::samples::{every_nth, sample_points, seed_points};
use super::seeds::skin_seed_vertices;
use crate::geometry::{GeometryError, MeshTopology, TriMesh};
use crate::model::BodyModel;
use glam::DVec3;

/// Fewest seed points (face and hands) needed to learn a skin colour.
const MIN_SEED_POINTS: usize = 30;

/// Parameters of the segmentation (defaults documented in `docs/segmentation.md`).
#[derive(Clone, Debug, PartialEq)]
pub struct SegmentOptions {
    /// Label everything cloth (the paper's all-cloth mode) without looking at colour.
    pub all_cloth: bool,
    /// The colour models.
    pub appearance: AppearanceOptions,
    /// The MRF's pairwise weights.
    pub mrf: MrfWeights,
    /// Points farther than this from the alignment's surface stay unattached (metres): they
    /// take no part in learning or voting, and are cloth unless their own colour is sure they
    /// are skin (`point_override.to_skin`).
    pub max_attach_distance: f64,
    /// Seed points (on face and hand vertices) must lie this close to the surface (metres),
    /// which keeps stray points and hair out of the skin model.
    pub max_seed_distance: f64,
    /// Points farther than this from the surface (metres) are cloth unless their own colour is
    /// sure they are skin (`point_override.to_skin`): skin lies on an alignment that follows the
    /// body (stray points in the air, the floor, loose cloth do not), so a vertex's label says
    /// nothing that far off, where only an alignment that lost a part of the body leaves skin.
    pub max_skin_distance: f64,
    /// Points less than this above the alignment's lowest point (metres, +Y up) are the floor:
    /// unattached and cloth, so they neither vote on the feet's labels nor turn skin there.
    /// `None` keeps them.
    pub floor_margin: Option<f64>,
    /// Most colour samples (over the whole sequence) used to learn the colour models.
    pub max_samples: usize,
    /// A point's log-odds enters its vertex's evidence clamped to +- this (nats), so a few
    /// odd colours cannot outvote a vertex.
    pub evidence_clamp: f64,
    /// When a point's own colour overrides its vertex's label.
    pub point_override: PointOverride,
    /// Times the colour models are refitted from the MRF's labels (and the MRF solved again).
    pub refit_rounds: usize,
}

impl Default for SegmentOptions {
    fn default() -> Self {
        Self {
            all_cloth: false,
            appearance: AppearanceOptions::default(),
            mrf: MrfWeights::default(),
            max_attach_distance: 0.10,
            max_seed_distance: 0.02,
            max_skin_distance: 0.03,
            floor_margin: Some(0.005),
            max_samples: 40_000,
            evidence_clamp: 6.0,
            point_override: PointOverride::default(),
            refit_rounds: 0,
        }
    }
}

/// Why a segmentation labelled everything cloth.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AllClothReason {
    /// [`SegmentOptions::all_cloth`] was set.
    Requested,
    /// No frame has colours.
    NoColour,
    /// Too few points lie on the face and hands to learn a skin colour.
    NoSkinSeeds,
}

/// How the labels were obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SegmentMode {
    /// From colour: appearance models and the MRF.
    Colour,
    /// Everything cloth.
    AllCloth(AllClothReason),
}

/// Labels of a sequence.
#[derive(Clone, Debug)]
pub struct Segmentation {
    /// Per frame, the label of every scan point (in the frame's point order).
    pub point_labels: Vec<Vec<Label>>,
    /// Per frame, the label of every alignment vertex (the body model's vertex order); the
    /// fusion scan's point `(k, v)` (vertex v of unposed alignment k) has label
    /// `vertex_labels[k][v]`.
    pub vertex_labels: Vec<Vec<Label>>,
    /// Per frame and vertex, the probability of its label given its neighbours' (0.5 to 1; 1
    /// in all-cloth mode).
    pub vertex_confidence: Vec<Vec<f32>>,
    /// Per frame, the alignment vertex each point is attached to (the heaviest corner of the
    /// closest triangle), or [`UNATTACHED`]; empty per frame when everything is cloth because
    /// of the options or the missing colours (nothing to carry).
    pub point_vertices: Vec<Vec<u32>>,
    /// Colour or all-cloth.
    pub mode: SegmentMode,
    /// The learned colour models (colour mode only).
    pub appearance: Option<AppearanceModel>,
    /// The MRF's minimum energy (nats; 0 in all-cloth mode).
    pub energy: f64,
}

impl Segmentation {
    /// The cloth vertices of frame `k`'s alignment: the sources of the geodesic distance behind
    /// the skin weight g (Eq. 3, Fig. 3 b). Empty for a frame that does not exist.
    pub fn cloth_vertices(&self, k: usize) -> Vec<u32> {
        self.vertex_labels
            .get(k)
            .map_or_else(Vec::new, |l| cloth_indices(l))
    }

    /// Labels of the fusion scan's points, frame after frame (`vertex_labels` concatenated).
    pub fn fusion_labels(&self) -> Vec<Label> {
        self.vertex_labels.concat()
    }

    /// Whether everything is cloth because of [`SegmentMode::AllCloth`].
    pub fn is_all_cloth(&self) -> bool {
        matches!(self.mode, SegmentMode::AllCloth(_))
    }
}

/// Labels every point of every frame skin or cloth.
///
/// `frames[k]` is scan k with its colours; `alignments[k]` the alignment of frame k (the body
/// model's topology, same frame and units as the points, metres). Without colour in any frame,
/// or with `options.all_cloth`, every point is cloth ([`SegmentMode::AllCloth`]); so it is when
/// the face and hands show too few points to learn skin from. Frames without colours in a
/// coloured sequence take their labels from the neighbouring frames (the MRF's temporal terms).
/// Frames may be empty. Errors: no frames, counts that do not match, non-finite alignments,
/// options out of range.
pub fn segment_sequence(
    frames: &[FrameColours],
    alignments: &[&[DVec3]],
    model: &BodyModel,
    options: &SegmentOptions,
) -> Result<Segmentation, SegmentError> {
    validate(frames, alignments, model, options)?;
    if options.all_cloth {
        return Ok(all_cloth(frames, None, model, AllClothReason::Requested));
    }
    if frames.iter().all(|f| f.colours.is_none()) {
        return Ok(all_cloth(frames, None, model, AllClothReason::NoColour));
    }
    let points: Vec<&[DVec3]> = frames.iter().map(|f| f.points).collect();
    let attachments = attach_sequence(
        &points,
        alignments,
        &model.data().triangles,
        options.max_attach_distance,
        options.floor_margin,
    )?;
    let table = ColourTable::new(frames, &attachments);
    let reason = if table.is_empty() {
        AllClothReason::NoColour
    } else {
        match segment_by_colour(frames, &attachments, &table, model, options)? {
            Some(segmentation) => return Ok(segmentation),
            None => AllClothReason::NoSkinSeeds,
        }
    };
    Ok(all_cloth(frames, Some(attachments), model, reason))
}

/// The colour path: appearance models from the seeds and samples, then MRF rounds (with
/// refits in between). `None` when no skin model can be learned.
fn segment_by_colour(
    frames: &[FrameColours],
    attachments: &[Attachment],
    table: &ColourTable,
    model: &BodyModel,
    options: &SegmentOptions,
) -> Result<Option<Segmentation>, SegmentError> {
    let seed_at = seed_points(
        &skin_seed_vertices(model),
        attachments,
        table,
        options.max_seed_distance,
        MIN_SEED_POINTS,
    );
    if seed_at.len() < MIN_SEED_POINTS {
        return Ok(None);
    }
    let seeds = table.weighted(every_nth(seed_at, options.max_samples / 2));
    let sample_at = sample_points(table, options.max_samples);
    let samples = table.weighted(sample_at.iter().copied());
    let Some(mut appearance) = AppearanceModel::learn(&seeds, &samples, &options.appearance) else {
        return Ok(None);
    };
    let edges = mesh_edges(model)?;
    let n = model.n_vertices();
    let far = far_colours(frames, attachments);
    for round in 0.. {
        let odds: Vec<f32> = table
            .lab()
            .iter()
            .map(|&lab| appearance.log_odds(lab) as f32)
            .collect();
        let log_odds: Vec<Vec<f32>> = (0..attachments.len())
            .map(|k| {
                let mut point_odds = table.per_point(&odds, k, f32::NAN);
                for &(i, lab) in &far[k] {
                    point_odds[i] = appearance.log_odds(lab) as f32;
                }
                point_odds
            })
            .collect();
        let evidence: Vec<Vec<Option<f64>>> = attachments
            .iter()
            .zip(&log_odds)
            .map(|(a, lo)| vertex_evidence(&a.vertex, lo, n, options.evidence_clamp))
            .collect();
        let solution = solve_labels(&evidence, &edges, n, &options.mrf);
        let point_labels: Vec<Vec<Label>> = attachments
            .iter()
            .zip(&solution.labels)
            .zip(&log_odds)
            .map(|((a, vertex_labels), lo)| {
                point_labels(
                    a,
                    vertex_labels,
                    Some(lo),
                    options.point_override,
                    options.max_skin_distance,
                )
            })
            .collect();
        if round >= options.refit_rounds {
            return Ok(Some(Segmentation {
                point_labels,
                vertex_labels: solution.labels,
                vertex_confidence: solution.confidence,
                point_vertices: attachments.iter().map(|a| a.vertex.clone()).collect(),
                mode: SegmentMode::Colour,
                appearance: Some(appearance),
                energy: solution.energy,
            }));
        }
        let with = |skin: bool| {
            table.weighted(
                sample_at
                    .iter()
                    .copied()
                    .filter(|&(k, i)| point_labels[k][i].is_skin() == skin),
            )
        };
        appearance.refit(&with(true), &with(false), &options.appearance);
    }
    unreachable!("the last round returns")
}

/// Per frame, the CIELAB colours of the points left unattached for their distance (not the
/// floor's), by point index: outside the colour table, since they neither teach the colour
/// models nor vote, but their own colour may still make them skin ([`point_labels`]).
fn far_colours(frames: &[FrameColours], attachments: &[Attachment]) -> Vec<Vec<(usize, DVec3)>> {
    frames
        .iter()
        .zip(attachments)
        .map(|(frame, a)| {
            let Some(colours) = frame.colours else {
                return Vec::new();
            };
            (0..a.vertex.len().min(colours.len()))
                .filter(|&i| a.vertex[i] == UNATTACHED && a.distance[i].is_finite())
                .map(|i| (i, srgb_to_lab(colours.rgb(i))))
                .collect()
        })
        .collect()
}

/// Checks counts and options.
fn validate(
    frames: &[FrameColours],
    alignments: &[&[DVec3]],
    model: &BodyModel,
    options: &SegmentOptions,
) -> Result<(), SegmentError> {
    if frames.is_empty() {
        return Err(SegmentError::NoFrames);
    }
    if alignments.len() != frames.len() {
        return Err(SegmentError::AlignmentCount {
            frames: frames.len(),
            alignments: alignments.len(),
        });
    }
    for (k, (f, a)) in frames.iter().zip(alignments).enumerate() {
        if a.len() != model.n_vertices() {
            return Err(SegmentError::AlignmentSize {
                frame: k,
                expected: model.n_vertices(),
                got: a.len(),
            });
        }
        if let Some(vertex) = a.iter().position(|p| !p.is_finite()) {
            return Err(SegmentError::Alignment {
                frame: k,
                source: GeometryError::NonFiniteVertex { vertex },
            });
        }
        if let Some(c) = f.colours.filter(|c| c.len() != f.points.len()) {
            return Err(SegmentError::ColourCount {
                frame: k,
                points: f.points.len(),
                colours: c.len(),
            });
        }
    }
    let non_negative = [
        ("mrf.smoothness", options.mrf.smoothness),
        ("mrf.temporal", options.mrf.temporal),
        ("mrf.unobserved_bias", options.mrf.unobserved_bias),
        ("evidence_clamp", options.evidence_clamp),
        ("point_override.to_skin", options.point_override.to_skin),
        ("point_override.to_cloth", options.point_override.to_cloth),
        ("appearance.min_variance", options.appearance.min_variance),
    ];
    for (name, value) in non_negative {
        if !(value.is_finite() && value >= 0.0) {
            return Err(SegmentError::Option(format!(
                "{name} must be finite and non-negative, got {value}"
            )));
        }
    }
    for (name, value) in [
        ("max_attach_distance", options.max_attach_distance),
        ("max_seed_distance", options.max_seed_distance),
        ("max_skin_distance", options.max_skin_distance),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(SegmentError::Option(format!(
                "{name} must be positive, got {value}"
            )));
        }
    }
    if options.floor_margin.is_some_and(|m| !m.is_finite()) {
        return Err(SegmentError::Option("floor_margin must be finite".into()));
    }
    let a = &options.appearance;
    if a.skin_components == 0 || a.cloth_components == 0 {
        return Err(SegmentError::Option(
            "the colour mixtures need at least one component each".into(),
        ));
    }
    if options.max_samples < 2 * MIN_SEED_POINTS {
        return Err(SegmentError::Option(format!(
            "max_samples must be at least {}, got {}",
            2 * MIN_SEED_POINTS,
            options.max_samples
        )));
    }
    if !(0.0..=1.0).contains(&a.cloth_quantile) {
        return Err(SegmentError::Option(format!(
            "appearance.cloth_quantile must be in [0, 1], got {}",
            a.cloth_quantile
        )));
    }
    Ok(())
}

/// The all-cloth result (with the attachments when they were computed).
fn all_cloth(
    frames: &[FrameColours],
    attachments: Option<Vec<Attachment>>,
    model: &BodyModel,
    reason: AllClothReason,
) -> Segmentation {
    let n = model.n_vertices();
    let point_vertices = match attachments {
        Some(a) => a.into_iter().map(|a| a.vertex).collect(),
        None => vec![Vec::new(); frames.len()],
    };
    Segmentation {
        point_labels: frames
            .iter()
            .map(|f| vec![Label::Cloth; f.points.len()])
            .collect(),
        vertex_labels: vec![vec![Label::Cloth; n]; frames.len()],
        vertex_confidence: vec![vec![1.0; n]; frames.len()],
        point_vertices,
        mode: SegmentMode::AllCloth(reason),
        appearance: None,
        energy: 0.0,
    }
}

/// The body model's undirected mesh edges.
fn mesh_edges(model: &BodyModel) -> Result<Vec<[u32; 2]>, SegmentError> {
    let d = model.data();
    let mesh =
        TriMesh::new(d.template.clone(), d.triangles.clone()).map_err(SegmentError::ModelMesh)?;
    Ok(MeshTopology::new(&mesh).edges().to_vec())
}
