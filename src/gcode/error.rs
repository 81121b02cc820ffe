//! What can go wrong when a program is read: every error names the line and
//! column (1-based, columns in characters) and, for the constructs the
//! importer refuses, the construct by its name (`docs/programs.md`, Import:
//! "an importer must never guess a path").

use super::canon::SourcePos;

/// A program that could not be read, and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("line {}, column {}: {kind}", .pos.line, .pos.column)]
pub struct GcodeError {
    pub pos: SourcePos,
    pub kind: ErrorKind,
}

/// Why a program could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ErrorKind {
    /// A construct that is valid G-code somewhere but that the importer
    /// does not follow, so it cannot know the path.
    #[error("{construct} is not supported by the importer (it would have to guess the path)")]
    Refused { construct: Construct },
    /// The text is not G-code as the parser reads it.
    #[error("{0}")]
    Syntax(String),
    /// A Marlin `*checksum` that does not match its line.
    #[error(
        "checksum *{given} does not match the line: the XOR of the bytes before '*' is {computed}"
    )]
    Checksum { given: u32, computed: u8 },
    /// Valid words that make no sense together or in the modal state
    /// (two motions in one block, an arc whose end is off its circle, ...).
    #[error("{0}")]
    Invalid(String),
}

/// The constructs the importer refuses by name (`docs/programs.md`, Import).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Construct {
    /// `o<name> call` of a subroutine that is not in the program (LinuxCNC
    /// would look for a file of that name).
    SubroutineFile(String),
    /// A predefined parameter the importer does not know (`#<_hal[...]>`).
    Parameter(String),
    /// `G15`/`G16`, and LinuxCNC's `@radius ^angle` words.
    Polar(String),
    /// `G5`, `G5.1`, `G5.2`.
    Spline(String),
    /// G2/G3 in the XZ or YZ plane while the dispenser lays material.
    ArcOutsideXy(String),
    /// `G93`.
    InverseTimeFeed,
    /// `G95`.
    FeedPerRevolution,
    /// `G41`, `G42`, `G41.1`, `G42.1`.
    CutterCompensation(String),
    /// `G10 L1`, `G10 L10`, rotated work offsets, `G52`, ...
    CoordinateSystem(String),
    /// `G73`, `G76`, `G81`–`G89`.
    CannedCycle(String),
    /// Any other G code.
    GCode(String),
    /// Any other M code.
    MCode(String),
    /// Axis words other than X, Y, Z (`A`, `B`, `C`, `U`, `V`, `W`, Marlin's `E`).
    Axis(char),
    /// A letter with no meaning here (`D`, `L`, ...).
    Letter(char),
    /// `F` in the block that changes units: LinuxCNC reads it in the old
    /// units, grbl in the new.
    FeedWithUnitChange,
    /// A dispensing move before any move set X and Y: its start is unknown.
    UnknownStart,
    /// More blocks executed than the limit: a loop that may never end.
    BlockLimit(u64),
}

impl Construct {
    /// A short, stable name of the kind of construct, for counting.
    pub fn category(&self) -> &'static str {
        match self {
            Construct::SubroutineFile(_) => "subroutine file",
            Construct::Parameter(_) => "predefined parameter",
            Construct::Polar(_) => "polar coordinates",
            Construct::Spline(_) => "spline",
            Construct::ArcOutsideXy(_) => "arc outside the XY plane",
            Construct::InverseTimeFeed => "inverse-time feed",
            Construct::FeedPerRevolution => "feed per revolution",
            Construct::CutterCompensation(_) => "cutter compensation",
            Construct::CoordinateSystem(_) => "coordinate-system change",
            Construct::CannedCycle(_) => "canned cycle",
            Construct::GCode(_) => "unsupported G code",
            Construct::MCode(_) => "unsupported M code",
            Construct::Axis(_) => "axis other than X, Y, Z",
            Construct::Letter(_) => "unknown letter",
            Construct::FeedWithUnitChange => "F with a change of units",
            Construct::UnknownStart => "dispensing from an unknown position",
            Construct::BlockLimit(_) => "block limit",
        }
    }
}

impl std::fmt::Display for Construct {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Construct::SubroutineFile(s) => {
                write!(
                    f,
                    "a call of {s}, which is not defined in the program (a subroutine file)"
                )
            }
            Construct::Parameter(m) => write!(f, "parameter: {m}"),
            Construct::Polar(c) => write!(f, "polar coordinates ({c})"),
            Construct::Spline(c) => write!(f, "spline {c}"),
            Construct::ArcOutsideXy(c) => write!(
                f,
                "arc outside the XY plane ({c}) while the dispenser is on"
            ),
            Construct::InverseTimeFeed => write!(f, "inverse-time feed mode G93"),
            Construct::FeedPerRevolution => write!(f, "feed per revolution mode G95"),
            Construct::CutterCompensation(c) => write!(f, "cutter radius compensation {c}"),
            Construct::CoordinateSystem(c) => write!(f, "coordinate-system change {c}"),
            Construct::CannedCycle(c) => write!(f, "canned cycle {c}"),
            Construct::GCode(c) => write!(f, "G code {c}"),
            Construct::MCode(c) => write!(f, "M code {c}"),
            Construct::Axis(a) => write!(f, "axis {a} (only X, Y, Z are read)"),
            Construct::Letter(l) => write!(f, "word letter {l}"),
            Construct::FeedWithUnitChange => write!(
                f,
                "F in the block that changes units (controllers disagree on its unit; \
                 put G20/G21 on a line of its own)"
            ),
            Construct::UnknownStart => write!(
                f,
                "a dispensing move before any absolute move set X and Y (its start is unknown)"
            ),
            Construct::BlockLimit(n) => write!(
                f,
                "a program that runs more than {n} blocks (a loop that may never end; \
                 the limit is a read option)"
            ),
        }
    }
}

impl GcodeError {
    pub(crate) fn refused(pos: SourcePos, construct: Construct) -> GcodeError {
        GcodeError {
            pos,
            kind: ErrorKind::Refused { construct },
        }
    }

    pub(crate) fn syntax(pos: SourcePos, message: impl Into<String>) -> GcodeError {
        GcodeError {
            pos,
            kind: ErrorKind::Syntax(message.into()),
        }
    }

    pub(crate) fn invalid(pos: SourcePos, message: impl Into<String>) -> GcodeError {
        GcodeError {
            pos,
            kind: ErrorKind::Invalid(message.into()),
        }
    }

    /// The refused construct, if that is what the error is.
    pub fn construct(&self) -> Option<&Construct> {
        match &self.kind {
            ErrorKind::Refused { construct } => Some(construct),
            _ => None,
        }
    }
}
