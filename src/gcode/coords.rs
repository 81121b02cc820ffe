//! Work coordinates as LinuxCNC keeps them (`docs/programs.md`, Import):
//! G54 … G59.3 select one of nine offsets held in parameters 5221…; G10 L2
//! sets an offset, G10 L20 sets it so that the head stands at the given
//! coordinates; G92 shifts every system so that it does, G92.1 clears that
//! shift and its parameters, G92.2 clears the shift only, G92.3 restores it
//! from the parameters; G53 moves in machine coordinates; G28/G30 move
//! (through the named point) to the positions stored in 5161…/5181…, and
//! G28.1/G30.1 store the head's position there.
//!
//! Offsets are kept in mm (the parameters too: the machine's units are mm
//! here, where a stand-alone rs274 keeps inches; only a program that reads
//! `#5221` itself sees the difference). The head's program position is
//! recomputed from its machine position whenever an offset changes, as
//! LinuxCNC does, so the head does not move.

use super::canon::{Canon, SourcePos};
use super::codes::{GCode, Motion};
use super::error::{Construct, GcodeError};
use super::interp::Interpreter;
use super::modal::Words;
use super::params::{self, COORD_SYSTEM, G28_HOME, G30_HOME, G92_ENABLED, G92_OFFSET};

const AXES: [char; 3] = ['X', 'Y', 'Z'];

impl Interpreter<'_> {
    /// The head's machine position in mm.
    fn machine(&self) -> [f64; 3] {
        self.mm(self.pos)
    }

    /// New offsets: the head stays where it is in the machine.
    fn set_offsets(&mut self, g5x: [f64; 3], g92: [f64; 3]) {
        let machine = self.machine();
        let k = self.units.mm();
        self.g5x = g5x;
        self.g92 = g92;
        self.pos = [0, 1, 2].map(|i| (machine[i] - g5x[i] - g92[i]) / k);
    }

    fn system_offsets(&self, n: usize) -> [f64; 3] {
        let first = params::system_offset(n);
        [0, 1, 2].map(|i| self.params.get(first + i))
    }

    /// G54 … G59.3 (`n` = 1 … 9).
    pub(super) fn select_system(
        &mut self,
        n: usize,
        at: Option<SourcePos>,
    ) -> Result<(), GcodeError> {
        let rotation = self.params.get(params::system_offset(n) + 9);
        if rotation != 0.0 {
            return Err(GcodeError::refused(
                at.unwrap_or_default(),
                Construct::CoordinateSystem(format!("rotated work offset (R{rotation})")),
            ));
        }
        self.system = n;
        self.params.set(COORD_SYSTEM, n as f64);
        self.set_offsets(self.system_offsets(n), self.g92);
        Ok(())
    }

    /// The values of the axis words given, in mm.
    fn axis_mm(&self, w: &Words) -> [Option<f64>; 3] {
        let k = self.units.mm();
        AXES.map(|a| w.get(a).map(|word| word.value * k))
    }

    /// G10, G28, G30, G92 and their variants: the block's axis words are theirs.
    pub(super) fn offsets_or_home(&mut self, g: GCode, w: &Words) -> Result<(), GcodeError> {
        let (_, word) = w.g(0).expect("an axis user is a group-0 code");
        match g {
            GCode::SetOffsets => self.g10(w, word.pos),
            GCode::AxisOffset(variant) => {
                self.g92(variant, w);
                Ok(())
            }
            GCode::Home { g30, store } => self.home(g30, store, w, word.pos),
            _ => Ok(()),
        }
    }

    fn g10(&mut self, w: &Words, at: SourcePos) -> Result<(), GcodeError> {
        let l = w.get('L').map(|l| l.value);
        let refuse = |what: String| GcodeError::refused(at, Construct::CoordinateSystem(what));
        let l = match l {
            Some(v) if v == 2.0 || v == 20.0 => v as u32,
            Some(v) => return Err(refuse(format!("G10 L{v} (tool table or other data)"))),
            None => return Err(GcodeError::invalid(at, "G10 needs L2 or L20 (and P)")),
        };
        let p = w.get('P').map_or(0.0, |p| p.value);
        if !(0.0..=9.0).contains(&p) || p.fract() != 0.0 {
            return Err(GcodeError::invalid(
                at,
                format!("G10 L{l} P{p}: P names a coordinate system, 0 (the current) to 9"),
            ));
        }
        if let Some(r) = w.get('R').filter(|r| r.value != 0.0) {
            return Err(GcodeError::refused(
                r.pos,
                Construct::CoordinateSystem(format!("G10 L{l} R (rotated work offset)")),
            ));
        }
        let n = if p == 0.0 { self.system } else { p as usize };
        let mut offsets = self.system_offsets(n);
        let machine = self.machine();
        for (i, v) in self.axis_mm(w).into_iter().enumerate() {
            if let Some(v) = v {
                offsets[i] = if l == 2 {
                    v
                } else {
                    machine[i] - self.g92[i] - v
                };
            }
        }
        let first = params::system_offset(n);
        for (i, v) in offsets.iter().enumerate() {
            self.params.set(first + i, *v);
        }
        if n == self.system {
            self.set_offsets(offsets, self.g92);
        }
        Ok(())
    }

    fn g92(&mut self, variant: u32, w: &Words) {
        let stored = [0, 1, 2].map(|i| self.params.get(G92_OFFSET + i));
        match variant {
            0 => {
                let machine = self.machine();
                let mut g92 = self.g92;
                for (i, v) in self.axis_mm(w).into_iter().enumerate() {
                    if let Some(v) = v {
                        g92[i] = machine[i] - self.g5x[i] - v;
                    }
                }
                for (i, v) in g92.iter().enumerate() {
                    self.params.set(G92_OFFSET + i, *v);
                }
                self.params.set(G92_ENABLED, 1.0);
                self.set_offsets(self.g5x, g92);
            }
            1 => {
                for i in 0..9 {
                    self.params.set(G92_OFFSET + i, 0.0);
                }
                self.params.set(G92_ENABLED, 0.0);
                self.set_offsets(self.g5x, [0.0; 3]);
            }
            2 => {
                self.params.set(G92_ENABLED, 0.0);
                self.set_offsets(self.g5x, [0.0; 3]);
            }
            _ => {
                self.params.set(G92_ENABLED, 1.0);
                self.set_offsets(self.g5x, stored);
            }
        }
    }

    /// G28/G30: through the named point (program coordinates, G91 applies)
    /// to the stored position of the named axes, or of all; a dialect whose
    /// G28 homes goes to machine zero instead. G28.1/G30.1 store.
    fn home(&mut self, g30: bool, store: bool, w: &Words, at: SourcePos) -> Result<(), GcodeError> {
        let first = if g30 { G30_HOME } else { G28_HOME };
        if store {
            let machine = self.machine();
            for (i, v) in machine.iter().enumerate() {
                self.params.set(first + i, *v);
            }
            return Ok(());
        }
        let named: Vec<usize> = (0..3).filter(|i| w.get(AXES[*i]).is_some()).collect();
        let axes: Vec<usize> = if named.is_empty() {
            vec![0, 1, 2]
        } else {
            named.clone()
        };
        if self.options.dialect.g28_homes && !g30 {
            self.ignore("G28 (homing)");
        } else if !named.is_empty() {
            let via = self.target(w, false);
            self.rapid_to(via, at);
        }
        let k = self.units.mm();
        let mut to = self.pos;
        for i in axes {
            let machine = if self.options.dialect.g28_homes && !g30 {
                0.0
            } else {
                self.params.get(first + i)
            };
            to[i] = (machine - self.g5x[i] - self.g92[i]) / k;
            self.known[i] = true;
        }
        self.rapid_to(to, at);
        Ok(())
    }

    fn rapid_to(&mut self, to: [f64; 3], at: SourcePos) {
        self.emit(Canon::Rapid { to: self.mm(to) }, at);
        self.pos = to;
    }

    /// G53: the block's target in machine coordinates (G0 and G1 only).
    pub(super) fn machine_target(&self, w: &Words, motion: Motion) -> Result<[f64; 3], GcodeError> {
        let (_, g53) = w.g(0).expect("G53 is in the block");
        if !matches!(motion, Motion::Rapid | Motion::Line) {
            return Err(GcodeError::invalid(g53.pos, "G53 moves with G0 or G1 only"));
        }
        if self.incremental {
            return Err(GcodeError::invalid(
                g53.pos,
                "G53 takes absolute machine coordinates: it cannot be used with G91",
            ));
        }
        let k = self.units.mm();
        let mut to = self.pos;
        for (i, v) in self.axis_mm(w).into_iter().enumerate() {
            if let Some(v) = v {
                to[i] = (v - self.g5x[i] - self.g92[i]) / k;
            }
        }
        Ok(to)
    }
}
