//! LinuxCNC's own interpreter as the reference reader: runs `rs274 -g` on a
//! program and reads its canonical output (`STRAIGHT_FEED(...)`,
//! `ARC_FEED(...)`, ...) into the same canonical moves as ours
//! (ARCHITECTURE.md, "Boundaries": its moves are what our importer must reproduce).
//!
//! rs274 prints positions and feeds in the program's units at the time
//! (4 decimals) and follows `USE_LENGTH_UNITS`; this reader converts them to
//! mm, as `Canon` holds. `ARC_FEED(first_end, second_end, first_axis,
//! second_axis, rotation, axis_end, a, b, c[, u, v, w])` names the plane's
//! axes in LinuxCNC's order (XY: X,Y; XZ: Z,X; YZ: Y,Z); `rotation` is
//! positive counter-clockwise and counts turns (±1: less than one extra).

use super::canon::{Canon, Move, Plane, SourcePos, Timing};
use super::options::Units;
use std::io::Write;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Which canonical calls switch the dispenser.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rs274Dispenser {
    /// `START_SPINDLE_CLOCKWISE` / `..._COUNTERCLOCKWISE` on,
    /// `STOP_SPINDLE_TURNING` off, immediate (M3/M4/M5 as dispenser).
    Spindle,
    /// `SET_MOTION_OUTPUT_BIT(n)` / `CLEAR_...` at the next motion (M62/M63),
    /// `SET_AUX_OUTPUT_BIT(n)` / `CLEAR_...` at once (M64/M65).
    Output(u32),
}

/// What rs274 made of a program.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Rs274Output {
    /// Moves in mm; `pos.line` is the line of rs274's output, column 0.
    pub moves: Vec<Move>,
    /// Units in order of first use.
    pub units: Vec<Units>,
    /// rs274's own error, if it stopped on one (its message lines).
    pub error: Option<String>,
    /// Whether a work or G92 offset other than zero was in force: positions
    /// are then sums of two printed (rounded) numbers.
    pub offsets_used: bool,
}

/// Reads rs274's canonical output text. Fails on a call that moves the
/// machine in a way `Canon` cannot say (probe, tapping, splines, offsets).
pub fn read_output(text: &str, dispenser: Rs274Dispenser) -> Result<Rs274Output, String> {
    let mut out = Rs274Output::default();
    let mut unit_mm = 1.0;
    let mut feed = 0.0;
    let mut plane: Option<Plane> = None;
    let mut at = [0.0; 3];
    // rs274 prints positions in program coordinates: the work and G92
    // offsets (mm) make them machine coordinates, as `Canon` holds.
    let mut g5x = [0.0; 3];
    let mut g92 = [0.0; 3];
    // The A axis, read as the pump axis: its travel becomes `Canon::Pump`.
    let mut a_axis = 0.0;
    let mut messages = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let pos = SourcePos {
            line: k + 1,
            column: 0,
        };
        let Some((name, args)) = canon_call(line) else {
            if !line.trim().is_empty() && line.trim() != "executing" {
                messages.push(line.trim().to_string());
            }
            continue;
        };
        let numbers = || -> Result<Vec<f64>, String> {
            args.split(',')
                .map(|a| {
                    a.trim()
                        .parse::<f64>()
                        .map_err(|_| format!("line {}: {line}", k + 1))
                })
                .collect()
        };
        let need = |n: usize| -> Result<Vec<f64>, String> {
            let v = numbers()?;
            if v.len() < n {
                return Err(format!("line {}: expected {n} numbers: {line}", k + 1));
            }
            Ok(v)
        };
        let mm = |v: &[f64]| [0, 1, 2].map(|i| v[i] * unit_mm + g5x[i] + g92[i]);
        let canon = match name {
            "USE_LENGTH_UNITS" => {
                let units = if args.contains("INCHES") {
                    Units::Inch
                } else {
                    Units::Mm
                };
                unit_mm = units.mm();
                if !out.units.contains(&units) {
                    out.units.push(units);
                }
                None
            }
            "SET_FEED_RATE" => {
                feed = need(1)?[0] * unit_mm;
                None
            }
            "SELECT_PLANE" => {
                plane = if args.contains("XZ") {
                    Some(Plane::Xz)
                } else if args.contains("YZ") {
                    Some(Plane::Yz)
                } else {
                    None
                };
                None
            }
            "STRAIGHT_TRAVERSE" => Some(Canon::Rapid { to: mm(&need(3)?) }),
            "STRAIGHT_FEED" => {
                let v = need(3)?;
                let to = mm(&v);
                if let Some(&a) = v.get(3).filter(|a| **a != a_axis) {
                    let alone = to == at;
                    out.moves.push(Move {
                        canon: Canon::Pump {
                            travel: a - a_axis,
                            alone,
                            feed_per_min: feed / unit_mm,
                        },
                        pos,
                    });
                    a_axis = a;
                    if alone {
                        continue;
                    }
                }
                Some(Canon::Line {
                    to,
                    feed_mm_per_min: feed,
                })
            }
            "SET_AUX_OUTPUT_VALUE" => Some(Canon::Setpoint { value: need(2)?[1] }),
            "ARC_FEED" => Some(arc_feed(
                &need(6)?,
                plane,
                unit_mm,
                feed,
                at,
                [0, 1, 2].map(|i| g5x[i] + g92[i]),
            )),
            "DWELL" => Some(Canon::Dwell {
                seconds: need(1)?[0],
            }),
            "PROGRAM_STOP" | "OPTIONAL_PROGRAM_STOP" | "PROGRAM_END" => Some(Canon::Stop),
            "START_SPINDLE_CLOCKWISE"
            | "START_SPINDLE_COUNTERCLOCKWISE"
            | "STOP_SPINDLE_TURNING"
                if dispenser == Rs274Dispenser::Spindle =>
            {
                Some(Canon::Dispenser {
                    on: name.starts_with("START"),
                    timing: Timing::Immediate,
                })
            }
            "SET_MOTION_OUTPUT_BIT"
            | "CLEAR_MOTION_OUTPUT_BIT"
            | "SET_AUX_OUTPUT_BIT"
            | "CLEAR_AUX_OUTPUT_BIT" => match dispenser {
                Rs274Dispenser::Output(n) if need(1)?[0] == f64::from(n) => {
                    Some(Canon::Dispenser {
                        on: name.starts_with("SET"),
                        timing: if name.contains("MOTION") {
                            Timing::NextMotion
                        } else {
                            Timing::Immediate
                        },
                    })
                }
                _ => None,
            },
            "SET_G5X_OFFSET" => {
                let v = need(4)?;
                g5x = [v[1], v[2], v[3]].map(|x| x * unit_mm);
                out.offsets_used |= g5x != [0.0; 3];
                None
            }
            "SET_G92_OFFSET" => {
                let v = need(3)?;
                g92 = [v[0], v[1], v[2]].map(|x| x * unit_mm);
                out.offsets_used |= g92 != [0.0; 3];
                None
            }
            "SET_XY_ROTATION" => {
                if need(1)?[0] != 0.0 {
                    return Err(format!("line {}: XY rotation is not read: {line}", k + 1));
                }
                None
            }
            "STRAIGHT_PROBE" | "RIGID_TAP" | "START_SPEED_FEED_SYNC" => {
                return Err(format!("line {}: motion {name} is not read", k + 1));
            }
            other if other.ends_with("_FEED") && !other.starts_with("ENABLE") => {
                return Err(format!("line {}: motion {other} is not read", k + 1));
            }
            _ => None,
        };
        if let Some(canon) = canon {
            if let Some(to) = super::import::end_point(&canon) {
                at = to;
            }
            out.moves.push(Move { canon, pos });
        }
    }
    if !messages.is_empty() {
        out.error = Some(messages.join("\n"));
    }
    Ok(out)
}

/// `"   25 N0120  NAME(args)"` → `("NAME", "args")`.
fn canon_call(line: &str) -> Option<(&str, &str)> {
    let line = line.trim_start();
    let (seq, rest) = line.split_once(char::is_whitespace)?;
    if !seq.bytes().all(|c| c.is_ascii_digit()) {
        return None;
    }
    let rest = rest.trim_start();
    let (n, call) = rest.split_once(char::is_whitespace)?;
    if !n.starts_with('N') {
        return None;
    }
    let call = call.trim();
    let open = call.find('(')?;
    let name = &call[..open];
    if name.is_empty()
        || !name
            .bytes()
            .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == b'_')
    {
        return None;
    }
    let args = call[open + 1..].strip_suffix(')')?;
    Some((name, args))
}

fn arc_feed(
    v: &[f64],
    plane: Option<Plane>,
    unit_mm: f64,
    feed: f64,
    at: [f64; 3],
    offset: [f64; 3],
) -> Canon {
    // The plane's axes in LinuxCNC's order, and the one across it.
    let (first, second, across) = match plane {
        None => (0, 1, 2),
        Some(Plane::Xz) => (2, 0, 1),
        Some(Plane::Yz) => (1, 2, 0),
    };
    let [first_end, second_end, first_c, second_c, rotation, axis_end] = [
        v[0] * unit_mm + offset[first],
        v[1] * unit_mm + offset[second],
        v[2] * unit_mm + offset[first],
        v[3] * unit_mm + offset[second],
        v[4] * unit_mm,
        v[5] * unit_mm + offset[across],
    ];
    let rotation = rotation / unit_mm;
    let clockwise = rotation < 0.0;
    let turns = (rotation.abs().round() as u32).saturating_sub(1);
    match plane {
        None => Canon::Arc {
            to: [first_end, second_end, axis_end],
            center: [first_c, second_c],
            clockwise,
            turns,
            feed_mm_per_min: feed,
        },
        Some(Plane::Xz) => Canon::ArcOffPlane {
            plane: Plane::Xz,
            to: [second_end, axis_end, first_end],
            center: [second_c, at[1], first_c],
            clockwise,
            turns,
            feed_mm_per_min: feed,
        },
        Some(Plane::Yz) => Canon::ArcOffPlane {
            plane: Plane::Yz,
            to: [axis_end, first_end, second_end],
            center: [at[0], first_c, second_c],
            clockwise,
            turns,
            feed_mm_per_min: feed,
        },
    }
}

/// Runs `rs274 -g` on `program` (with a tool table of tools 1 to 99, so that
/// tool changes run standalone, and a fresh parameter file each time) and
/// reads its output. `None` when `rs274`
/// is not installed; `Some(Err)` when it could not be run or read.
pub fn run(
    program: &std::path::Path,
    dispenser: Rs274Dispenser,
) -> Option<Result<Rs274Output, String>> {
    match run_raw(program) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
        Err(e) => Some(Err(format!("rs274: {e}"))),
        Ok((text, status_ok)) => Some(read_output(&text, dispenser).map(|mut out| {
            if !status_ok && out.error.is_none() {
                let tail: Vec<&str> = text.lines().rev().take(3).collect();
                out.error = Some(format!(
                    "rs274 exited with an error; its last lines: {tail:?}"
                ));
            }
            out
        })),
    }
}

/// Whether `rs274` can be started.
pub fn available() -> bool {
    Command::new("rs274")
        .arg("-h")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok()
}

/// Runs rs274 once more when it dies from a signal: seen here as a rare
/// SIGBUS under parallel load, which says nothing about the program.
fn run_raw(program: &std::path::Path) -> std::io::Result<(String, bool)> {
    let mut last = run_once(program)?;
    for _ in 0..3 {
        if !last.2 {
            break;
        }
        last = run_once(program)?;
    }
    Ok((last.0, last.1))
}

/// One run: the output, whether it succeeded, and whether a signal killed it.
fn run_once(program: &std::path::Path) -> std::io::Result<(String, bool, bool)> {
    let mut tools = tempfile::NamedTempFile::new()?;
    for t in 1..=99 {
        writeln!(tools, "T{t} P{t} Z0 D0 ;")?;
    }
    tools.flush()?;
    // The same fresh parameter file every run: LinuxCNC's defaults, all
    // zero but the selected coordinate system 5220 = 1 (G54).
    let mut var = tempfile::NamedTempFile::new()?;
    for n in (5161..=5169).chain(5181..=5189).chain(5210..=5390) {
        writeln!(var, "{n}\t{:.6}", if n == 5220 { 1.0 } else { 0.0 })?;
    }
    var.flush()?;
    let stdout = tempfile::NamedTempFile::new()?;
    let stderr = tempfile::NamedTempFile::new()?;
    // rs274 reads and writes its parameter file in the working folder, so
    // runs side by side (parallel tests) each get a folder of their own.
    let workdir = tempfile::tempdir()?;
    let program = std::path::absolute(program)?;
    let mut child = Command::new("rs274")
        .current_dir(workdir.path())
        .arg("-t")
        .arg(tools.path())
        .arg("-v")
        .arg(var.path())
        .arg("-g")
        .arg(&program)
        .stdin(Stdio::null())
        .stdout(stdout.reopen()?)
        .stderr(stderr.reopen()?)
        .spawn()?;
    // Programs with loops may never end in rs274: give up after a while.
    let deadline = Instant::now() + Duration::from_secs(30);
    let status = loop {
        if let Some(status) = child.try_wait()? {
            break Some(status);
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let mut bytes = std::fs::read(stdout.path())?;
    bytes.extend(std::fs::read(stderr.path())?);
    let text = String::from_utf8_lossy(&bytes).into_owned();
    let ok = status.is_some_and(|s| s.success());
    let signalled = status.is_some_and(|s| s.code().is_none());
    let text = if ok {
        text
    } else {
        format!("{text}\n(exit status {status:?})")
    };
    Ok((text, ok, signalled))
}
