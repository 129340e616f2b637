//! Accuracy of a skin/cloth segmentation against ground-truth point labels, in the synthetic
//! data's codes (0 skin, 1 cloth, 2 floor, 3 outlier: `gt/<stem>.labels.bin`). Floor and
//! outlier points are expected to come out as cloth (the segmentation's convention).

use crate::segment::Label;

/// Ground-truth codes of the label files.
const SKIN: u8 = 0;
const CLOTH: u8 = 1;
const FLOOR: u8 = 2;

/// Counts of predicted against true labels; add frames together with [`SegmentationScore::add`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SegmentationScore {
    /// True skin labelled skin.
    pub skin_as_skin: usize,
    /// True skin labelled cloth.
    pub skin_as_cloth: usize,
    /// True cloth labelled skin.
    pub cloth_as_skin: usize,
    /// True cloth labelled cloth.
    pub cloth_as_cloth: usize,
    /// Floor points labelled skin.
    pub floor_as_skin: usize,
    /// Floor points.
    pub floor: usize,
    /// Outliers labelled skin.
    pub outliers_as_skin: usize,
    /// Outliers.
    pub outliers: usize,
}

impl SegmentationScore {
    /// Scores `predicted` against `truth` (same order; extra entries of either are ignored).
    pub fn of(predicted: &[Label], truth: &[u8]) -> Self {
        let mut s = Self::default();
        for (&p, &t) in predicted.iter().zip(truth) {
            let skin = p.is_skin();
            match t {
                SKIN if skin => s.skin_as_skin += 1,
                SKIN => s.skin_as_cloth += 1,
                CLOTH if skin => s.cloth_as_skin += 1,
                CLOTH => s.cloth_as_cloth += 1,
                FLOOR => {
                    s.floor += 1;
                    s.floor_as_skin += skin as usize;
                }
                _ => {
                    s.outliers += 1;
                    s.outliers_as_skin += skin as usize;
                }
            }
        }
        s
    }

    /// Adds another frame's counts.
    pub fn add(&mut self, other: &Self) {
        self.skin_as_skin += other.skin_as_skin;
        self.skin_as_cloth += other.skin_as_cloth;
        self.cloth_as_skin += other.cloth_as_skin;
        self.cloth_as_cloth += other.cloth_as_cloth;
        self.floor_as_skin += other.floor_as_skin;
        self.floor += other.floor;
        self.outliers_as_skin += other.outliers_as_skin;
        self.outliers += other.outliers;
    }

    /// Fraction of the true skin and cloth points labelled correctly.
    pub fn accuracy(&self) -> f64 {
        let right = self.skin_as_skin + self.cloth_as_cloth;
        ratio(right, right + self.skin_as_cloth + self.cloth_as_skin)
    }

    /// Fraction of all points labelled correctly, floor and outliers counting as right when
    /// labelled cloth.
    pub fn accuracy_all(&self) -> f64 {
        let wrong =
            self.skin_as_cloth + self.cloth_as_skin + self.floor_as_skin + self.outliers_as_skin;
        let total = self.skin_as_skin
            + self.skin_as_cloth
            + self.cloth_as_skin
            + self.cloth_as_cloth
            + self.floor
            + self.outliers;
        ratio(total - wrong, total)
    }

    /// Fraction of the true skin points labelled skin (1 when there is none).
    pub fn skin_recall(&self) -> f64 {
        ratio(self.skin_as_skin, self.skin_as_skin + self.skin_as_cloth)
    }

    /// Fraction of the points labelled skin that are skin (1 when none is).
    pub fn skin_precision(&self) -> f64 {
        let labelled =
            self.skin_as_skin + self.cloth_as_skin + self.floor_as_skin + self.outliers_as_skin;
        ratio(self.skin_as_skin, labelled)
    }
}

/// `a / b`, 1 for `b = 0`.
fn ratio(a: usize, b: usize) -> f64 {
    if b == 0 {
        1.0
    } else {
        a as f64 / b as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Label::{Cloth, Skin};

    #[test]
    fn counts_and_rates() {
        let predicted = [Skin, Skin, Cloth, Cloth, Skin, Cloth, Skin, Cloth];
        let truth = [0, 0, 0, 1, 1, 2, 2, 3];
        let s = SegmentationScore::of(&predicted, &truth);
        assert_eq!(
            (
                s.skin_as_skin,
                s.skin_as_cloth,
                s.cloth_as_skin,
                s.cloth_as_cloth
            ),
            (2, 1, 1, 1)
        );
        assert_eq!(
            (s.floor, s.floor_as_skin, s.outliers, s.outliers_as_skin),
            (2, 1, 1, 0)
        );
        assert!((s.accuracy() - 3.0 / 5.0).abs() < 1e-12);
        assert!((s.accuracy_all() - 5.0 / 8.0).abs() < 1e-12);
        assert!((s.skin_recall() - 2.0 / 3.0).abs() < 1e-12);
        assert!((s.skin_precision() - 2.0 / 4.0).abs() < 1e-12);
        let mut total = s;
        total.add(&s);
        assert_eq!(total.skin_as_skin, 4);
        assert_eq!(SegmentationScore::default().accuracy(), 1.0);
    }
}
