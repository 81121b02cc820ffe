//! What each G and M code means to the importer: its modal group, its place
//! in a block's order of execution, or the construct it is refused as
//! (`spec/programs.md`, Import; LinuxCNC's "Order of Execution").

use super::canon::Timing;
use super::error::Construct;
use super::options::{ReadOptions, Units};

/// A plane for arcs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArcPlane {
    Xy,
    Xz,
    Yz,
}

/// The motion modes read (group 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Motion {
    Rapid,
    Line,
    Arc { clockwise: bool },
}

/// A G code the importer follows, with its modal group.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GCode {
    /// Group 1; `None` is G80 (no motion mode: axis words become an error).
    Motion(Option<Motion>),
    /// Group 0: G4.
    Dwell,
    /// Group 2.
    Plane(ArcPlane),
    /// Group 3: G91 is `true`.
    Incremental(bool),
    /// Group 4: G90.1 is `true`.
    ArcCentreAbsolute(bool),
    /// Group 5: G94.
    FeedPerMinute,
    /// Group 6.
    Units(Units),
    /// Group 7: G40, accepted and ignored.
    CutterCompensationOff,
    /// Group 8: G43 (Z only; reported as ignored) and G49.
    ToolLength { on: bool },
    /// Group 12: G54, the only work system read (taken as the identity).
    WorkOffset,
    /// Group 13: G61, G61.1, G64 (in tenths: 610, 611, 640).
    PathControl(u32),
}

impl GCode {
    /// The modal group: two codes of one group in a block are an error.
    pub fn group(&self) -> u32 {
        match self {
            GCode::Dwell => 0,
            GCode::Motion(_) => 1,
            GCode::Plane(_) => 2,
            GCode::Incremental(_) => 3,
            GCode::ArcCentreAbsolute(_) => 4,
            GCode::FeedPerMinute => 5,
            GCode::Units(_) => 6,
            GCode::CutterCompensationOff => 7,
            GCode::ToolLength { .. } => 8,
            GCode::WorkOffset => 12,
            GCode::PathControl(_) => 13,
        }
    }
}

/// A code's number in tenths (`G61.1` → 611), if it has at most one decimal.
pub fn tenths(value: f64) -> Option<u32> {
    let t = (value * 10.0).round();
    ((value * 10.0 - t).abs() < 1e-6 && (0.0..1e7).contains(&t)).then_some(t as u32)
}

/// `G61.1`, `G1` from tenths.
pub fn name(letter: char, tenths: u32) -> String {
    if tenths.is_multiple_of(10) {
        format!("{letter}{}", tenths / 10)
    } else {
        format!("{letter}{}.{}", tenths / 10, tenths % 10)
    }
}

/// What a G code (in tenths) is, or the construct it is refused as.
pub fn g_code(code: u32) -> Result<GCode, Construct> {
    let n = name('G', code);
    Ok(match code {
        0 => GCode::Motion(Some(Motion::Rapid)),
        10 => GCode::Motion(Some(Motion::Line)),
        20 => GCode::Motion(Some(Motion::Arc { clockwise: true })),
        30 => GCode::Motion(Some(Motion::Arc { clockwise: false })),
        800 => GCode::Motion(None),
        40 => GCode::Dwell,
        170 => GCode::Plane(ArcPlane::Xy),
        180 => GCode::Plane(ArcPlane::Xz),
        190 => GCode::Plane(ArcPlane::Yz),
        900 => GCode::Incremental(false),
        910 => GCode::Incremental(true),
        901 => GCode::ArcCentreAbsolute(true),
        911 => GCode::ArcCentreAbsolute(false),
        940 => GCode::FeedPerMinute,
        200 => GCode::Units(Units::Inch),
        210 => GCode::Units(Units::Mm),
        400 => GCode::CutterCompensationOff,
        430 => GCode::ToolLength { on: true },
        490 => GCode::ToolLength { on: false },
        540 => GCode::WorkOffset,
        610 | 611 | 640 => GCode::PathControl(code),
        50..=53 => return Err(Construct::Spline(n)),
        930 => return Err(Construct::InverseTimeFeed),
        950 => return Err(Construct::FeedPerRevolution),
        410 | 411 | 420 | 421 => return Err(Construct::CutterCompensation(n)),
        150 | 160 => return Err(Construct::Polar(n)),
        100 | 280 | 281 | 300 | 301 | 530 | 541 | 550..=593 | 920..=923 | 520 => {
            return Err(Construct::CoordinateSystem(n));
        }
        730 | 740 | 760 | 810..=890 => return Err(Construct::CannedCycle(n)),
        _ => return Err(Construct::GCode(n)),
    })
}

/// What an M code does to the importer.
#[derive(Debug, Clone, PartialEq)]
pub enum MAction {
    /// Switches the dispenser.
    Dispenser {
        on: bool,
        timing: Timing,
        uses_p: bool,
        uses_s: bool,
    },
    /// Accepted, no effect on where material goes; reported under this name.
    Ignored(String),
    /// M0, M1: the program pauses.
    Pause,
    /// M2, M30: the program ends.
    End,
    /// The profile's setpoint command (`M68` with its selector word).
    Setpoint,
    /// Marlin `M83` (`true`) and `M82`: pump-axis words relative or
    /// absolute, on a profile with a pump axis.
    PumpRelative(bool),
}

/// Steps of a block's order of execution (LinuxCNC's list, numbered as there).
pub mod step {
    pub const OUTPUTS: u32 = 7;
    pub const TOOL_CHANGE: u32 = 8;
    pub const SPINDLE: u32 = 9;
    pub const COOLANT: u32 = 11;
    pub const USER: u32 = 13;
    pub const STOP: u32 = 25;
}

/// An M code's modal group (two of one group in a block are an error; the
/// coolant pair M7 + M8 is allowed, as LinuxCNC does) and execution step.
pub fn m_group(m: u32) -> (u32, u32) {
    match m {
        0 | 1 | 2 | 30 | 60 => (4, step::STOP),
        6 => (6, step::TOOL_CHANGE),
        3..=5 => (7, step::SPINDLE),
        7..=9 => (8, step::COOLANT),
        62..=68 => (5, step::OUTPUTS),
        other => (1000 + other, step::USER),
    }
}

/// What an M code (with the block's P word) does under `options`.
pub fn m_code(m: u32, p: Option<f64>, options: &ReadOptions) -> Result<MAction, Construct> {
    let dispenser = |code: &super::options::DispenserCode, on: bool| MAction::Dispenser {
        on,
        timing: code.timing,
        uses_p: code.p.is_some(),
        uses_s: code.has_s,
    };
    if let Some(code) = options.dispenser_on.iter().find(|c| c.matches(m, p)) {
        return Ok(dispenser(code, true));
    }
    if let Some(code) = options.dispenser_off.iter().find(|c| c.matches(m, p)) {
        return Ok(dispenser(code, false));
    }
    if options.setpoint.as_ref().is_some_and(|s| s.m == Some(m)) {
        return Ok(MAction::Setpoint);
    }
    if matches!(m, 82 | 83) && options.pump_axis.is_some() {
        return Ok(MAction::PumpRelative(m == 83));
    }
    Ok(match m {
        62..=65 => {
            let output = p.filter(|p| p.fract() == 0.0 && *p >= 0.0);
            match (output, options.linuxcnc_output) {
                (Some(p), Some(out)) if p == f64::from(out) => MAction::Dispenser {
                    on: m == 62 || m == 64,
                    timing: if m <= 63 {
                        Timing::NextMotion
                    } else {
                        Timing::Immediate
                    },
                    uses_p: true,
                    uses_s: false,
                },
                (Some(p), _) => MAction::Ignored(format!("M{m} P{p}")),
                (None, _) => return Err(Construct::MCode(format!("M{m} without an output P"))),
            }
        }
        0 | 1 => MAction::Pause,
        2 | 30 => MAction::End,
        3..=9 => MAction::Ignored(format!("M{m}")),
        _ => return Err(Construct::MCode(format!("M{m}"))),
    })
}
