//! Checking a profile as a whole: ranges, contradictions between fields, and
//! the command strings that the program will contain verbatim. Each problem
//! names the field by its dotted TOML name; `locate` adds the line.

use super::profile::{Kind, Profile};
use super::selfcheck;
use crate::gcode::canon::Timing;

/// One thing wrong with a profile: the dotted field name and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    pub field: String,
    pub message: String,
}

/// Every problem of a parsed profile, in field order; empty when it is usable.
pub fn problems(p: &Profile) -> Vec<Problem> {
    let mut out = Vec::new();
    let mut bad = |field: &str, message: String| {
        out.push(Problem {
            field: field.to_string(),
            message,
        })
    };

    if p.dialect.is_empty()
        || !p
            .dialect
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-' || c == '_')
    {
        bad(
            "dialect",
            format!(
                "{:?} is not a dialect name (lower-case letters, digits, '-', '_'; it names templates/<dialect>.*)",
                p.dialect
            ),
        );
    }

    // Below 3 decimals the rounding of arc ends and centres exceeds what
    // controllers accept as the same radius; above 6 it says nothing.
    if !(3..=6).contains(&p.program.decimals) {
        bad(
            "program.decimals",
            format!("must be 3 to 6, got {}", p.program.decimals),
        );
    }
    super::plausible::program_numbers(p, &mut bad);
    if p.program.line_number_step == Some(0) {
        bad(
            "program.line_number_step",
            "must be at least 1 (leave it out for no line numbers)".into(),
        );
    }

    for (axis, name) in ["x", "y", "z"].iter().enumerate() {
        let [lo, hi] = p.envelope.axis(axis);
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            bad(
                &format!("envelope.{name}"),
                format!("must be [min, max] with min < max, got [{lo}, {hi}]"),
            );
        }
    }

    let m = &p.motion;
    positive(&mut bad, "motion.max_feed", m.max_feed_mm_per_min);
    positive(&mut bad, "motion.rapid_feed", m.rapid_feed_mm_per_min);
    positive(&mut bad, "motion.max_accel", m.max_accel_mm_per_s2);
    positive(
        &mut bad,
        "motion.junction_deviation",
        m.junction_deviation_mm,
    );
    if !(0.0..=1.0).contains(&m.min_corner_speed_ratio) {
        bad(
            "motion.min_corner_speed_ratio",
            format!("must be in [0, 1], got {}", m.min_corner_speed_ratio),
        );
    }
    non_negative(&mut bad, "motion.min_segment", m.min_segment_mm);
    non_negative(&mut bad, "motion.min_feed", m.min_feed_mm_per_min);
    if let Some(f) = m.approach_feed_mm_per_min {
        positive(&mut bad, "motion.approach_feed", f);
    }
    if let Some(r) = m.arc_accel_ratio
        && !(r > 0.0 && r <= 1.0)
    {
        bad(
            "motion.arc_accel_ratio",
            format!("must be in (0, 1], got {r}"),
        );
    }
    super::plausible::plausible_limits(p, &mut bad);

    let d = &p.dispenser;
    for (field, block) in [("dispenser.on", &d.on), ("dispenser.off", &d.off)] {
        match block {
            Some(block) => {
                if let Err(why) = check_command(block) {
                    bad(field, why);
                }
            }
            None if d.kind != Kind::Axis => bad(
                field,
                "is missing: a valve or analog dispenser is switched by the program".into(),
            ),
            None => {}
        }
    }
    if d.on.is_some() != d.off.is_some() {
        bad(
            "dispenser.off",
            "the dispenser needs both an on and an off command, or neither".into(),
        );
    }
    if let (Some(on), Some(off)) = (&d.on, &d.off)
        && normalize_block(on) == normalize_block(off)
    {
        bad(
            "dispenser.off",
            format!("is the same block as dispenser.on ({on:?})"),
        );
    }
    super::plausible::kind_problems(p, &mut bad);
    non_negative(&mut bad, "dispenser.rate_min", d.rate_min_mm3_per_s);
    positive(&mut bad, "dispenser.rate_max", d.rate_max_mm3_per_s);
    if d.rate_min_mm3_per_s > d.rate_max_mm3_per_s {
        bad(
            "dispenser.rate_min",
            format!(
                "{} mm³/s is above rate_max = {} mm³/s",
                d.rate_min_mm3_per_s, d.rate_max_mm3_per_s
            ),
        );
    }
    if !(d.rate_min_mm3_per_s..=d.rate_max_mm3_per_s).contains(&d.rate_mm3_per_s) {
        bad(
            "dispenser.rate",
            format!(
                "{} mm³/s is outside the window rate_min..rate_max = {}..{} mm³/s",
                d.rate_mm3_per_s, d.rate_min_mm3_per_s, d.rate_max_mm3_per_s
            ),
        );
    }
    non_negative(&mut bad, "dispenser.pre_flow", d.pre_flow_s);
    non_negative(&mut bad, "dispenser.post_flow", d.post_flow_s);
    // docs/programs.md, the timing fact: a synchronised "on" acts with the
    // next motion, so a dwell right after it runs with the valve closed.
    if d.pre_flow_s > 0.0 && d.on_timing == Timing::NextMotion {
        bad(
            "dispenser.pre_flow",
            format!(
                "{} s of pre-flow would run with the dispenser still closed: \
                 on_timing = \"next-motion\" opens it only with the next move \
                 (use an immediate on command, or pre_flow = 0)",
                d.pre_flow_s
            ),
        );
    }
    positive(&mut bad, "dispenser.nozzle_radius", d.nozzle_radius_mm);
    if let Err(why) = check_block(&d.dwell) {
        bad("dispenser.dwell", why);
    }
    if !(d.dwell_word.len() == 1 && d.dwell_word.chars().all(|c| c.is_ascii_uppercase())) {
        bad(
            "dispenser.dwell_word",
            format!(
                "must be one upper-case letter (P, X, S), got {:?}",
                d.dwell_word
            ),
        );
    }
    let h = &p.heights;
    non_negative(&mut bad, "heights.dispense_z", h.dispense_z_mm);
    non_negative(&mut bad, "heights.snap_off", h.snap_off_mm);
    if h.dispense_z_mm + h.snap_off_mm > h.safe_z_mm {
        bad(
            "heights.snap_off",
            format!(
                "{} mm above dispense_z = {} mm passes safe_z = {} mm",
                h.snap_off_mm, h.dispense_z_mm, h.safe_z_mm
            ),
        );
    }
    if h.dispense_z_mm >= h.safe_z_mm {
        bad(
            "heights.dispense_z",
            format!(
                "{} mm is not below safe_z = {} mm",
                h.dispense_z_mm, h.safe_z_mm
            ),
        );
    }
    let [ox, oy, oz] = p.fixture.origin_mm;
    let inside = |v: f64, [lo, hi]: [f64; 2]| lo <= v && v <= hi;
    if !inside(ox, p.envelope.x) || !inside(oy, p.envelope.y) || !inside(oz, p.envelope.z) {
        bad(
            "fixture.origin",
            format!(
                "[{ox}, {oy}, {oz}] is outside the envelope x {:?}, y {:?}, z {:?}",
                p.envelope.x, p.envelope.y, p.envelope.z
            ),
        );
    }
    for (field, z) in [
        ("heights.safe_z", p.safe_z_machine_mm()),
        ("heights.dispense_z", p.dispense_z_machine_mm()),
    ] {
        if !inside(z, p.envelope.z) {
            bad(
                field,
                format!(
                    "puts the nozzle at machine Z {z} (part surface {oz} + height), \
                     outside the envelope z = {:?}",
                    p.envelope.z
                ),
            );
        }
    }
    if !p.fixture.rotation_deg.is_finite() {
        bad(
            "fixture.rotation",
            "must be a finite number of degrees".into(),
        );
    }
    non_negative(&mut bad, "keepout.clearance", p.keepout.clearance_mm);
    if out.is_empty() {
        out.extend(reader_agreement(p));
    }
    out
}

/// The importer must read the profile's own commands back as it means them:
/// the dwell syntax, and each dispenser command switching the right way with
/// the declared timing (LinuxCNC's M62–M65 carry their own timing, so a
/// profile cannot call M64 synchronised).
fn reader_agreement(p: &Profile) -> Vec<Problem> {
    let problem = |field: &str, message: String| Problem {
        field: field.to_string(),
        message,
    };
    if selfcheck::dwell_words(p).is_none() {
        return vec![problem(
            "dispenser.dwell_word",
            format!(
                "{:?} in {:?} is no dwell syntax the importer reads: P seconds, P milliseconds, \
                 S seconds or X seconds",
                p.dispenser.dwell_word, p.dispenser.dwell_unit
            ),
        )];
    }
    let options = match selfcheck::read_options(p) {
        Ok(o) => o,
        Err(why) => return vec![problem("dispenser.on", why)],
    };
    let mut out = Vec::new();
    for (on, block, timing_field, declared) in [
        (
            true,
            &p.dispenser.on,
            "dispenser.on_timing",
            p.dispenser.on_timing,
        ),
        (
            false,
            &p.dispenser.off,
            "dispenser.off_timing",
            p.dispenser.off_timing,
        ),
    ] {
        let Some(block) = block else { continue };
        match selfcheck::read_timing(p, &options, on) {
            None => out.push(problem(
                if on { "dispenser.on" } else { "dispenser.off" },
                format!(
                    "the importer does not read {block:?} as switching the dispenser {}",
                    if on { "on" } else { "off" }
                ),
            )),
            Some(read) if read != declared => out.push(problem(
                timing_field,
                format!(
                    "says {}, but {block:?} acts {} as the controller reads it",
                    timing_name(declared),
                    timing_name(read)
                ),
            )),
            Some(_) => {}
        }
    }
    out
}

fn timing_name(t: Timing) -> &'static str {
    match t {
        Timing::Immediate => "\"immediate\" (at once)",
        Timing::NextMotion => "\"next-motion\" (with the next move)",
    }
}

pub(super) fn positive(bad: &mut impl FnMut(&str, String), field: &str, v: f64) {
    if !(v.is_finite() && v > 0.0) {
        bad(field, format!("must be a positive number, got {v}"));
    }
}

fn non_negative(bad: &mut impl FnMut(&str, String), field: &str, v: f64) {
    if !(v.is_finite() && v >= 0.0) {
        bad(field, format!("must be zero or positive, got {v}"));
    }
}

/// Letters that move the machine or set its feed: a dispenser command that
/// carried one would be a motion the checks never saw.
const MOTION_LETTERS: &str = "XYZABCUVWIJKRF";

/// A dispenser on/off command: one block of words that does not move.
pub fn check_command(block: &str) -> Result<(), String> {
    check_block(block)?;
    for word in words(block) {
        let letter = word.chars().next().unwrap_or(' ');
        if MOTION_LETTERS.contains(letter) {
            return Err(format!(
                "{block:?}: the word {word} would move the machine or set the feed; \
                 a dispenser command may only switch"
            ));
        }
        if letter == 'G' {
            return Err(format!(
                "{block:?}: {word} is a G-code; the dispenser is switched with M-codes"
            ));
        }
    }
    Ok(())
}

/// A single G-code block of letter+number words (`M64 P0`, `G4`): no
/// newline, comment, `%`, parameter or expression, so that it reads the same
/// on every controller and can be matched by the importer.
pub fn check_block(block: &str) -> Result<(), String> {
    if block.trim().is_empty() {
        return Err("must not be empty".into());
    }
    if let Some(c) = block
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '.' | '+' | '-' | ' ')))
    {
        return Err(format!(
            "{block:?} contains {c:?}; only words of a letter and a number \
             (like \"M64 P0\") are allowed: no newline, comment, '%', '#' or expression"
        ));
    }
    let compact: String = block.chars().filter(|c| *c != ' ').collect();
    let mut rest = compact.as_str();
    while !rest.is_empty() {
        let letter = rest.chars().next().unwrap_or(' ');
        if !letter.is_ascii_alphabetic() {
            return Err(format!(
                "{block:?}: expected a letter at {rest:?} (words are a letter and a number)"
            ));
        }
        let number_len = rest[1..]
            .char_indices()
            .find(|(i, c)| {
                !(c.is_ascii_digit() || *c == '.' || (*i == 0 && matches!(c, '+' | '-')))
            })
            .map_or(rest.len() - 1, |(i, _)| i);
        let number = &rest[1..1 + number_len];
        if number.parse::<f64>().is_err() || number.chars().filter(|c| *c == '.').count() > 1 {
            return Err(format!("{block:?}: the word {letter} has no number"));
        }
        rest = &rest[1 + number_len..];
    }
    Ok(())
}

/// The words of a valid block, upper case, without spaces (`["M64", "P0"]`).
pub fn words(block: &str) -> Vec<String> {
    let compact: String = block
        .chars()
        .filter(|c| *c != ' ')
        .collect::<String>()
        .to_ascii_uppercase();
    let mut out: Vec<String> = Vec::new();
    for c in compact.chars() {
        if c.is_ascii_alphabetic() {
            out.push(c.to_string());
        } else if let Some(last) = out.last_mut() {
            last.push(c);
        }
    }
    out
}

fn normalize_block(block: &str) -> Vec<String> {
    words(block)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_are_letter_number_words_only() {
        for ok in [
            "M64 P0",
            "M8",
            "M106 S255",
            "G04",
            "m3 s1000",
            "M64P0",
            "M100 P-1.5",
        ] {
            assert_eq!(check_block(ok), Ok(()), "{ok}");
        }
        for bad in [
            "",
            "M64 P0\nG0 Z-50",
            "M64 (on)",
            "M8 ; on",
            "%",
            "M64 P#1",
            "M64 P[1+1]",
            "M64 P",
            "64",
            "M6.4.1",
        ] {
            assert!(check_block(bad).is_err(), "{bad:?} was accepted");
        }
    }

    #[test]
    fn dispenser_commands_may_not_move_or_set_feed() {
        assert!(check_command("M64 P0").is_ok());
        assert!(check_command("M64 P0 Z-5").unwrap_err().contains("Z-5"));
        assert!(check_command("M3 F100").unwrap_err().contains("F100"));
        assert!(check_command("G1").unwrap_err().contains("G1"));
    }

    #[test]
    fn words_split_compact_blocks() {
        assert_eq!(words("m64p0"), vec!["M64", "P0"]);
        assert_eq!(words("M106 S255"), vec!["M106", "S255"]);
    }
}
