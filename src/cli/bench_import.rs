//! `timplan bench-import [--lines N] [--blocks N] [--machine M] [--json]`:
//! the time to read programs back (`docs/programs.md`, Import; issue 16: a
//! 1-million-line program in under 2 s, an O-word loop that executes
//! 1 million blocks in under 3 s). Two programs are typed out in memory for
//! the profile: a plain one of N `G1` lines (a fine serpentine, dispenser
//! on), and a `while` loop whose body computes each point with
//! expressions. Each is read as `timplan import` reads it (the importer,
//! then the as-run path); the plain one also by the parser alone. The
//! baseline, timed in the same run, tokenizes the plain program's words
//! and parses their numbers with `str::parse`, which no reader can beat:
//! the import's speed is given as a ratio to it (of thread CPU time where
//! it can be read), so that a busy machine does not hide a change.

use super::{Outcome, inputs};
use anyhow::{Result, bail};
use std::time::Instant;
use timplan::gcode::parse::parse_line;
use timplan::machine::{Profile, read_program};

#[derive(clap::Args)]
pub struct Args {
    /// Lines of the plain program.
    #[arg(long, default_value_t = 1_000_000)]
    lines: usize,
    /// Blocks the O-word loop executes (about; the count read is printed).
    #[arg(long, default_value_t = 1_000_000)]
    blocks: usize,
    /// The machine profile the programs are written for.
    #[arg(long, default_value = "linuxcnc-gantry")]
    machine: String,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

/// Points per serpentine row, and their spacing (mm).
const ROW: usize = 1000;
const STEP_MM: f64 = 0.04;

/// Where the profile's product origin is, and the dispenser's blocks.
struct Frame {
    origin: [f64; 3],
    on: String,
    off: String,
}

impl Frame {
    fn of(profile: &Profile) -> Result<Frame> {
        let d = &profile.dispenser;
        let (Some(on), Some(off)) = (d.on.as_ref(), d.off.as_ref()) else {
            bail!(
                "{}: the benchmark's programs switch the dispenser with its on and off \
                 commands, and this profile has none",
                profile.name
            );
        };
        Ok(Frame {
            origin: profile.fixture.origin_mm,
            on: on.clone(),
            off: off.clone(),
        })
    }

    fn head(&self) -> String {
        let [x, y, z] = self.origin;
        format!(
            "G21 G90 G17 G94\nG0 Z{}\nG0 X{} Y{}\nG1 Z{} F600\n{}\n",
            z + 10.0,
            x + 5.0,
            y + 5.0,
            z + 0.8,
            self.on
        )
    }

    fn tail(&self) -> String {
        format!("{}\nG0 Z{}\nM2\n", self.off, self.origin[2] + 10.0)
    }
}

/// `lines` lines in all: a serpentine of `G1` moves 0.04 mm apart.
fn plain_program(frame: &Frame, lines: usize) -> String {
    let mut text = frame.head();
    let body = lines.saturating_sub(text.lines().count() + 3);
    let [x0, y0, _] = frame.origin.map(|c| c + 5.0);
    for k in 0..body {
        let (row, col) = (k / ROW, k % ROW);
        let col = if row % 2 == 0 { col } else { ROW - 1 - col };
        let x = x0 + col as f64 * STEP_MM;
        let y = y0 + row as f64 * STEP_MM;
        if k == 0 {
            text += &format!("G1 X{x:.3} Y{y:.3} F1200\n");
        } else {
            text += &format!("G1 X{x:.3} Y{y:.3}\n");
        }
    }
    text + &frame.tail()
}

/// Lines the loop runs per pass: `while`, the move, the count, `endwhile`.
const BLOCKS_PER_PASS: usize = 4;

/// A `while` loop of about `blocks` blocks executed, each pass one move
/// whose end point is computed from the pass count.
fn loop_program(frame: &Frame, blocks: usize) -> String {
    let passes = blocks / BLOCKS_PER_PASS;
    let [x0, y0, _] = frame.origin.map(|c| c + 5.0);
    frame.head()
        + &format!(
            "#<i> = 0\n\
             o100 while [#<i> LT {passes}]\n\
             G1 X[{x0} + [#<i> MOD {ROW}] * {STEP_MM}] Y[{y0} + FIX[#<i> / {ROW}] * {STEP_MM}] F1200\n\
             #<i> = [#<i> + 1]\n\
             o100 endwhile\n"
        )
        + &frame.tail()
}

/// The baseline: every word's number parsed by `str::parse`, per line.
fn tokenize(text: &str) -> (usize, f64) {
    let mut words = 0;
    let mut sum = 0.0;
    for line in text.lines() {
        for word in line.split_ascii_whitespace() {
            if let Ok(v) = word[1..].parse::<f64>() {
                sum += v;
                words += 1;
            }
        }
    }
    (words, sum)
}

/// Wall and thread-CPU seconds of `f`, and its result.
fn timed<T>(f: impl FnOnce() -> T) -> (T, f64, Option<f64>) {
    let cpu = timplan::clock::thread_cpu_seconds();
    let start = Instant::now();
    let out = f();
    let wall = start.elapsed().as_secs_f64();
    let cpu = cpu.and_then(|a| timplan::clock::thread_cpu_seconds().map(|b| b - a));
    (out, wall, cpu)
}

pub fn run(args: Args) -> Result<Outcome> {
    let profile = inputs::profile(&args.machine)?;
    let frame = Frame::of(&profile)?;
    let plain = plain_program(&frame, args.lines);
    let looped = loop_program(&frame, args.blocks);
    let lines = plain.lines().count();

    let ((words, _), base_s, base_cpu) = timed(|| tokenize(&plain));
    let (parsed, parse_s, parse_cpu) = timed(|| {
        plain
            .lines()
            .enumerate()
            .filter(|(k, l)| parse_line(l.as_bytes(), k + 1).is_ok())
            .count()
    });
    if parsed != lines {
        bail!("the plain program does not parse: {parsed} of {lines} lines read");
    }
    let (plain_read, plain_s, plain_cpu) = timed(|| read_program(&plain, &profile, f64::INFINITY));
    let (plain_import, _) = plain_read?;
    let (loop_read, loop_s, loop_cpu) = timed(|| read_program(&looped, &profile, f64::INFINITY));
    let (loop_import, _) = loop_read?;
    let blocks = loop_import.summary.blocks_executed;
    // Thread CPU time where it can be read: a busy machine inflates wall time
    // unevenly between the baseline and the reader.
    let ratio = |wall: f64, cpu: Option<f64>| match (cpu, base_cpu) {
        (Some(c), Some(b)) if b > 0.0 => c / b,
        _ => wall / base_s,
    };
    if args.json {
        println!(
            "{}",
            serde_json::json!({
                "machine": profile.name,
                "baseline": {"lines": lines, "words": words, "seconds": base_s, "cpu_seconds": base_cpu},
                "parse": {"lines": lines, "seconds": parse_s, "cpu_seconds": parse_cpu, "ratio": ratio(parse_s, parse_cpu)},
                "plain": {"lines": lines, "moves": plain_import.moves.len(), "seconds": plain_s, "cpu_seconds": plain_cpu, "ratio": ratio(plain_s, plain_cpu), "target_seconds": 2.0},
                "loop": {"blocks_executed": blocks, "moves": loop_import.moves.len(), "seconds": loop_s, "cpu_seconds": loop_cpu, "ratio": ratio(loop_s, loop_cpu), "target_seconds": 3.0},
            })
        );
        return Ok(Outcome::Ok);
    }
    let cpu = |c: Option<f64>| c.map_or(String::new(), |c| format!(", CPU {c:.3} s"));
    println!(
        "{}: programs read as `timplan import` reads them",
        profile.name
    );
    println!(
        "  baseline (words' numbers by str::parse): {lines} lines in {base_s:.3} s{} = {:.2} M lines/s",
        cpu(base_cpu),
        lines as f64 / base_s / 1e6
    );
    println!(
        "  parse alone: {parse_s:.3} s{} = {:.1}× the baseline",
        cpu(parse_cpu),
        ratio(parse_s, parse_cpu)
    );
    println!(
        "  plain program, {lines} lines, {} moves: {plain_s:.3} s{} = {:.1}× the baseline (target < 2 s)",
        plain_import.moves.len(),
        cpu(plain_cpu),
        ratio(plain_s, plain_cpu)
    );
    println!(
        "  O-word loop, {blocks} blocks executed, {} moves: {loop_s:.3} s{} = {:.1}× the baseline (target < 3 s)",
        loop_import.moves.len(),
        cpu(loop_cpu),
        ratio(loop_s, loop_cpu)
    );
    Ok(Outcome::Ok)
}
