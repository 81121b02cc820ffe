//! The modal rules of one block, before it is executed: its words sorted
//! into G codes, M codes and letters; one code per modal group; every word
//! with a use (LinuxCNC's rule: a stray word is a sign that the program
//! means something the importer does not read); what the importer refuses.

use super::codes::{self, GCode, MAction, Motion};
use super::error::{Construct, GcodeError};
use super::options::{DwellWords, ReadOptions};
use super::parse::{Block, Word};
use std::collections::BTreeMap;

/// A block's words sorted by kind.
pub(crate) struct Words<'b> {
    pub g: Vec<(GCode, &'b Word)>,
    pub m: Vec<(MAction, u32, &'b Word)>,
    pub letters: BTreeMap<char, &'b Word>,
}

impl<'b> Words<'b> {
    pub fn get(&self, letter: char) -> Option<&'b Word> {
        self.letters.get(&letter).copied()
    }
    pub fn g(&self, group: u32) -> Option<(GCode, &'b Word)> {
        self.g.iter().find(|(g, _)| g.group() == group).copied()
    }
    /// Whether the block dwells (G4).
    pub fn dwells(&self) -> bool {
        matches!(self.g(0), Some((GCode::Dwell, _)))
    }
    /// A group-0 code that takes the block's axis words for itself (G10,
    /// G28, G30, G92): the block then makes no motion of its mode.
    pub fn axis_user(&self) -> Option<GCode> {
        self.g(0).map(|(g, _)| g).filter(|g| {
            matches!(
                g,
                GCode::SetOffsets | GCode::Home { .. } | GCode::AxisOffset(_)
            )
        })
    }
}

/// Sorts the words and checks the modal rules; refuses what the importer
/// does not follow.
pub(crate) fn sort_words<'b>(
    block: &'b Block,
    options: &ReadOptions,
) -> Result<Words<'b>, GcodeError> {
    let mut words = Words {
        g: Vec::new(),
        m: Vec::new(),
        letters: BTreeMap::new(),
    };
    let p = block
        .words
        .iter()
        .find(|w| w.letter == 'P')
        .map(|w| w.value);
    for w in &block.words {
        match w.letter {
            'G' => {
                let t = codes::tenths(w.value).ok_or_else(|| {
                    GcodeError::invalid(w.pos, format!("G{} is not a G code", w.text.trim()))
                })?;
                let g = codes::g_code(t, &options.dialect.housekeeping)
                    .map_err(|c| GcodeError::refused(w.pos, c))?;
                if let Some((_, other)) = words.g(g.group()) {
                    return Err(GcodeError::invalid(
                        w.pos,
                        format!(
                            "G{} and G{} are of one modal group and cannot share a block",
                            other.text.trim(),
                            w.text.trim()
                        ),
                    ));
                }
                words.g.push((g, w));
            }
            'M' => {
                if w.value.fract() != 0.0 || w.value < 0.0 || w.value > 1e6 {
                    return Err(GcodeError::invalid(
                        w.pos,
                        format!("M{} is not an M code", w.text.trim()),
                    ));
                }
                let m = w.value as u32;
                let action =
                    codes::m_code(m, p, options).map_err(|c| GcodeError::refused(w.pos, c))?;
                let group = codes::m_group(m).0;
                let coolant_pair = |a: u32, b: u32| matches!((a, b), (7, 8) | (8, 7));
                if let Some((_, other, ow)) = words
                    .m
                    .iter()
                    .find(|(_, o, _)| codes::m_group(*o).0 == group && !coolant_pair(*o, m))
                {
                    return Err(GcodeError::invalid(
                        w.pos,
                        format!(
                            "M{other} (column {}) and M{m} are of one modal group and cannot share a block",
                            ow.pos.column
                        ),
                    ));
                }
                words.m.push((action, m, w));
            }
            'X' | 'Y' | 'Z' | 'I' | 'J' | 'K' | 'R' | 'F' | 'S' | 'T' | 'P' | 'Q' | 'H' | 'L' => {
                if let Some(first) = words.letters.insert(w.letter, w) {
                    return Err(GcodeError::invalid(
                        w.pos,
                        format!(
                            "a second {} word in one block (the first is at column {})",
                            w.letter, first.pos.column
                        ),
                    ));
                }
            }
            'A' | 'B' | 'C' | 'U' | 'V' | 'W' | 'E' => {
                // The profile's pump axis, or its setpoint command's selector
                // (`M68 E0`), are words of this machine; other axes are refused.
                let selector = options
                    .setpoint
                    .as_ref()
                    .and_then(|s| s.selector)
                    .is_some_and(|(l, _)| l == w.letter);
                if options.pump_axis != Some(w.letter) && !selector {
                    return Err(GcodeError::refused(w.pos, Construct::Axis(w.letter)));
                }
                if let Some(first) = words.letters.insert(w.letter, w) {
                    return Err(GcodeError::invalid(
                        w.pos,
                        format!(
                            "a second {} word in one block (the first is at column {})",
                            w.letter, first.pos.column
                        ),
                    ));
                }
            }
            other => return Err(GcodeError::refused(w.pos, Construct::Letter(other))),
        }
    }
    Ok(words)
}

/// Every word must have a use in this block (LinuxCNC's rule; a stray
/// word is a sign that the program means something we do not read).
pub(crate) fn check_words_are_used(
    w: &Words,
    motion: Option<Motion>,
    dwell: bool,
    dwell_x: bool,
    options: &ReadOptions,
) -> Result<(), GcodeError> {
    let is_arc = matches!(motion, Some(Motion::Arc { .. }));
    let axis_user = w.axis_user();
    let offsets = matches!(axis_user, Some(GCode::SetOffsets));
    let housekeeping = w.g.iter().any(|(g, _)| matches!(g, GCode::Housekeeping(_)));
    let setpoint = w.m.iter().any(|(a, _, _)| matches!(a, MAction::Setpoint));
    let setpoint_word = options.setpoint.as_ref().map(|s| s.word);
    let path_control = matches!(w.g(13), Some((GCode::PathControl(610 | 640), _)));
    let m_uses_p = w.m.iter().any(|(a, m, _)| {
        matches!(a, MAction::Dispenser { uses_p: true, .. }) || (62..=65).contains(m)
    });
    for (letter, word) in &w.letters {
        let used = match letter {
            l if options.pump_axis == Some(*l) => motion.is_some(),
            l if setpoint && (setpoint_word == Some(*l)) => true,
            'E' => setpoint,
            'X' if dwell_x => true,
            'X' | 'Y' | 'Z' => motion.is_some() || axis_user.is_some(),
            'R' => is_arc || offsets,
            'I' | 'J' | 'K' => is_arc,
            'P' => dwell || is_arc || path_control || m_uses_p || offsets || housekeeping,
            'Q' => path_control || housekeeping,
            'L' => offsets,
            'H' => matches!(w.g(8), Some((GCode::ToolLength { on: true }, _))),
            _ => true,
        };
        if !used {
            let users = match letter {
                'X' | 'Y' | 'Z' => "a motion mode (G0, G1, G2, G3; G80 cancels it)",
                'I' | 'J' | 'K' | 'R' => "an arc (G2, G3)",
                'P' => "G4, G2/G3, G10, G61/G64 or M62 to M65",
                'Q' => "G64",
                'L' => "G10",
                'H' => "G43",
                _ => "its command",
            };
            return Err(GcodeError::invalid(
                word.pos,
                format!(
                    "{letter}{} with nothing to use it: it needs {users}",
                    word.text.trim()
                ),
            ));
        }
    }
    Ok(())
}

pub(crate) fn dwell_seconds(w: &Words, g4: &Word, dwell: DwellWords) -> Result<f64, GcodeError> {
    let p = w.get('P');
    let (word, seconds) = match dwell {
        DwellWords::PSeconds => (p, p.map(|p| p.value)),
        DwellWords::PMillisecondsSSeconds => match w.get('S') {
            Some(s) => (Some(s), Some(s.value)),
            None => (p, p.map(|p| p.value / 1000.0)),
        },
        DwellWords::XSecondsPMilliseconds => match w.get('X') {
            Some(x) => (Some(x), Some(x.value)),
            None => (p, p.map(|p| p.value / 1000.0)),
        },
    };
    match (word, seconds) {
        (Some(word), Some(s)) if s < 0.0 => Err(GcodeError::invalid(
            word.pos,
            "a dwell time cannot be negative",
        )),
        (Some(_), Some(s)) => Ok(s),
        _ => Err(GcodeError::invalid(
            g4.pos,
            match dwell {
                DwellWords::PSeconds => "G4 needs its time: P<seconds>",
                DwellWords::PMillisecondsSSeconds => {
                    "G4 needs its time: P<milliseconds> or S<seconds>"
                }
                DwellWords::XSecondsPMilliseconds => {
                    "G4 needs its time: X<seconds> or P<milliseconds>"
                }
            },
        )),
    }
}
