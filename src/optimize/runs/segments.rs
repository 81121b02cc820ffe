//! The segment range of a set of runs (`docs/optimizer.md`, "Runs"): both
//! ends included, written `5..10` on the command line.

use std::fmt;
use std::str::FromStr;

/// `K_min..=K_max`, with `1 ≤ K_min ≤ K_max`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SegmentRange {
    pub min: usize,
    pub max: usize,
}

impl SegmentRange {
    /// Run `i` uses `K = K_min + (i mod (K_max − K_min + 1))` (spec).
    pub fn for_run(&self, run: usize) -> usize {
        self.min + run % (self.max - self.min + 1)
    }
}

impl fmt::Display for SegmentRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}..{}", self.min, self.max)
    }
}

/// Why a segment range does not parse.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SegmentRangeError {
    #[error(
        "segments `{text}`: expected `A..B` with whole numbers 1 ≤ A ≤ B (both included, e.g. `5..10`), or one number"
    )]
    Syntax { text: String },
    #[error("segments `{text}`: a stroke needs at least 1 segment")]
    Zero { text: String },
    #[error("segments `{text}`: the range is reversed ({min} > {max}); write `{max}..{min}`")]
    Reversed {
        text: String,
        min: usize,
        max: usize,
    },
}

impl FromStr for SegmentRange {
    type Err = SegmentRangeError;

    /// `A..B` (both included; `A..=B` reads the same) or a single `K`.
    fn from_str(text: &str) -> Result<SegmentRange, SegmentRangeError> {
        let syntax = || SegmentRangeError::Syntax {
            text: text.to_string(),
        };
        let number = |s: &str| s.trim().parse::<usize>().map_err(|_| syntax());
        let (min, max) = match text.split_once("..") {
            Some((a, b)) => (number(a)?, number(b.strip_prefix('=').unwrap_or(b))?),
            None => {
                let k = number(text)?;
                (k, k)
            }
        };
        if min == 0 || max == 0 {
            return Err(SegmentRangeError::Zero {
                text: text.to_string(),
            });
        }
        if min > max {
            return Err(SegmentRangeError::Reversed {
                text: text.to_string(),
                min,
                max,
            });
        }
        Ok(SegmentRange { min, max })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_i_uses_k_min_plus_i_mod_range_length() {
        let r: SegmentRange = "5..10".parse().unwrap();
        let ks: Vec<usize> = (0..14).map(|i| r.for_run(i)).collect();
        assert_eq!(ks, vec![5, 6, 7, 8, 9, 10, 5, 6, 7, 8, 9, 10, 5, 6]);
    }

    #[test]
    fn both_ends_are_included_and_a_single_number_is_a_range_of_one() {
        assert_eq!("5..=10".parse(), Ok(SegmentRange { min: 5, max: 10 }));
        assert_eq!("7".parse(), Ok(SegmentRange { min: 7, max: 7 }));
    }

    #[test]
    fn reversed_zero_and_garbage_ranges_are_errors() {
        assert!(matches!(
            "7..5".parse::<SegmentRange>(),
            Err(SegmentRangeError::Reversed { min: 7, max: 5, .. })
        ));
        assert!(matches!(
            "0..5".parse::<SegmentRange>(),
            Err(SegmentRangeError::Zero { .. })
        ));
        assert!(matches!(
            "5-10".parse::<SegmentRange>(),
            Err(SegmentRangeError::Syntax { .. })
        ));
        assert!(matches!(
            "a..b".parse::<SegmentRange>(),
            Err(SegmentRangeError::Syntax { .. })
        ));
    }
}
