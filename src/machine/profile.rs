//! Machine profiles (`docs/programs.md`, "Machine profiles"): everything that
//! differs between dispensing cells is data in a `machines/*.toml` file plus
//! a template, never code. A profile is read strictly (unknown keys are
//! refused) and validated as a whole: every missing or contradictory field is
//! reported with its dotted name and the line of the file it sits on.

use crate::gcode::canon::Timing;
use serde::{Deserialize, Deserializer};
use std::path::PathBuf;

/// A validated machine profile.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    /// The profile's name: its file stem (`linuxcnc-gantry`).
    #[serde(skip)]
    pub name: String,
    /// The file it was read from (empty for profiles built from text).
    #[serde(skip)]
    pub source: PathBuf,
    /// One line on what machine this is.
    pub description: String,
    /// Free text for the operator (shown in reports, never in programs).
    #[serde(default)]
    pub note: Option<String>,
    /// The G-code dialect; names the default template `templates/<dialect>.*`.
    pub dialect: String,
    /// The template file as written in the profile (relative to the profile's
    /// folder); `None`: the dialect's default.
    #[serde(rename = "template", default)]
    pub template_file: Option<String>,
    /// The template, resolved and read when the profile is loaded.
    #[serde(skip)]
    pub template: Template,
    pub program: ProgramFormat,
    pub envelope: Envelope,
    pub motion: Motion,
    pub dispenser: Dispenser,
    pub heights: Heights,
    pub fixture: Fixture,
    pub keepout: KeepOut,
    /// Accept feeds over 100 000 mm/min and rates over 10⁵ mm³/s (they are
    /// refused as implausible otherwise).
    #[serde(default)]
    pub unchecked_limits: bool,
}

/// A program template: where it was found and its text.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Template {
    pub path: PathBuf,
    pub text: String,
}

/// How comments are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CommentStyle {
    /// `(text)`: RS-274, LinuxCNC, Fanuc, grbl.
    Parens,
    /// `; text` to the end of the line: Marlin, grbl.
    Semicolon,
}

/// Text layout of the program.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProgramFormat {
    pub comment: CommentStyle,
    /// Digits after the decimal point of every coordinate, feed and dwell.
    pub decimals: u32,
    /// `N` word step on every block; `None`: no line numbers.
    #[serde(default)]
    pub line_number_step: Option<u32>,
    /// Program number for dialects that want one (`O1001`); `None`: none.
    #[serde(default)]
    pub program_number: Option<u32>,
    /// Wrap the program in `%` lines.
    pub percent: bool,
    /// The work offset the program selects before it moves (`G54`): the
    /// envelope and keep-out are checked in the coordinates it names.
    #[serde(default = "default_work_offset")]
    pub work_offset: String,
    /// Most digits of an `N` number (Fanuc: 5).
    #[serde(default = "default_sequence_digits")]
    pub sequence_digits: u32,
    /// Most digits of the program number (Fanuc `O`: 4).
    #[serde(default = "default_program_digits")]
    pub program_digits: u32,
}

fn default_work_offset() -> String {
    "G54".into()
}
fn default_sequence_digits() -> u32 {
    5
}
fn default_program_digits() -> u32 {
    4
}

/// The work envelope in machine coordinates, mm: `[min, max]` per axis.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Envelope {
    pub x: [f64; 2],
    pub y: [f64; 2],
    pub z: [f64; 2],
}

impl Envelope {
    /// The range of axis 0 (x), 1 (y) or 2 (z).
    pub fn axis(&self, axis: usize) -> [f64; 2] {
        [self.x, self.y, self.z][axis]
    }
}

/// Motion limits and the cornering model.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Motion {
    #[serde(rename = "max_feed")]
    pub max_feed_mm_per_min: f64,
    #[serde(rename = "rapid_feed")]
    pub rapid_feed_mm_per_min: f64,
    #[serde(rename = "max_accel")]
    pub max_accel_mm_per_s2: f64,
    /// grbl/Marlin junction deviation δ; LinuxCNC's `G64 P` tolerance.
    #[serde(rename = "junction_deviation")]
    pub junction_deviation_mm: f64,
    /// Smallest acceptable junction speed as a share of the feed.
    pub min_corner_speed_ratio: f64,
    #[serde(rename = "min_segment")]
    pub min_segment_mm: f64,
    /// Slowest dispensing feed, mm/min (a `valve` profile's feed follows
    /// from its rate and must lie in `min_feed..max_feed`).
    #[serde(rename = "min_feed", default)]
    pub min_feed_mm_per_min: f64,
    /// Feed of the last approach down to the dispensing height and of the
    /// snap-off lift, mm/min; default: the smaller of 600 and `max_feed`.
    #[serde(rename = "approach_feed", default)]
    pub approach_feed_mm_per_min: Option<f64>,
    /// The controller's arc-speed law: on an arc of radius r the head runs at
    /// most `sqrt(arc_accel_ratio · max_accel · r)`. Default per dialect
    /// (LinuxCNC's blendmath: 0.866; others 1).
    #[serde(default)]
    pub arc_accel_ratio: Option<f64>,
}

/// Arc-speed law defaults, by dialect (data, not code paths): LinuxCNC caps
/// arc speed at √(0.866·a·R) (its blendmath keeps the tangential half of the
/// acceleration budget at 30°).
const ARC_ACCEL_RATIO: &[(&str, f64)] = &[("linuxcnc", 0.866)];

/// Units of the dwell word.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DwellUnit {
    /// Seconds (LinuxCNC, grbl `G4 P`, Marlin `G4 S`, Fanuc `G04 X`).
    S,
    /// Milliseconds (Marlin `G4 P`).
    Ms,
}

/// What the program controls of the pump (`docs/programs.md`, Dispenser
/// kinds).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// On/off; the pump runs at its calibrated `rate`.
    #[default]
    Valve,
    /// On/off and a setpoint; rate = calibration(setpoint).
    Analog,
    /// A coordinated pump axis; volume = axis travel × `mm3_per_unit`.
    Axis,
}

/// How an `analog` dispenser's setpoint is written and what it delivers.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Analog {
    /// The block the setpoint word is added to (`M68 E0`); absent: the word
    /// goes into the on block (grbl `M4 S…`).
    #[serde(default)]
    pub command: Option<String>,
    /// The letter of the setpoint (`Q`, `S`).
    pub word: String,
    /// `[setpoint, mm³/s]` pairs, both increasing: linear between them;
    /// the first and last setpoints bound what may be commanded.
    pub calibration: Vec<[f64; 2]>,
    /// The controller scales the setpoint with the actual head speed (grbl
    /// laser mode `M4`): the bead stays constant through acceleration, and
    /// nothing flows while the head stands still.
    #[serde(default)]
    pub follows_speed: bool,
}

impl Analog {
    /// The rate (mm³/s) a setpoint delivers.
    pub fn rate(&self, setpoint: f64) -> f64 {
        interpolate(&self.calibration, setpoint, 0, 1)
    }

    /// The setpoints that may be commanded: the calibration's first and
    /// last.
    pub fn setpoint_range(&self) -> (f64, f64) {
        match (self.calibration.first(), self.calibration.last()) {
            (Some(a), Some(b)) => (a[0], b[0]),
            _ => (f64::NAN, f64::NAN),
        }
    }

    /// The setpoint that delivers `rate`.
    pub fn setpoint(&self, rate: f64) -> f64 {
        interpolate(&self.calibration, rate, 1, 0)
    }
}

/// Piecewise-linear through `table` from column `from` to column `to`,
/// extended linearly past the ends.
fn interpolate(table: &[[f64; 2]], x: f64, from: usize, to: usize) -> f64 {
    let n = table.len();
    if n < 2 {
        return f64::NAN;
    }
    let k = (1..n - 1).find(|&k| x <= table[k][from]).unwrap_or(n - 1);
    let (a, b) = (table[k - 1], table[k]);
    let t = (x - a[from]) / (b[from] - a[from]);
    a[to] + t * (b[to] - a[to])
}

/// An `axis` dispenser's pump axis.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PumpAxis {
    /// The axis letter (`E`, `A`, `W`).
    pub letter: String,
    /// Volume per unit of axis travel, mm³.
    pub mm3_per_unit: f64,
    /// Axis words are increments (Marlin `M83`, which the template sets);
    /// otherwise absolute positions.
    #[serde(default)]
    pub relative: bool,
}

/// The dispenser and how the program drives it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dispenser {
    #[serde(default)]
    pub kind: Kind,
    /// The block that opens the dispenser (`M64 P0`); an `axis` pump may
    /// have none.
    #[serde(default)]
    pub on: Option<String>,
    #[serde(deserialize_with = "timing", default = "immediate")]
    pub on_timing: Timing,
    /// The block that closes it (`M63 P0`).
    #[serde(default)]
    pub off: Option<String>,
    #[serde(deserialize_with = "timing", default = "immediate")]
    pub off_timing: Timing,
    #[serde(default)]
    pub analog: Option<Analog>,
    #[serde(default)]
    pub axis: Option<PumpAxis>,
    #[serde(rename = "rate_min")]
    pub rate_min_mm3_per_s: f64,
    #[serde(rename = "rate_max")]
    pub rate_max_mm3_per_s: f64,
    /// A `valve`'s calibrated rate while on: with the feed it fixes the bead.
    #[serde(rename = "rate")]
    pub rate_mm3_per_s: f64,
    #[serde(rename = "pre_flow")]
    pub pre_flow_s: f64,
    #[serde(rename = "post_flow")]
    pub post_flow_s: f64,
    #[serde(rename = "nozzle_radius")]
    pub nozzle_radius_mm: f64,
    /// The dwell command without its time word (`G4`, `G04`).
    pub dwell: String,
    /// The letter that carries the dwell time (`P`, `X`, `S`).
    pub dwell_word: String,
    pub dwell_unit: DwellUnit,
}

/// Heights above the part surface, mm.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Heights {
    #[serde(rename = "safe_z")]
    pub safe_z_mm: f64,
    #[serde(rename = "dispense_z")]
    pub dispense_z_mm: f64,
    /// A lift at the approach feed after each stroke, before the rapid, mm.
    #[serde(rename = "snap_off", default)]
    pub snap_off_mm: f64,
}

/// Where the product sits on the machine.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fixture {
    /// The product's origin in machine coordinates; `z` is the part surface.
    #[serde(rename = "origin")]
    pub origin_mm: [f64; 3],
    /// Rotation of the product about its origin, degrees counter-clockwise.
    #[serde(rename = "rotation")]
    pub rotation_deg: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeepOut {
    /// Distance kept between the bead edge (or nozzle) and any taboo zone.
    #[serde(rename = "clearance")]
    pub clearance_mm: f64,
}

fn immediate() -> Timing {
    Timing::Immediate
}

fn timing<'de, D: Deserializer<'de>>(d: D) -> Result<Timing, D::Error> {
    #[derive(Deserialize)]
    #[serde(rename_all = "kebab-case")]
    enum Name {
        Immediate,
        NextMotion,
    }
    Ok(match Name::deserialize(d)? {
        Name::Immediate => Timing::Immediate,
        Name::NextMotion => Timing::NextMotion,
    })
}

impl Profile {
    /// How far printing moves a length: ten units of the program's last
    /// digit (both ends of a line, an arc's centre too, round to
    /// `10^-decimals`). What the export plans must clear a limit by this
    /// much, so that `check` on the printed program agrees with it.
    pub fn print_margin_mm(&self) -> f64 {
        10.0 * 10f64.powi(-(self.program.decimals as i32))
    }

    /// The extension of the programs it runs: its template's (`ngc`,
    /// `gcode`, `nc`), else `nc`.
    pub fn program_extension(&self) -> &str {
        self.template
            .path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("nc")
    }

    /// Machine Z of the safe height (part surface + `safe_z`).
    pub fn safe_z_machine_mm(&self) -> f64 {
        self.fixture.origin_mm[2] + self.heights.safe_z_mm
    }

    /// Machine Z of the dispensing height (part surface + `dispense_z`).
    pub fn dispense_z_machine_mm(&self) -> f64 {
        self.fixture.origin_mm[2] + self.heights.dispense_z_mm
    }

    /// Feed of the approach and the snap-off, mm/min.
    pub fn approach_feed_mm_per_min(&self) -> f64 {
        self.motion
            .approach_feed_mm_per_min
            .unwrap_or(600f64.min(self.motion.max_feed_mm_per_min))
    }

    /// The acceleration that bounds the speed on arcs, mm/s²: the
    /// controller's arc-speed law times `max_accel`.
    pub fn arc_accel_mm_per_s2(&self) -> f64 {
        let ratio = self.motion.arc_accel_ratio.unwrap_or_else(|| {
            ARC_ACCEL_RATIO
                .iter()
                .find(|(d, _)| *d == self.dialect)
                .map_or(1.0, |(_, r)| *r)
        });
        ratio * self.motion.max_accel_mm_per_s2
    }

    /// Fastest dispensing speed the machine allows, mm/s.
    pub fn max_speed_mm_per_s(&self) -> f64 {
        self.motion.max_feed_mm_per_min / 60.0
    }

    /// Product coordinates to machine XY (spec step 1): rotate about the
    /// product origin, then place it at the fixture origin.
    pub fn to_machine(&self, p: crate::geom::Point) -> crate::geom::Point {
        let (s, c) = self.fixture.rotation_deg.to_radians().sin_cos();
        let [ox, oy, _] = self.fixture.origin_mm;
        [ox + c * p[0] - s * p[1], oy + s * p[0] + c * p[1]]
    }

    /// Machine XY back to product coordinates.
    pub fn to_product(&self, p: crate::geom::Point) -> crate::geom::Point {
        let (s, c) = self.fixture.rotation_deg.to_radians().sin_cos();
        let [ox, oy, _] = self.fixture.origin_mm;
        let (dx, dy) = (p[0] - ox, p[1] - oy);
        [c * dx + s * dy, -s * dx + c * dy]
    }
}
