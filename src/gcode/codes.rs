//! What each G and M code means to the importer: its modal group, its place
//! in a block's order of execution, or the construct it is refused as
//! (`docs/programs.md`, Import; LinuxCNC's "Order of Execution").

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
    /// Group 12: G54 … G59.3 as 1 … 9.
    WorkOffset(usize),
    /// Group 0: G53, the motion of its block in machine coordinates.
    MachineCoords,
    /// Group 0: G10 (L2, L20: work offsets).
    SetOffsets,
    /// Group 0: G28 (`g30: false`), G30; `store`: G28.1, G30.1.
    Home { g30: bool, store: bool },
    /// Group 0: G92 (0), G92.1 (1), G92.2 (2), G92.3 (3).
    AxisOffset(u32),
    /// A dialect's code that moves no material (Fanuc's G5.1 Q1, G8 P1),
    /// in tenths; a group of its own.
    Housekeeping(u32),
    /// Group 13: G61, G61.1, G64 (in tenths: 610, 611, 640).
    PathControl(u32),
}

impl GCode {
    /// The modal group: two codes of one group in a block are an error.
    pub fn group(&self) -> u32 {
        match self {
            GCode::Dwell
            | GCode::MachineCoords
            | GCode::SetOffsets
            | GCode::Home { .. }
            | GCode::AxisOffset(_) => 0,
            GCode::Housekeeping(code) => 10_000 + code,
            GCode::Motion(_) => 1,
            GCode::Plane(_) => 2,
            GCode::Incremental(_) => 3,
            GCode::ArcCentreAbsolute(_) => 4,
            GCode::FeedPerMinute => 5,
            GCode::Units(_) => 6,
            GCode::CutterCompensationOff => 7,
            GCode::ToolLength { .. } => 8,
            GCode::WorkOffset(_) => 12,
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

/// What a G code (in tenths) is under the dialect's `housekeeping` codes
/// (`"G5.1"`), or the construct it is refused as.
pub fn g_code(code: u32, housekeeping: &[&str]) -> Result<GCode, Construct> {
    let n = name('G', code);
    if housekeeping.contains(&n.as_str()) {
        return Ok(GCode::Housekeeping(code));
    }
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
        540 => GCode::WorkOffset(1),
        550 => GCode::WorkOffset(2),
        560 => GCode::WorkOffset(3),
        570 => GCode::WorkOffset(4),
        580 => GCode::WorkOffset(5),
        590 => GCode::WorkOffset(6),
        591 => GCode::WorkOffset(7),
        592 => GCode::WorkOffset(8),
        593 => GCode::WorkOffset(9),
        530 => GCode::MachineCoords,
        100 => GCode::SetOffsets,
        280 => GCode::Home {
            g30: false,
            store: false,
        },
        281 => GCode::Home {
            g30: false,
            store: true,
        },
        300 => GCode::Home {
            g30: true,
            store: false,
        },
        301 => GCode::Home {
            g30: true,
            store: true,
        },
        920..=923 => GCode::AxisOffset(code - 920),
        610 | 611 | 640 => GCode::PathControl(code),
        50..=53 => return Err(Construct::Spline(n)),
        930 => return Err(Construct::InverseTimeFeed),
        950 => return Err(Construct::FeedPerRevolution),
        410 | 411 | 420 | 421 => return Err(Construct::CutterCompensation(n)),
        150 | 160 => return Err(Construct::Polar(n)),
        541 | 520 => {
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
        /// An on-code whose S is a PWM duty on a valve (Marlin `M106 S128`).
        duty: Option<Duty>,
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

/// How an on-code's S word sets a valve's flow (`options::Pwm`): S `full`
/// is full duty, and the profile's `rate` is the flow at S `calibrated`
/// (its own on-code's S, `full` if it has none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Duty {
    pub full: f64,
    pub calibrated: f64,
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
    // A PWM duty is a valve's: an analog profile reads its own setpoint.
    let pwm = options
        .dialect
        .pwm
        .filter(|pwm| pwm.m == m && options.setpoint.is_none());
    let dispenser = |code: &super::options::DispenserCode, on: bool| MAction::Dispenser {
        on,
        timing: code.timing,
        uses_p: code.p.is_some(),
        uses_s: code.s.is_some() || pwm.is_some(),
        duty: pwm.filter(|_| on).map(|pwm| Duty {
            full: pwm.full,
            calibrated: code.s.map_or(pwm.full, |s| s.trunc().clamp(0.0, pwm.full)),
        }),
    };
    if let Some(code) = options.dispenser_on.iter().find(|c| c.matches(m, p)) {
        return Ok(dispenser(code, true));
    }
    if let Some(code) = options.dispenser_off.iter().find(|c| c.matches(m, p)) {
        return Ok(dispenser(code, false));
    }
    // A profile's setpoint and pump-axis codes come before the dialect's
    // housekeeping (Marlin's M82/M83 are housekeeping without a pump axis).
    if options.setpoint.as_ref().is_some_and(|s| s.m == Some(m)) {
        return Ok(MAction::Setpoint);
    }
    if matches!(m, 82 | 83) && options.pump_axis.is_some() {
        return Ok(MAction::PumpRelative(m == 83));
    }
    let n = format!("M{m}");
    if options.dialect.housekeeping.contains(&n.as_str()) {
        return Ok(MAction::Ignored(n));
    }
    if options.dialect.extra_end.contains(&m) {
        return Ok(MAction::End);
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
                    duty: None,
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
