//! Canonical machine actions, as LinuxCNC's interpreter prints them: what a
//! program makes the machine do, independent of how the text was written.
//! Positions are millimetres in machine coordinates, whatever units the
//! program used.

/// Where in a program text something comes from (1-based line and column).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SourcePos {
    pub line: usize,
    pub column: usize,
}

/// When a dispenser command takes effect.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Timing {
    /// At once, where the head stands (LinuxCNC M64/M65, grbl M8/M9).
    Immediate,
    /// At the start of the next motion (LinuxCNC M62/M63, Marlin M106/M107).
    NextMotion,
}

/// A plane other than XY for arcs (G18, G19).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plane {
    Xz,
    Yz,
}

/// One canonical action.
#[derive(Debug, Clone, PartialEq)]
pub enum Canon {
    /// Rapid move (G0) to a point.
    Rapid { to: [f64; 3] },
    /// Straight feed move (G1) at `feed_mm_per_min`.
    Line { to: [f64; 3], feed_mm_per_min: f64 },
    /// Arc in the XY plane (G2/G3) ending at `to`, around `center`;
    /// `turns` extra full turns (from P), usually 0. Z may change linearly (helix).
    Arc {
        to: [f64; 3],
        center: [f64; 2],
        clockwise: bool,
        turns: u32,
        feed_mm_per_min: f64,
    },
    /// Arc in the XZ (G18) or YZ (G19) plane. The importer reads these only
    /// while the dispenser is off (they move the head but lay nothing; while
    /// it is on they are refused). `center` holds all three coordinates, the
    /// one across the plane being the start's; `clockwise` as seen from the
    /// positive end of the axis across the plane (Y for XZ, X for YZ), as
    /// LinuxCNC orders the axes (Z then X, Y then Z).
    ArcOffPlane {
        plane: Plane,
        to: [f64; 3],
        center: [f64; 3],
        clockwise: bool,
        turns: u32,
        feed_mm_per_min: f64,
    },
    /// Dwell (G4) of `seconds`.
    Dwell { seconds: f64 },
    /// Dispenser switched on or off, with the timing of the command used.
    Dispenser { on: bool, timing: Timing },
    /// Program end or stop (M0/M1/M2/M30).
    Stop,
    /// The dispenser's commanded setpoint (LinuxCNC `M68 E0 Q…`, grbl or
    /// Marlin `S…` with the on code): the profile's calibration turns it
    /// into a rate (`docs/programs.md`, Dispenser kinds).
    Setpoint { value: f64 },
    /// A valve's flow from now on, as a fraction of the profile's `rate`:
    /// a PWM on-code's duty (Marlin `M106 S128`) against the duty the
    /// profile's own on-code commands (`docs/programs.md`, Import). Given
    /// only where it changes, so a program at the profile's own duty has none.
    Flow { fraction: f64 },
    /// Travel of the pump axis (Marlin `E`, a LinuxCNC `A` or `W`), in the
    /// axis's units. It rides with the motion that follows it in the same
    /// block; `alone`: the block moves only the pump, at `feed_per_min`
    /// axis units per minute, with the head standing still.
    Pump {
        travel: f64,
        alone: bool,
        feed_per_min: f64,
    },
}

/// A canonical action and the program position that caused it.
#[derive(Debug, Clone, PartialEq)]
pub struct Move {
    pub canon: Canon,
    pub pos: SourcePos,
}
