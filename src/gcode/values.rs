//! A block's values before it runs (`docs/programs.md`, Import): its
//! expressions evaluated left to right with the parameters as they were
//! when the line was read, then its parameter settings applied in order
//! (LinuxCNC: "parameter setting in a block taking effect after it"), then
//! the dialect's number rule (Fanuc decimal input) on plain numbers.
//!
//! The predefined parameters answer from the interpreter's state:
//! `#<_x>` … and `#5420` … are the head's program position, `#<_metric>`,
//! `#<_absolute>`, `#<_coord_system>`, `#<_feed>`, `#<_motion_mode>`,
//! `#<_plane>` … its modes; `#<_value>` is what the last call returned.

use super::canon::SourcePos;
use super::codes::{ArcPlane, Motion};
use super::error::{Construct, GcodeError};
use super::expr::{Expr, Params};
use super::interp::Interpreter;
use super::options::{DecimalInput, Units};
use super::params;
use super::parse::Block;

/// Letters whose plain numbers Fanuc's increment input scales: lengths,
/// and the dwell's X.
const LENGTH_LETTERS: &[char] = &['X', 'Y', 'Z', 'I', 'J', 'K', 'R'];

impl Params for Interpreter<'_> {
    fn numbered(&self, index: f64) -> Result<f64, String> {
        let n = params::index(index)?;
        Ok(match n {
            5420..=5422 => self.pos[n - 5420],
            5423..=5428 => 0.0,
            5400..=5409 => 0.0,
            _ => self.params.get(n),
        })
    }

    fn named(&self, name: &str) -> Result<f64, String> {
        if let Some(v) = self.params.named(name) {
            return Ok(v);
        }
        if let Some(v) = self.predefined(name) {
            return Ok(v);
        }
        Err(if name.starts_with('_') {
            format!("#<{name}> is neither set by the program nor a predefined parameter")
        } else {
            format!("#<{name}> is read before the program sets it")
        })
    }

    fn exists(&self, name: &str) -> bool {
        self.params.named(name).is_some() || self.predefined(name).is_some()
    }
}

impl Interpreter<'_> {
    fn predefined(&self, name: &str) -> Option<f64> {
        let truth = |t: bool| f64::from(u8::from(t));
        Some(match name {
            "_x" => self.pos[0],
            "_y" => self.pos[1],
            "_z" => self.pos[2],
            "_a" | "_b" | "_c" | "_u" | "_v" | "_w" => 0.0,
            "_metric" => truth(self.units == Units::Mm),
            "_imperial" => truth(self.units == Units::Inch),
            "_absolute" => truth(!self.incremental),
            "_incremental" => truth(self.incremental),
            "_coord_system" => [
                540.0, 550.0, 560.0, 570.0, 580.0, 590.0, 591.0, 592.0, 593.0,
            ][self.system - 1],
            "_feed" => self.feed_mm_per_min / self.units.mm(),
            "_motion_mode" => match self.motion {
                Some(Motion::Rapid) => 0.0,
                Some(Motion::Line) => 10.0,
                Some(Motion::Arc { clockwise: true }) => 20.0,
                Some(Motion::Arc { clockwise: false }) => 30.0,
                None => 800.0,
            },
            "_plane" => match self.plane {
                ArcPlane::Xy => 170.0,
                ArcPlane::Xz => 180.0,
                ArcPlane::Yz => 190.0,
            },
            "_value" | "_value_returned" | "_rpm" | "_tool_offset" | "_current_tool" => 0.0,
            "_ccomp" => 400.0,
            _ => return None,
        })
    }

    fn eval(&self, e: &Expr, pos: SourcePos) -> Result<f64, GcodeError> {
        e.eval(self).map_err(|m| {
            if m.contains("predefined") {
                GcodeError::refused(pos, Construct::Parameter(m))
            } else {
                GcodeError::invalid(pos, m)
            }
        })
    }

    /// A condition, count or argument of an O-word.
    pub(super) fn value_of(&self, e: &Expr, pos: SourcePos) -> Result<f64, GcodeError> {
        self.eval(e, pos)
    }

    /// Evaluates the block's words, applies its parameter settings and the
    /// dialect's decimal input.
    pub(super) fn prepare(&mut self, block: &mut Block) -> Result<(), GcodeError> {
        for word in &mut block.words {
            if let Some(e) = word.expr.take() {
                let v = self.eval(&e, word.pos)?;
                if !v.is_finite() || v.abs() > 1e12 {
                    return Err(GcodeError::invalid(
                        word.pos,
                        format!("{}{} is {v}: no machine goes there", word.letter, word.text),
                    ));
                }
                word.value = v;
                word.text = format!("{v}");
                word.expr = Some(e);
            } else if self.options.dialect.decimal_input == DecimalInput::Increment
                && LENGTH_LETTERS.contains(&word.letter)
                && !word.text.contains('.')
            {
                let increment = match self.units {
                    Units::Mm => 0.001,
                    Units::Inch => 0.0001,
                };
                word.value *= increment;
            }
        }
        let mut settings = Vec::with_capacity(block.assignments.len());
        for a in &block.assignments {
            let v = self.eval(&a.value, a.pos)?;
            let target = match &a.target {
                Expr::Numbered(index) => {
                    let index = self.eval(index, a.pos)?;
                    Ok(params::index(index).map_err(|m| GcodeError::invalid(a.pos, m))?)
                }
                Expr::Named(name) => Err(name.clone()),
                _ => unreachable!("the parser makes only parameter targets"),
            };
            settings.push((target, v));
        }
        for (target, v) in settings {
            match target {
                Ok(n) => self.params.set(n, v),
                Err(name) => self.params.set_named(&name, v),
            }
        }
        Ok(())
    }
}
