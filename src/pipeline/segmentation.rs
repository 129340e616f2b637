//! The segmentation step (section 4): skin/cloth labels for every scan point and every alignment
//! vertex, from a [`Segmenter`] hook that sees the scans, their colours and the posed cloth
//! alignments. Without colour, or when asked (`--all-cloth`), every point is cloth (the paper's
//! all-cloth mode, section 6.2). The fusion scan's labels are the alignment vertices' labels.

use super::colour::ColourSegmenter;
use crate::fit::skin_weight::{
    alignment_cloth_vertices, propagate_skin_weights, vertex_skin_weights, SkinWeightOptions,
};
use crate::fit::{FitError, FitScan, PointLabel};
use crate::geometry::{MeshTopology, TriMesh};
use crate::model::BodyModel;
use glam::DVec3;

/// One aligned frame as a segmenter sees it (internal frame: metres, +Y up).
#[derive(Clone, Copy, Debug)]
pub struct SegmentFrame<'a> {
    /// Position in the whole input sequence.
    pub index: usize,
    /// The file's name.
    pub name: &'a str,
    /// Scan points, in the file's vertex order.
    pub points: &'a [DVec3],
    /// Their colours, if the file has them.
    pub colours: Option<&'a [[u8; 4]]>,
    /// The posed cloth alignment (the model's vertex order).
    pub alignment: &'a [DVec3],
}

/// Labels of a sequence: per frame (in the order given), per point and per alignment vertex.
#[derive(Clone, Debug, PartialEq)]
pub struct SequenceLabels {
    /// Per frame, the label of every scan point.
    pub points: Vec<Vec<PointLabel>>,
    /// Per frame, the label of every alignment vertex.
    pub vertices: Vec<Vec<PointLabel>>,
    /// How they were obtained, for reports (e.g. `all-cloth (no colour)`).
    pub mode: String,
}

impl SequenceLabels {
    /// Every point and vertex cloth.
    pub fn all_cloth(model: &BodyModel, frames: &[SegmentFrame], mode: &str) -> Self {
        Self {
            points: frames
                .iter()
                .map(|f| vec![PointLabel::Cloth; f.points.len()])
                .collect(),
            vertices: frames
                .iter()
                .map(|_| vec![PointLabel::Cloth; model.n_vertices()])
                .collect(),
            mode: mode.to_string(),
        }
    }

    /// Whether no point is skin.
    pub fn is_all_cloth(&self) -> bool {
        self.points
            .iter()
            .flatten()
            .all(|&l| l == PointLabel::Cloth)
    }

    /// The fraction of scan points labelled skin.
    pub fn skin_fraction(&self) -> f64 {
        let n: usize = self.points.iter().map(Vec::len).sum();
        let skin = self
            .points
            .iter()
            .flatten()
            .filter(|&&l| l == PointLabel::Skin)
            .count();
        skin as f64 / n.max(1) as f64
    }

    /// Checks the counts against the frames and the model.
    pub fn check(&self, model: &BodyModel, frames: &[SegmentFrame]) -> Result<(), String> {
        if self.points.len() != frames.len() || self.vertices.len() != frames.len() {
            return Err(format!(
                "labels for {} / {} frames, {} expected",
                self.points.len(),
                self.vertices.len(),
                frames.len()
            ));
        }
        for (k, f) in frames.iter().enumerate() {
            if self.points[k].len() != f.points.len() {
                return Err(format!(
                    "{}: {} point labels for {} points",
                    f.name,
                    self.points[k].len(),
                    f.points.len()
                ));
            }
            if self.vertices[k].len() != model.n_vertices() {
                return Err(format!(
                    "{}: {} vertex labels for {} vertices",
                    f.name,
                    self.vertices[k].len(),
                    model.n_vertices()
                ));
            }
        }
        Ok(())
    }
}

/// Labels a sequence's points and alignment vertices skin or cloth (section 4). Implemented by
/// the colour segmentation, by [`AllCloth`] and by [`ProvidedLabels`].
pub trait Segmenter {
    /// The labels of `frames` (the aligned frames, in sequence order).
    fn segment(
        &mut self,
        model: &BodyModel,
        frames: &[SegmentFrame],
    ) -> Result<SequenceLabels, String>;
}

/// Every point cloth (the paper's all-cloth mode).
#[derive(Clone, Debug)]
pub struct AllCloth {
    /// Why, for reports (`requested`, `no colour`, ...).
    pub reason: String,
}

impl Segmenter for AllCloth {
    fn segment(
        &mut self,
        model: &BodyModel,
        frames: &[SegmentFrame],
    ) -> Result<SequenceLabels, String> {
        Ok(SequenceLabels::all_cloth(
            model,
            frames,
            &format!("all-cloth ({})", self.reason),
        ))
    }
}

/// Labels given by the caller per point (e.g. a synthetic sequence's ground truth), keyed by the
/// frame's position in the input sequence; alignment vertices take the label of their nearest
/// scan point (as Fig. 3a labels the alignment). Frames without labels are all cloth.
#[derive(Clone, Debug, Default)]
pub struct ProvidedLabels {
    /// `(sequence position, one label per point)`.
    pub frames: Vec<(usize, Vec<PointLabel>)>,
    /// How they were made, for reports (e.g. `ground-truth labels`).
    pub mode: String,
}

impl Segmenter for ProvidedLabels {
    fn segment(
        &mut self,
        _model: &BodyModel,
        frames: &[SegmentFrame],
    ) -> Result<SequenceLabels, String> {
        let mut out = SequenceLabels {
            points: Vec::with_capacity(frames.len()),
            vertices: Vec::with_capacity(frames.len()),
            mode: self.mode.clone(),
        };
        for f in frames {
            let labels = match self.frames.iter().find(|(i, _)| *i == f.index) {
                Some((_, l)) if l.len() == f.points.len() => l.clone(),
                Some((_, l)) => {
                    return Err(format!(
                        "{}: {} labels for {} points",
                        f.name,
                        l.len(),
                        f.points.len()
                    ))
                }
                None => vec![PointLabel::Cloth; f.points.len()],
            };
            out.vertices
                .push(vertex_labels(f.alignment, f.points, &labels)?);
            out.points.push(labels);
        }
        Ok(out)
    }
}

/// Each alignment vertex's label: that of its nearest scan point.
pub fn vertex_labels(
    alignment: &[DVec3],
    points: &[DVec3],
    labels: &[PointLabel],
) -> Result<Vec<PointLabel>, String> {
    let scan = FitScan::new(points, Some(labels)).map_err(|e| e.to_string())?;
    let cloth = alignment_cloth_vertices(alignment, &scan).map_err(|e| e.to_string())?;
    Ok(cloth
        .into_iter()
        .map(|c| {
            if c {
                PointLabel::Cloth
            } else {
                PointLabel::Skin
            }
        })
        .collect())
}

/// g (Eq. 3, Fig. 3) of every skin point of `scan`: the logistic of the geodesic distance, over
/// the posed alignment `alignment`, from the frame's cloth vertices (`vertex_labels`, as the
/// segmentation labelled them), propagated to the points by nearest vertex.
pub fn set_skin_weights(
    scan: &mut FitScan,
    alignment: &TriMesh,
    vertex_labels: &[PointLabel],
    options: &SkinWeightOptions,
) -> Result<(), FitError> {
    let skin = scan.skin_count();
    if skin == 0 {
        return Ok(());
    }
    let cloth: Vec<bool> = vertex_labels
        .iter()
        .map(|&l| l == PointLabel::Cloth)
        .collect();
    if cloth.len() != alignment.positions().len() {
        return Err(FitError::Invalid(format!(
            "{} vertex labels for an alignment of {} vertices",
            cloth.len(),
            alignment.positions().len()
        )));
    }
    if !cloth.iter().any(|&c| c) {
        // No cloth anywhere: g = 1 (the geodesic distance to cloth is infinite).
        return scan.set_skin_weights(vec![1.0; skin]);
    }
    let topology = MeshTopology::new(alignment);
    let g = vertex_skin_weights(alignment, &topology, &cloth, options)?;
    propagate_skin_weights(scan, alignment.positions(), &g)
}

/// The segmenter [`super::fit_sequence`] uses: every point cloth when asked; otherwise the
/// colour segmentation ([`ColourSegmenter`]), itself all cloth when no frame has colour.
pub fn default_segmenter(all_cloth: bool) -> Box<dyn Segmenter> {
    if all_cloth {
        Box::new(AllCloth {
            reason: "requested".into(),
        })
    } else {
        Box::new(ColourSegmenter::default())
    }
}
