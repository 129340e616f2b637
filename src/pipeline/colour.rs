//! The colour segmenter (section 4: "scans with colour are split into skin and cloth"): the
//! pipeline's [`Segmenter`] backed by [`crate::segment::segment_sequence`] (CIELAB mixtures
//! learned from the face and hands, an MRF over the alignment surface and over time; see
//! `docs/segmentation.md`). Sequences without colour, or whose face and hands show too few
//! points to learn skin from, come back all cloth with the reason in the mode.

use super::segmentation::{SegmentFrame, Segmenter, SequenceLabels};
use crate::fit::PointLabel;
use crate::model::BodyModel;
use crate::segment::{
    segment_sequence, AllClothReason, Colours, FrameColours, Label, SegmentMode, SegmentOptions,
};
use glam::DVec3;

/// Skin/cloth labels from colour, with the segmentation's settings.
#[derive(Clone, Debug, Default)]
pub struct ColourSegmenter {
    /// The segmentation's settings.
    pub options: SegmentOptions,
}

impl Segmenter for ColourSegmenter {
    fn segment(
        &mut self,
        model: &BodyModel,
        frames: &[SegmentFrame],
    ) -> Result<SequenceLabels, String> {
        let colours: Vec<FrameColours> = frames
            .iter()
            .map(|f| FrameColours {
                points: f.points,
                colours: f.colours.map(Colours::Rgba),
            })
            .collect();
        let alignments: Vec<&[DVec3]> = frames.iter().map(|f| f.alignment).collect();
        let s = segment_sequence(&colours, &alignments, model, &self.options)
            .map_err(|e| format!("skin/cloth segmentation: {e}"))?;
        let convert = |labels: &[Label]| -> Vec<PointLabel> {
            labels
                .iter()
                .map(|&l| match l {
                    Label::Skin => PointLabel::Skin,
                    Label::Cloth => PointLabel::Cloth,
                })
                .collect()
        };
        let mode = match s.mode {
            SegmentMode::Colour => "colour".to_string(),
            SegmentMode::AllCloth(AllClothReason::Requested) => "all-cloth (requested)".into(),
            SegmentMode::AllCloth(AllClothReason::NoColour) => "all-cloth (no colour)".into(),
            SegmentMode::AllCloth(AllClothReason::NoSkinSeeds) => {
                "all-cloth (too few face and hand points to learn skin colour)".into()
            }
        };
        Ok(SequenceLabels {
            points: s.point_labels.iter().map(|l| convert(l)).collect(),
            vertices: s.vertex_labels.iter().map(|l| convert(l)).collect(),
            mode,
        })
    }
}
