//! The profile checks that came with dispenser kinds (`docs/programs.md`,
//! Dispenser kinds, and the refusals of issue 13): what each kind needs,
//! values too large to be meant, and program numbers the controller cannot
//! read. Each problem names the field, the value and what is accepted.

use super::profile::{Kind, Profile};
use super::validate::{check_command, positive};

/// Dialects whose controllers refuse `N` numbers without a checksum
/// (Marlin's serial reader wants `N… *cs`), which timplan does not write.
const NO_LINE_NUMBERS: &[&str] = &["marlin"];

/// Feeds (mm/min) and rates (mm³/s) past these are taken as a typing error
/// unless the profile says `unchecked_limits = true`.
const MAX_PLAUSIBLE_FEED: f64 = 100_000.0;
const MAX_PLAUSIBLE_RATE: f64 = 1e5;

pub(super) fn plausible_limits(p: &Profile, bad: &mut impl FnMut(&str, String)) {
    let m = &p.motion;
    if m.max_feed_mm_per_min > m.rapid_feed_mm_per_min {
        bad(
            "motion.max_feed",
            format!(
                "{} mm/min is above rapid_feed = {} mm/min (accepted: max_feed ≤ rapid_feed)",
                m.max_feed_mm_per_min, m.rapid_feed_mm_per_min
            ),
        );
    }
    // Against max_feed only where it is a feed at all: a max_feed ≤ 0 is
    // already refused, and a second error about a key the user never wrote
    // (min_feed defaults to 0) only misleads (issue 28).
    let max_is_a_feed = m.max_feed_mm_per_min > 0.0;
    if let Some(f) = m.approach_feed_mm_per_min
        && max_is_a_feed
        && f > m.max_feed_mm_per_min
    {
        bad(
            "motion.approach_feed",
            format!(
                "{f} mm/min is above max_feed = {} mm/min",
                m.max_feed_mm_per_min
            ),
        );
    }
    if max_is_a_feed && m.min_feed_mm_per_min > m.max_feed_mm_per_min {
        bad(
            "motion.min_feed",
            format!(
                "{} mm/min is above max_feed = {} mm/min",
                m.min_feed_mm_per_min, m.max_feed_mm_per_min
            ),
        );
    }
    if p.unchecked_limits {
        return;
    }
    let feeds = [
        ("motion.max_feed", m.max_feed_mm_per_min),
        ("motion.rapid_feed", m.rapid_feed_mm_per_min),
        ("motion.min_feed", m.min_feed_mm_per_min),
        (
            "motion.approach_feed",
            m.approach_feed_mm_per_min.unwrap_or(0.0),
        ),
    ];
    for (field, v) in feeds {
        if v > MAX_PLAUSIBLE_FEED {
            bad(
                field,
                format!(
                    "{v} mm/min is implausible (accepted: up to {MAX_PLAUSIBLE_FEED} mm/min; \
                     set unchecked_limits = true if the machine really runs that fast)"
                ),
            );
        }
    }
    let d = &p.dispenser;
    for (field, v) in [
        ("dispenser.rate_max", d.rate_max_mm3_per_s),
        ("dispenser.rate", d.rate_mm3_per_s),
    ] {
        if v > MAX_PLAUSIBLE_RATE {
            bad(
                field,
                format!(
                    "{v} mm³/s is implausible (accepted: up to {MAX_PLAUSIBLE_RATE} mm³/s; \
                     set unchecked_limits = true if the pump really delivers that)"
                ),
            );
        }
    }
}

pub(super) fn program_numbers(p: &Profile, bad: &mut impl FnMut(&str, String)) {
    let f = &p.program;
    if f.line_number_step.is_some() && NO_LINE_NUMBERS.contains(&p.dialect.as_str()) {
        bad(
            "program.line_number_step",
            format!(
                "{} controllers refuse N numbers without a checksum, which timplan does not \
                 write; leave line_number_step out",
                p.dialect
            ),
        );
    }
    if !(1..=9).contains(&f.sequence_digits) {
        bad(
            "program.sequence_digits",
            format!("must be 1 to 9, got {}", f.sequence_digits),
        );
    }
    if !(1..=9).contains(&f.program_digits) {
        bad(
            "program.program_digits",
            format!("must be 1 to 9, got {}", f.program_digits),
        );
    }
    if let Some(step) = f.line_number_step
        && u64::from(step) >= 10u64.pow(f.sequence_digits.min(9))
    {
        bad(
            "program.line_number_step",
            format!(
                "{step} has more than sequence_digits = {} digits",
                f.sequence_digits
            ),
        );
    }
    if let Some(n) = f.program_number
        && u64::from(n) >= 10u64.pow(f.program_digits.min(9))
    {
        bad(
            "program.program_number",
            format!(
                "{n} has more than program_digits = {} digits (accepted: 0 to {})",
                f.program_digits,
                10u64.pow(f.program_digits.min(9)) - 1
            ),
        );
    }
    let offsets = [
        "G54", "G55", "G56", "G57", "G58", "G59", "G59.1", "G59.2", "G59.3",
    ];
    if !offsets.contains(&f.work_offset.as_str()) {
        bad(
            "program.work_offset",
            format!(
                "{:?} is no work offset (accepted: {})",
                f.work_offset,
                offsets.join(", ")
            ),
        );
    }
}

/// What each dispenser kind needs (`docs/programs.md`, Dispenser kinds).
pub(super) fn kind_problems(p: &Profile, bad: &mut impl FnMut(&str, String)) {
    let d = &p.dispenser;
    match (d.kind, &d.analog, &d.axis) {
        (Kind::Analog, None, _) => bad(
            "dispenser.analog",
            "kind = \"analog\" needs a [dispenser.analog] table (word, calibration)".into(),
        ),
        (Kind::Axis, _, None) => bad(
            "dispenser.axis",
            "kind = \"axis\" needs a [dispenser.axis] table (letter, mm3_per_unit)".into(),
        ),
        (Kind::Valve, Some(_), _) | (Kind::Axis, Some(_), _) => bad(
            "dispenser.analog",
            format!(
                "is only read for kind = \"analog\" (this profile is {:?})",
                d.kind
            ),
        ),
        (Kind::Valve, _, Some(_)) | (Kind::Analog, _, Some(_)) => bad(
            "dispenser.axis",
            format!(
                "is only read for kind = \"axis\" (this profile is {:?})",
                d.kind
            ),
        ),
        _ => {}
    }
    if let Some(a) = &d.analog {
        if let Some(block) = &a.command
            && let Err(why) = check_command(block)
        {
            bad("dispenser.analog.command", why);
        }
        if !(a.word.len() == 1 && a.word.chars().all(|c| "QS".contains(c))) {
            bad(
                "dispenser.analog.word",
                format!(
                    "must be Q (LinuxCNC M68) or S (grbl, Marlin), got {:?}",
                    a.word
                ),
            );
        }
        let t = &a.calibration;
        let increasing = t.windows(2).all(|w| w[1][0] > w[0][0] && w[1][1] > w[0][1]);
        if t.len() < 2 || !increasing || t.iter().flatten().any(|v| !v.is_finite()) {
            bad(
                "dispenser.analog.calibration",
                format!(
                    "must be two or more [setpoint, mm³/s] pairs, finite and increasing in both, \
                     got {t:?}"
                ),
            );
        }
        if a.follows_speed && (d.pre_flow_s > 0.0 || d.post_flow_s > 0.0) {
            bad(
                "dispenser.pre_flow",
                "a setpoint that follows the head's speed delivers nothing while it stands \
                 still: pre_flow and post_flow must be 0"
                    .into(),
            );
        }
    }
    if let Some(a) = &d.axis {
        if !(a.letter.len() == 1 && "EABCUVW".contains(a.letter.as_str())) {
            bad(
                "dispenser.axis.letter",
                format!("must be one of E, A, B, C, U, V, W, got {:?}", a.letter),
            );
        }
        positive(bad, "dispenser.axis.mm3_per_unit", a.mm3_per_unit);
    }
}
