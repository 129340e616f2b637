//! `--frames A:B[:STEP]`: which frames of a sequence to fit, by position in the naturally sorted
//! file list (section 4.2 registers the selected frames in this order).

use std::fmt;
use std::str::FromStr;

/// A slice of a sequence: positions `start, start + step, ...` below `end` (exclusive), like
/// Python's `A:B:STEP`; `end: None` runs to the last frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameSelection {
    /// First position (0-based).
    pub start: usize,
    /// One past the last position, or `None` for the whole rest of the sequence.
    pub end: Option<usize>,
    /// Distance between selected positions (at least 1).
    pub step: usize,
}

impl Default for FrameSelection {
    fn default() -> Self {
        Self::ALL
    }
}

impl FrameSelection {
    /// Every frame.
    pub const ALL: FrameSelection = FrameSelection {
        start: 0,
        end: None,
        step: 1,
    };

    /// The selected positions of a sequence of `n` frames, in order.
    pub fn indices(&self, n: usize) -> Vec<usize> {
        let end = self.end.map_or(n, |e| e.min(n));
        (self.start..end).step_by(self.step.max(1)).collect()
    }

    /// The selected items of `items`, in order.
    pub fn select<'a, T>(&self, items: &'a [T]) -> Vec<&'a T> {
        self.indices(items.len())
            .into_iter()
            .map(|i| &items[i])
            .collect()
    }
}

impl FromStr for FrameSelection {
    type Err = String;

    /// Parses `A:B`, `A:B:STEP`, `A:`, `:B`, `::STEP` or a single position `A`.
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = |why: &str| format!("--frames {s:?}: {why} (expected A:B[:STEP], e.g. 0:30:2)");
        let parts: Vec<&str> = s.trim().split(':').collect();
        let number = |p: &str, what: &str| -> Result<Option<usize>, String> {
            let p = p.trim();
            if p.is_empty() {
                return Ok(None);
            }
            p.parse::<usize>()
                .map(Some)
                .map_err(|_| bad(&format!("{what} {p:?} is not a non-negative integer")))
        };
        let selection = match parts.as_slice() {
            [a] => {
                let a = number(a, "frame")?.ok_or_else(|| bad("empty"))?;
                FrameSelection {
                    start: a,
                    end: Some(a + 1),
                    step: 1,
                }
            }
            [a, b] | [a, b, ""] => FrameSelection {
                start: number(a, "start")?.unwrap_or(0),
                end: number(b, "end")?,
                step: 1,
            },
            [a, b, c] => FrameSelection {
                start: number(a, "start")?.unwrap_or(0),
                end: number(b, "end")?,
                step: number(c, "step")?.unwrap_or(1),
            },
            _ => return Err(bad("too many ':'")),
        };
        if selection.step == 0 {
            return Err(bad("the step must be at least 1"));
        }
        if selection.end.is_some_and(|e| e <= selection.start) {
            return Err(bad("the end must be greater than the start"));
        }
        Ok(selection)
    }
}

impl fmt::Display for FrameSelection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:", self.start)?;
        if let Some(e) = self.end {
            write!(f, "{e}")?;
        }
        if self.step != 1 {
            write!(f, ":{}", self.step)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_slices_like_python() {
        let p = |s: &str| s.parse::<FrameSelection>().unwrap().indices(10);
        assert_eq!(p("2:5"), [2, 3, 4]);
        assert_eq!(p("0:10:3"), [0, 3, 6, 9]);
        assert_eq!(p("7:"), [7, 8, 9]);
        assert_eq!(p(":2"), [0, 1]);
        assert_eq!(p("::4"), [0, 4, 8]);
        assert_eq!(p("4"), [4]);
        assert_eq!(p("8:100"), [8, 9]);
        assert!(p("20:30").is_empty());
        assert_eq!(FrameSelection::ALL.indices(3), [0, 1, 2]);
    }

    #[test]
    fn rejects_nonsense_with_the_reason() {
        for (s, why) in [
            ("a:3", "not a non-negative integer"),
            ("1:2:0", "step must be at least 1"),
            ("5:5", "greater than the start"),
            ("1:2:3:4", "too many"),
            ("-1:4", "not a non-negative"),
        ] {
            let e = s.parse::<FrameSelection>().unwrap_err();
            assert!(e.contains(why), "{s}: {e}");
        }
    }

    #[test]
    fn displays_what_it_parses() {
        for s in ["0:", "2:9", "1:20:3", "0::2"] {
            let a: FrameSelection = s.parse().unwrap();
            let b: FrameSelection = a.to_string().parse().unwrap();
            assert_eq!(a, b);
        }
    }
}
