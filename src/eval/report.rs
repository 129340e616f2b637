//! The evaluation report: per frame and averaged registration error (Table 1 of the paper), the
//! fusion shape's error in the canonical pose, and the joint error; as a table and as JSON.

use super::metric::ErrorStats;
use super::regions::RegionStats;
use serde::Serialize;
use std::fmt::Write;

/// One evaluated mesh (a frame's detailed body, or the fusion shape).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrameReport {
    /// Frame stem (or `fusion_shape`).
    pub name: String,
    /// Registration error statistics over the ground-truth vertices (mm).
    pub error_mm: ErrorStats,
    /// Mean joint position error (mm), where the result has joints.
    pub joint_error_mm: Option<f64>,
}

/// The whole evaluation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EvalReport {
    /// Unit of every figure (`mm`).
    pub units: String,
    /// Per frame, in sequence order.
    pub frames: Vec<FrameReport>,
    /// Mean of the per-frame RMS errors (the paper's per-sequence figure).
    pub mean_rms_mm: f64,
    /// RMS over every ground-truth vertex of every frame.
    pub pooled_rms_mm: f64,
    /// Mean of the per-frame joint errors, where available.
    pub mean_joint_error_mm: Option<f64>,
    /// The fusion shape against `T_GT`, both in the canonical pose, if the result has one.
    pub fusion_shape: Option<FrameReport>,
    /// How the ground truth was posed to each result frame.
    pub posing: String,
    /// Ground-truth frames left out of the averages, each with why (e.g. outside the fit's
    /// frames, or skipped by it).
    pub left_out: Vec<String>,
    /// The frames' error per body region, pooled over the frames (empty when the ground truth
    /// has no regions).
    pub regions: Vec<RegionStats>,
    /// The fusion shape's error per body region (canonical pose; empty without either).
    pub fusion_shape_regions: Vec<RegionStats>,
}

impl EvalReport {
    /// Builds the averages from per-frame reports (independent of the frames' order).
    pub fn new(frames: Vec<FrameReport>, fusion_shape: Option<FrameReport>, posing: &str) -> Self {
        let n = frames.len().max(1) as f64;
        let mean_rms_mm = frames.iter().map(|f| f.error_mm.rms).sum::<f64>() / n;
        let count: usize = frames.iter().map(|f| f.error_mm.count).sum();
        let pooled = frames
            .iter()
            .map(|f| f.error_mm.rms * f.error_mm.rms * f.error_mm.count as f64)
            .sum::<f64>();
        let pooled_rms_mm = if count > 0 {
            (pooled / count as f64).sqrt()
        } else {
            0.0
        };
        let joints: Vec<f64> = frames.iter().filter_map(|f| f.joint_error_mm).collect();
        let mean_joint_error_mm =
            (!joints.is_empty()).then(|| joints.iter().sum::<f64>() / joints.len() as f64);
        Self {
            units: "mm".into(),
            frames,
            mean_rms_mm,
            pooled_rms_mm,
            mean_joint_error_mm,
            fusion_shape,
            posing: posing.into(),
            left_out: Vec::new(),
            regions: Vec::new(),
            fusion_shape_regions: Vec::new(),
        }
    }

    /// The report naming the ground-truth frames it leaves out.
    pub fn with_left_out(mut self, left_out: Vec<String>) -> Self {
        self.left_out = left_out;
        self
    }

    /// The report with the error per body region of the frames and of the fusion shape.
    pub fn with_regions(
        mut self,
        frames: Vec<RegionStats>,
        fusion_shape: Vec<RegionStats>,
    ) -> Self {
        self.regions = frames;
        self.fusion_shape_regions = fusion_shape;
        self
    }

    /// The report as a text table.
    pub fn table(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{:<40} {:>9} {:>9} {:>9} {:>9} {:>10}",
            "frame", "RMS mm", "mean mm", "median", "max mm", "joints mm"
        );
        let row = |s: &mut String, f: &FrameReport| {
            let e = &f.error_mm;
            let j = f
                .joint_error_mm
                .map_or("-".to_string(), |j| format!("{j:.2}"));
            let _ = writeln!(
                s,
                "{:<40} {:>9.2} {:>9.2} {:>9.2} {:>9.2} {:>10}",
                f.name, e.rms, e.mean, e.median, e.max, j
            );
        };
        for f in &self.frames {
            row(&mut s, f);
        }
        let j = self
            .mean_joint_error_mm
            .map_or("-".to_string(), |j| format!("{j:.2}"));
        let _ = writeln!(
            s,
            "{:<40} {:>9.2} {:>9} {:>9} {:>9} {:>10}",
            format!("average of {} frames", self.frames.len()),
            self.mean_rms_mm,
            "",
            "",
            "",
            j
        );
        let _ = writeln!(
            s,
            "{:<40} {:>9.2}",
            "pooled over all vertices", self.pooled_rms_mm
        );
        if let Some(f) = &self.fusion_shape {
            row(&mut s, f);
        }
        if !self.regions.is_empty() {
            self.region_table(&mut s);
        }
        if !self.left_out.is_empty() {
            let _ = writeln!(
                s,
                "left out ({} ground-truth frames): {}",
                self.left_out.len(),
                self.left_out.join(", ")
            );
        }
        s
    }

    /// The per-region section: RMS and mean signed offset of the frames, and of the fusion shape.
    fn region_table(&self, s: &mut String) {
        let _ = writeln!(
            s,
            "by region (offset > 0: the body stands outside the truth)\n{:<12} {:>8} {:>9} {:>10} {:>11} {:>14}",
            "region", "vertices", "RMS mm", "offset mm", "fusion RMS", "fusion offset"
        );
        for r in &self.regions {
            let fusion = self
                .fusion_shape_regions
                .iter()
                .find(|f| f.region == r.region);
            let (f_rms, f_offset) = fusion.map_or(("-".to_string(), "-".to_string()), |f| {
                (
                    format!("{:.2}", f.rms_mm),
                    format!("{:+.2}", f.mean_offset_mm),
                )
            });
            let _ = writeln!(
                s,
                "{:<12} {:>8} {:>9.2} {:>+10.2} {:>11} {:>14}",
                r.region.name(),
                r.vertices,
                r.rms_mm,
                r.mean_offset_mm,
                f_rms,
                f_offset
            );
        }
    }
}
