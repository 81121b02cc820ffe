//! Checking an existing program (`docs/programs.md`: "`timplan check` prints
//! the same report for a path or for an existing program"). The program is
//! read with the importer under the profile, and the checks that make sense
//! for a program as written run on its own canonical moves: corners at its
//! own feeds, segments, keep-out, envelope; plus its cycle time and what it
//! lays, in product coordinates for the model.

use super::as_run::{AsRun, as_run};
use super::checks;
use super::corners::{interior_angle, junction_speed};
use super::cycle::{CycleTime, cycle_time};
use super::envelope::check_envelope;
use super::geometry::{arc_tangent, unit};
use super::keepout::{check_keepout, taboo_zones};
use super::profile::Profile;
use super::report::Check;
use super::segments::ShortSegment;
use super::selfcheck::read_options;
use crate::gcode::arc;
use crate::gcode::canon::{Canon, Move};
use crate::gcode::error::GcodeError;
use crate::gcode::import::{CanonStroke, Import, end_point, import_program};
use crate::path::Path;
use crate::product::Product;
use serde::Serialize;

/// A junction of a program's stroke where the head slows below the ratio.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProgramCorner {
    pub stroke: usize,
    /// The program line of the move that leaves the corner.
    pub line: usize,
    /// Machine coordinates.
    pub at: [f64; 3],
    pub interior_angle_deg: f64,
    pub junction_speed_mm_per_s: f64,
    pub feed_speed_mm_per_s: f64,
    pub over_deposit: Option<f64>,
}

impl std::fmt::Display for ProgramCorner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "line {} (stroke {}) at ({:.3}, {:.3}): interior angle {:.1}°, junction speed {:.2} mm/s = {:.2} of the feed, ",
            self.line,
            self.stroke,
            self.at[0],
            self.at[1],
            self.interior_angle_deg,
            self.junction_speed_mm_per_s,
            self.junction_speed_mm_per_s / self.feed_speed_mm_per_s
        )?;
        match self.over_deposit {
            Some(x) => write!(f, "lays about {x:.1}× the material"),
            None => write!(f, "the head stops there with the dispenser on"),
        }
    }
}

/// What `check_program` found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProgramReport {
    pub machine: String,
    pub strokes: usize,
    /// The distinct feeds of the dispensing moves, mm/min.
    pub feeds_mm_per_min: Vec<f64>,
    /// What the program lays, read from the program itself (its setpoint,
    /// its pump-axis words, or a valve's rate and its feed): along the
    /// strokes and standing still.
    pub bead_mm3: f64,
    pub dots_mm3: f64,
    /// The setpoints it commands, in order of first use.
    pub setpoints: Vec<f64>,
    pub cycle: CycleTime,
    pub checks: Vec<Check>,
    /// Words the reader accepted and ignored, with counts.
    pub ignored: Vec<(String, usize)>,
}

impl ProgramReport {
    pub fn passed(&self) -> bool {
        self.checks.iter().all(|c| c.passed)
    }
}

impl std::fmt::Display for ProgramReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "machine: {}", self.machine)?;
        writeln!(
            f,
            "strokes: {}, feeds {:?} mm/min{}",
            self.strokes,
            self.feeds_mm_per_min,
            if self.setpoints.is_empty() {
                String::new()
            } else {
                format!(", setpoints {:?}", self.setpoints)
            }
        )?;
        writeln!(
            f,
            "amount: bead {:.3} mm³ + dwells {:.3} mm³ = {:.3} mm³",
            self.bead_mm3,
            self.dots_mm3,
            self.bead_mm3 + self.dots_mm3
        )?;
        let c = &self.cycle;
        writeln!(
            f,
            "cycle time: {:.2} s (feed {:.2} s, rapids {:.2} s, dwells {:.2} s)",
            c.total_s, c.feed_s, c.rapid_s, c.dwell_s
        )?;
        if !self.ignored.is_empty() {
            let words: Vec<String> = self
                .ignored
                .iter()
                .map(|(w, n)| format!("{w} ×{n}"))
                .collect();
            writeln!(f, "ignored: {}", words.join(", "))?;
        }
        writeln!(f, "checks:")?;
        for check in &self.checks {
            write!(f, "{check}")?;
        }
        write!(
            f,
            "{}",
            if self.passed() {
                "every check passed"
            } else {
                "the program fails a check"
            }
        )
    }
}

/// Reads `text` under the profile and checks it. Returns the report and what
/// the program lays as a path in product coordinates (the fixture undone).
pub fn check_program(
    product: &Product,
    text: &str,
    profile: &Profile,
) -> Result<(ProgramReport, Path), CheckProgramError> {
    let (import, as_run) = read_program(text, profile, product.domain.cell / 4.0)?;
    let moves: Vec<Canon> = import.moves.iter().map(|m| m.canon.clone()).collect();
    let describe = |i: usize| {
        import
            .moves
            .get(i)
            .map_or(format!("move {i}"), |m| format!("line {}", m.pos.line))
    };
    let m = &profile.motion;
    let strokes = &import.dispensing.strokes;

    let corners: Vec<ProgramCorner> = strokes
        .iter()
        .enumerate()
        .flat_map(|(s, st)| slow_junctions(s, st, profile))
        .collect();
    let short: Vec<ShortSegment> = strokes
        .iter()
        .enumerate()
        .flat_map(|(s, st)| {
            pieces(st)
                .filter(|(_, len, _)| *len < m.min_segment_mm)
                .map(move |(mv, len, _)| ShortSegment {
                    stroke: s,
                    at: format!("line {}", mv.pos.line),
                    length_mm: len,
                    min_segment_mm: m.min_segment_mm,
                    margin_mm: 0.0,
                })
        })
        .collect();
    let unknown = moves_from_unknown_xy(&moves);
    let zones = taboo_zones(product, profile);
    let keepout = check_keepout(
        &moves,
        &zones,
        product.process.bead_width_mm,
        profile,
        unknown,
        &describe,
    );
    let envelope = check_envelope(&moves, &profile.envelope, unknown, &describe);
    let checks = vec![
        Check::from_violations(
            "corners",
            &corners,
            format!(
                "every junction keeps at least {} of the feed",
                m.min_corner_speed_ratio
            ),
            format!(
                "{} corner(s) slow the head below {} of the feed",
                corners.len(),
                m.min_corner_speed_ratio
            ),
        ),
        checks::segments(&short, m),
        checks::keepout(&keepout, zones.len(), profile),
        checks::envelope(&envelope, &profile.envelope),
    ];
    let mut feeds: Vec<f64> = strokes
        .iter()
        .flat_map(|s| s.moves.iter().filter_map(|m| feed_of(&m.canon)))
        .collect();
    feeds.sort_by(f64::total_cmp);
    feeds.dedup();
    let mut setpoints: Vec<f64> = Vec::new();
    for m in &moves {
        if let Canon::Setpoint { value } = m
            && !setpoints.contains(value)
        {
            setpoints.push(*value);
        }
    }
    let report = ProgramReport {
        machine: profile.name.clone(),
        strokes: strokes.len(),
        feeds_mm_per_min: feeds,
        bead_mm3: as_run.bead_mm3,
        dots_mm3: as_run.dots_mm3,
        setpoints,
        cycle: cycle_time(&moves, profile, (unknown + 1).min(moves.len())),
        checks,
        ignored: import
            .summary
            .ignored
            .iter()
            .map(|(w, n)| (w.clone(), *n))
            .collect(),
    };
    Ok((report, as_run.path))
}

/// Reads a program under `profile` (`docs/programs.md`, "Reading a program
/// back"): its canonical moves, and the as-run path they lay, in product
/// coordinates, cut into pieces of at most `piece_mm`. A program that makes
/// no motion at all is refused.
pub fn read_program(
    text: &str,
    profile: &Profile,
    piece_mm: f64,
) -> Result<(Import, AsRun), CheckProgramError> {
    let options = read_options(profile).map_err(CheckProgramError::Profile)?;
    let import = import_program(text.as_bytes(), &options)?;
    if !import.moves.iter().any(|m| end_point(&m.canon).is_some()) {
        return Err(CheckProgramError::NoMotion);
    }
    let moves: Vec<Canon> = import.moves.iter().map(|m| m.canon.clone()).collect();
    let as_run = as_run(&moves, profile, piece_mm).map_err(|e| {
        let line = import.moves.get(e.index).map_or(0, |m| m.pos.line);
        CheckProgramError::Amount(format!("line {line}: {}", e.message))
    })?;
    Ok((import, as_run))
}

/// Why a program could not be checked at all.
#[derive(Debug, thiserror::Error)]
pub enum CheckProgramError {
    #[error("{0}")]
    Profile(String),
    #[error(transparent)]
    Read(#[from] GcodeError),
    #[error("the program makes no motion at all: there is nothing to read")]
    NoMotion,
    #[error("{0}")]
    Amount(String),
}

/// How many leading moves start from wherever the head stood: those that
/// leave X and Y where the reader assumes them moved Z only, up to the first
/// that leaves X = Y = 0. Their positions are not known, so checks and
/// timing start after them.
pub fn moves_from_unknown_xy(moves: &[Canon]) -> usize {
    moves
        .iter()
        .position(|c| match c {
            Canon::Rapid { to } | Canon::Line { to, .. } | Canon::Arc { to, .. } => {
                to[0] != 0.0 || to[1] != 0.0
            }
            _ => false,
        })
        .unwrap_or(moves.len())
}

fn feed_of(c: &Canon) -> Option<f64> {
    match c {
        Canon::Line {
            feed_mm_per_min, ..
        }
        | Canon::Arc {
            feed_mm_per_min, ..
        } => Some(*feed_mm_per_min),
        _ => None,
    }
}

/// Directions of travel where a move starts and where it ends.
type Directions = (Option<[f64; 2]>, Option<[f64; 2]>);

/// Each move of a stroke with its XY length and its directions of travel.
fn pieces(stroke: &CanonStroke) -> impl Iterator<Item = (&Move, f64, Directions)> {
    let mut at = [stroke.start[0], stroke.start[1]];
    stroke.moves.iter().map(move |m| {
        let from = at;
        let (len, dirs) = match m.canon {
            Canon::Line { to, .. } => {
                at = [to[0], to[1]];
                let d = unit([to[0] - from[0], to[1] - from[1]]);
                (crate::geom::dist(from, at), (d, d))
            }
            Canon::Arc {
                to,
                center,
                clockwise,
                turns,
                ..
            } => {
                at = [to[0], to[1]];
                (
                    arc::plane_length(from, at, center, clockwise, turns),
                    (
                        arc_tangent(from, center, clockwise),
                        arc_tangent(at, center, clockwise),
                    ),
                )
            }
            _ => (0.0, (None, None)),
        };
        (m, len, dirs)
    })
}

fn slow_junctions(s: usize, stroke: &CanonStroke, profile: &Profile) -> Vec<ProgramCorner> {
    let m = &profile.motion;
    let list: Vec<_> = pieces(stroke).filter(|(_, len, _)| *len > 1e-12).collect();
    let mut out = Vec::new();
    for w in list.windows(2) {
        let ((prev, _, (_, leave)), (next, _, (arrive, _))) = (&w[0], &w[1]);
        let (Some(l), Some(a), Some(f0), Some(f1)) =
            (*leave, *arrive, feed_of(&prev.canon), feed_of(&next.canon))
        else {
            continue;
        };
        let v = f0.min(f1) / 60.0;
        let theta = interior_angle(l, a);
        let vj = junction_speed(theta, m.max_accel_mm_per_s2, m.junction_deviation_mm).min(v);
        if vj < m.min_corner_speed_ratio * v {
            let at = match prev.canon {
                Canon::Line { to, .. } | Canon::Arc { to, .. } => to,
                _ => stroke.start,
            };
            out.push(ProgramCorner {
                stroke: s,
                line: next.pos.line,
                at,
                interior_angle_deg: theta.to_degrees(),
                junction_speed_mm_per_s: vj,
                feed_speed_mm_per_s: v,
                over_deposit: (vj > 0.0).then(|| v / vj),
            });
        }
    }
    out
}
