//! The constant feed (`docs/programs.md` step 2 and Dispenser kinds): the
//! bead `λ` fixes it; one feed and one pump rate (or setpoint) serve the
//! whole path, or each stroke of a path whose strokes lay amounts of their
//! own (the export chooses one per stroke, `export::stroke_shares`).

use super::profile::{Kind, Profile};
use serde::Serialize;

/// What limits the feed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FeedLimit {
    /// `max_feed`.
    Machine,
    /// `rate_max / λ`: a faster head would need more than the pump gives.
    Dispenser,
    /// A `valve`'s calibrated rate: `v = rate / λ`.
    Rate,
    /// `--feed`: the user's, for a pump whose feed is free.
    Given,
}

/// The feed and pump rate of a program.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Feed {
    /// Material per mm of path at the feed, `rate / v`.
    pub lambda_mm3_per_mm: f64,
    /// `F` as written in the program: `60·v` rounded down to the profile's
    /// decimals, so that neither limit is exceeded by rounding.
    pub feed_mm_per_min: f64,
    /// Head speed `v = F/60`.
    pub speed_mm_per_s: f64,
    /// Pump rate while dispensing: a valve's calibrated rate, an analog
    /// pump's calibration of the printed setpoint, an axis pump's `λ·v`.
    pub pump_rate_mm3_per_s: f64,
    /// An analog pump's setpoint, rounded as the program prints it.
    pub setpoint: Option<f64>,
    pub limited_by: FeedLimit,
}

/// True when the strokes run at feeds of their own (docs/programs.md,
/// Dispenser kinds: per-stroke amounts), false when one feed runs them all.
pub fn per_stroke(feeds: &[Feed]) -> bool {
    feeds.windows(2).any(|w| w[0] != w[1])
}

impl Feed {
    /// The rate window is met: `rate_min ≤ rate ≤ rate_max`, a valve's feed
    /// inside `min_feed..max_feed`, an analog setpoint inside its
    /// calibration.
    pub fn within_window(&self, profile: &Profile) -> bool {
        self.problem(profile).is_none()
    }

    /// How far the feed lies outside the rate window, relative to the
    /// bound it passes (`F/F_max − 1`, `1 − F/F_min` for a valve's feed,
    /// `rate/rate_max − 1`, `1 − rate/rate_min` for a pump's rate, the same
    /// for an analog setpoint against its calibration); 0 inside. The rate
    /// check fails exactly when this exceeds [`WINDOW_SLACK`], and the
    /// optimizer's `L_machine` takes it as the rate window's shortfall.
    pub fn window_excess(&self, profile: &Profile) -> f64 {
        let d = &profile.dispenser;
        let m = &profile.motion;
        let outside = |x: f64, lo: f64, hi: f64| {
            let above = if hi > 0.0 { x / hi - 1.0 } else { 0.0 };
            let below = if lo > 0.0 { 1.0 - x / lo } else { 0.0 };
            above.max(below).max(0.0)
        };
        if d.kind == Kind::Valve {
            return outside(
                self.feed_mm_per_min,
                m.min_feed_mm_per_min,
                m.max_feed_mm_per_min,
            );
        }
        let rate = outside(
            self.pump_rate_mm3_per_s,
            d.rate_min_mm3_per_s,
            d.rate_max_mm3_per_s,
        );
        let setpoint = match (self.setpoint, &d.analog) {
            (Some(q), Some(a)) => {
                let (lo, hi) = a.setpoint_range();
                // A setpoint range may start at 0: the shortfall below it is
                // then measured against the range's width.
                let width = (hi - lo).abs().max(f64::MIN_POSITIVE);
                ((lo - q).max(q - hi) / width).max(0.0)
            }
            _ => 0.0,
        };
        rate.max(setpoint)
    }

    /// What is wrong with this feed for the profile, in words that say what
    /// would fit.
    pub fn problem(&self, profile: &Profile) -> Option<String> {
        let d = &profile.dispenser;
        let m = &profile.motion;
        if self.window_excess(profile) <= WINDOW_SLACK {
            return None;
        }
        if d.kind == Kind::Valve {
            let (lo, hi) = (m.min_feed_mm_per_min, m.max_feed_mm_per_min);
            let bead_lo = 60.0 * d.rate_mm3_per_s / hi;
            return Some(format!(
                "the valve's rate {} mm³/s lays λ = {:.4} mm³/mm only at F{:.1} mm/min, \
                 outside min_feed..max_feed = {lo}..{hi} mm/min: a bead of at least \
                 {bead_lo:.4} mm³/mm{} fits, or a rate of {:.3}..{:.3} mm³/s for this bead",
                d.rate_mm3_per_s,
                self.lambda_mm3_per_mm,
                self.feed_mm_per_min,
                if lo > 0.0 {
                    format!(" and at most {:.4} mm³/mm", 60.0 * d.rate_mm3_per_s / lo)
                } else {
                    String::new()
                },
                self.lambda_mm3_per_mm * lo / 60.0,
                self.lambda_mm3_per_mm * hi / 60.0,
            ));
        }
        let rate = self.pump_rate_mm3_per_s;
        if let (Some(q), Some(a)) = (self.setpoint, &d.analog) {
            let (lo, hi) = a.setpoint_range();
            if q < lo || q > hi {
                return Some(format!(
                    "the setpoint {q} for {rate:.3} mm³/s is outside the calibration's {lo}..{hi}"
                ));
            }
        }
        Some(format!(
            "λ = {:.4} mm³/mm at F{} (v = {:.3} mm/s) needs {:.3} mm³/s, outside \
             rate_min..rate_max = {}..{} mm³/s",
            self.lambda_mm3_per_mm,
            self.feed_mm_per_min,
            self.speed_mm_per_s,
            rate,
            d.rate_min_mm3_per_s,
            d.rate_max_mm3_per_s
        ))
    }
}

/// Relative slack of the rate window: a feed or rate this close to a bound
/// is inside it (rounding of the printed numbers).
pub const WINDOW_SLACK: f64 = 1e-9;

/// `v` rounded down to `decimals`, exactly as the program prints it (the
/// 1e-6 of a last digit absorbs a value landing a hair below a round one).
fn round_down(v: f64, decimals: usize) -> f64 {
    let scale = 10f64.powi(decimals as i32);
    let down = (((v * scale) + 1e-6).floor() / scale).min(v);
    format!("{down:.decimals$}").parse().unwrap_or(down)
}

/// Chooses the feed for a bead of `lambda` mm³/mm (`docs/programs.md`,
/// Dispenser kinds): a valve's feed follows from its rate, `v = rate/λ`;
/// an analog or axis pump runs the head as fast as the machine and the
/// rate window allow, `v = min(max_feed/60, rate_max/λ)`, and the pump at
/// `λ·v` (an analog pump through the setpoint that delivers it). `None`
/// when `lambda` is no positive number.
pub fn choose_feed(lambda: f64, profile: &Profile) -> Option<Feed> {
    choose_feed_given(lambda, profile, None)
}

/// [`choose_feed`], or with `given` (mm/min, `--feed`) the head runs at that
/// feed and an analog or axis pump at `λ·v`; a valve ignores it (its feed
/// follows from its rate; the command line refuses `--feed` there).
pub fn choose_feed_given(lambda: f64, profile: &Profile, given: Option<f64>) -> Option<Feed> {
    if !(lambda > 0.0 && lambda.is_finite()) {
        return None;
    }
    let d = &profile.dispenser;
    let machine = profile.max_speed_mm_per_s();
    let (speed, limited_by) = if d.kind == Kind::Valve {
        (d.rate_mm3_per_s / lambda, FeedLimit::Rate)
    } else if let Some(f) = given {
        (f / 60.0, FeedLimit::Given)
    } else {
        let dispenser = d.rate_max_mm3_per_s / lambda;
        if dispenser < machine {
            (dispenser, FeedLimit::Dispenser)
        } else {
            (machine, FeedLimit::Machine)
        }
    };
    let decimals = profile.program.decimals as usize;
    let feed_mm_per_min = round_down(60.0 * speed, decimals);
    let speed_mm_per_s = feed_mm_per_min / 60.0;
    let (pump_rate, setpoint) = match (d.kind, &d.analog) {
        (Kind::Valve, _) => (d.rate_mm3_per_s, None),
        (Kind::Analog, Some(a)) => {
            // Rounded down, so that rounding never passes rate_max.
            let q = round_down(a.setpoint(lambda * speed_mm_per_s), decimals);
            (a.rate(q), Some(q))
        }
        _ => (lambda * speed_mm_per_s, None),
    };
    Some(Feed {
        lambda_mm3_per_mm: pump_rate / speed_mm_per_s,
        feed_mm_per_min,
        speed_mm_per_s,
        pump_rate_mm3_per_s: pump_rate,
        setpoint,
        limited_by,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::machine::profile::Profile;

    fn shipped(name: &str) -> Profile {
        let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("machines")
            .join(format!("{name}.toml"));
        Profile::load(&file).unwrap()
    }

    #[test]
    fn a_valve_feed_follows_from_its_rate() {
        // λ = 2 mm³/mm at the gantry's 60 mm³/s: v = 30 mm/s, F1800.
        let p = shipped("linuxcnc-gantry");
        let f = choose_feed(2.0, &p).unwrap();
        assert_eq!(f.limited_by, FeedLimit::Rate);
        assert_eq!(f.feed_mm_per_min, 1800.0);
        assert_eq!(f.pump_rate_mm3_per_s, 60.0);
        assert!(f.within_window(&p));
        // λ = 0.1 needs F36000, past max_feed 15000: at least 60·60/15000 = 0.24 mm³/mm fits.
        let thin = choose_feed(0.1, &p).unwrap();
        let why = thin.problem(&p).unwrap();
        assert!(why.contains("0.2400"), "{why}");
    }

    #[test]
    fn an_analog_pump_runs_as_fast_as_its_window_allows_through_its_setpoint() {
        // λ = 300/84 mm³/mm; rate_max 200 → v = 56 mm/s < 250; 200 mm³/s is
        // 8 V on the 0–10 V = 0–250 mm³/s calibration.
        let p = shipped("linuxcnc-analog");
        let f = choose_feed(300.0 / 84.0, &p).unwrap();
        assert_eq!(f.limited_by, FeedLimit::Dispenser);
        assert_eq!(f.feed_mm_per_min, 3360.0);
        assert!((f.setpoint.unwrap() - 8.0).abs() < 1e-9);
        assert!((f.pump_rate_mm3_per_s - 200.0).abs() < 1e-9);
        // λ = 7: F = 1714.2857 (rounded down), 199.99998 mm³/s → Q7.9999.
        let f = choose_feed(7.0, &p).unwrap();
        assert_eq!(f.feed_mm_per_min, 1714.2857);
        assert_eq!(f.setpoint, Some(7.9999));
        assert!(f.pump_rate_mm3_per_s <= 200.0);
    }

    #[test]
    fn nothing_to_choose_without_a_bead() {
        let p = shipped("linuxcnc-gantry");
        assert!(choose_feed(0.0, &p).is_none());
        assert!(choose_feed(f64::NAN, &p).is_none());
    }
}
