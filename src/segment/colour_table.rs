//! The distinct colours of a sequence: each point's 8-bit sRGB colour as an index into a table
//! of the distinct values, converted to CIELAB once, so the colour models are evaluated once per
//! distinct colour (scans hold far fewer distinct colours than points) and learned from
//! distinct colours weighted by how many points have them.

use super::attach::{Attachment, UNATTACHED};
use super::colour_space::srgb_to_lab;
use super::input::FrameColours;
use glam::DVec3;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// The index of a point without a usable colour (no colours in its frame, or unattached).
pub const NO_COLOUR: u32 = u32::MAX;

/// Colours with multiplicities: the samples a colour model is learned from.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WeightedColours {
    /// CIELAB colours.
    pub lab: Vec<DVec3>,
    /// How many points have each (or any non-negative weight).
    pub weight: Vec<f64>,
}

impl WeightedColours {
    /// The total weight.
    pub fn total(&self) -> f64 {
        self.weight.iter().sum()
    }

    /// Whether there is no colour of positive weight.
    pub fn is_empty(&self) -> bool {
        !self.weight.iter().any(|&w| w > 0.0)
    }
}

/// Distinct colours of a sequence and each point's index into them.
#[derive(Clone, Debug, Default)]
pub struct ColourTable {
    lab: Vec<DVec3>,
    index: Vec<Vec<u32>>,
}

impl ColourTable {
    /// The table of the attached points' colours in every frame that has colours (indices in
    /// order of first appearance, so the table is deterministic).
    pub fn new(frames: &[FrameColours], attachments: &[Attachment]) -> Self {
        let mut slot: HashMap<u32, u32, BuildHasherDefault<RgbHasher>> = HashMap::default();
        let mut lab = Vec::new();
        let index = frames
            .iter()
            .zip(attachments)
            .map(|(frame, attachment)| {
                let Some(colours) = frame.colours else {
                    return vec![NO_COLOUR; attachment.vertex.len()];
                };
                (0..attachment.vertex.len())
                    .map(|i| {
                        if attachment.vertex[i] == UNATTACHED || i >= colours.len() {
                            return NO_COLOUR;
                        }
                        let rgb = colours.rgb(i);
                        let key = u32::from_le_bytes([rgb[0], rgb[1], rgb[2], 0]);
                        *slot.entry(key).or_insert_with(|| {
                            lab.push(srgb_to_lab(rgb));
                            (lab.len() - 1) as u32
                        })
                    })
                    .collect()
            })
            .collect();
        Self { lab, index }
    }

    /// The distinct colours (CIELAB).
    pub fn lab(&self) -> &[DVec3] {
        &self.lab
    }

    /// Frame `k`'s colour index per point ([`NO_COLOUR`] where none).
    pub fn frame(&self, k: usize) -> &[u32] {
        &self.index[k]
    }

    /// Number of frames.
    pub fn frame_count(&self) -> usize {
        self.index.len()
    }

    /// Whether no point has a usable colour.
    pub fn is_empty(&self) -> bool {
        self.lab.is_empty()
    }

    /// The distinct colours of the given `(frame, point)` pairs, weighted by their counts
    /// (points without a colour are skipped), in table order.
    pub fn weighted(&self, points: impl IntoIterator<Item = (usize, usize)>) -> WeightedColours {
        let mut count = vec![0u32; self.lab.len()];
        for (k, i) in points {
            let c = self.index[k][i];
            if c != NO_COLOUR {
                count[c as usize] += 1;
            }
        }
        let used = (0..self.lab.len()).filter(|&c| count[c] > 0);
        WeightedColours {
            lab: used.clone().map(|c| self.lab[c]).collect(),
            weight: used.map(|c| count[c] as f64).collect(),
        }
    }

    /// Values given per distinct colour, spread to frame `k`'s points (`fill` where a point
    /// has no colour).
    pub fn per_point<T: Copy>(&self, per_colour: &[T], k: usize, fill: T) -> Vec<T> {
        self.index[k]
            .iter()
            .map(|&c| {
                if c == NO_COLOUR {
                    fill
                } else {
                    per_colour[c as usize]
                }
            })
            .collect()
    }
}

/// A multiplicative hash for 24-bit colour keys (the table's keys are small integers; the
/// default SipHash would cost more than the lookup).
#[derive(Default)]
struct RgbHasher(u64);

impl Hasher for RgbHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0.rotate_left(8) ^ b as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15);
        }
    }

    fn write_u32(&mut self, key: u32) {
        self.0 = (key as u64 ^ 0x5851_f42d).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::segment::input::Colours;

    #[test]
    fn distinct_colours_and_counts() {
        let points = [DVec3::ZERO; 5];
        let rgb = [
            [10, 20, 30],
            [200, 100, 50],
            [10, 20, 30],
            [0, 0, 0],
            [200, 100, 50],
        ];
        let frames = [
            FrameColours {
                points: &points,
                colours: Some(Colours::Rgb(&rgb)),
            },
            FrameColours {
                points: &points[..2],
                colours: None,
            },
        ];
        let attachments = [
            Attachment {
                vertex: vec![0, 0, 0, UNATTACHED, 1],
                distance: vec![0.0; 5],
            },
            Attachment {
                vertex: vec![0, 0],
                distance: vec![0.0; 2],
            },
        ];
        let table = ColourTable::new(&frames, &attachments);
        assert_eq!(table.lab().len(), 2);
        assert_eq!(table.frame(0), &[0, 1, 0, NO_COLOUR, 1]);
        assert_eq!(table.frame(1), &[NO_COLOUR, NO_COLOUR]);
        assert_eq!(table.lab()[0], srgb_to_lab([10, 20, 30]));
        let w = table.weighted([(0, 0), (0, 1), (0, 2), (0, 3), (1, 0)]);
        assert_eq!(w.weight, vec![2.0, 1.0]);
        assert_eq!(w.total(), 3.0);
        let per = table.per_point(&[7, 8], 0, 0);
        assert_eq!(per, vec![7, 8, 7, 0, 8]);
    }
}
