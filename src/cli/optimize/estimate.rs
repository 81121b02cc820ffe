//! How long the runs will take, said before they start (issue 32: an
//! engineer's baseplate ran 342 s without a word), and the progress lines
//! printed where no progress bar can be drawn.
//!
//! The estimate is a short timing of the product's own evaluation on a
//! stroke like the runs' first ones (a tour of its cooling surface), times
//! the evaluations of the budget, shared by the worker threads. The first
//! phase of the default strategy scores on cells twice as wide: it is timed
//! too, so that its share costs what it costs, and so is the Hele-Shaw
//! model that scores the finalists and the polish. A machine's planning
//! comes on top.

use std::time::{Duration, Instant};
use timplan::model::Model;
use timplan::model::crosscheck::hele_shaw_of;
use timplan::optimize::runs::{RunsConfig, Strategy, coarse_model};
use timplan::optimize::search::SearchSpace;
use timplan::optimize::start::tour;
use timplan::path::Path;

/// A timing stops after this long, or after [`MAX_TIMED`] evaluations.
const TIMING: Duration = Duration::from_millis(300);
const MAX_TIMED: usize = 40;

/// Segments of the timed stroke: the middle of the default range.
const TIMED_SEGMENTS: usize = 8;

/// Seconds per evaluation of `model` on a tour stroke over `window`.
fn seconds_per_evaluation(model: &Model, window: [f64; 4]) -> Option<f64> {
    let space = SearchSpace::new(window, TIMED_SEGMENTS, None, None).ok()?;
    let x = tour(model, &space, 0).unwrap_or_else(|| space.centre());
    let path: Path = space.path(&x);
    let mut ws = model.workspace();
    let started = Instant::now();
    let mut n = 0;
    while n < MAX_TIMED && (n < 2 || started.elapsed() < TIMING) {
        // A squeeze that does not settle costs its time all the same.
        let _ = model.evaluate(&path, &mut ws);
        n += 1;
    }
    Some(started.elapsed().as_secs_f64() / n as f64)
}

/// What the runs will cost: the heuristic's seconds per evaluation, as
/// timed, and the whole on the worker threads.
pub struct Estimate {
    pub per_evaluation_s: f64,
    pub seconds: f64,
}

/// The runs' time on `threads` workers, from a timing of `model` over
/// `window`: `searched` evaluations by the runs, of which the default
/// strategy's first share is scored on the coarse cells, and `robust`
/// ones under both models (the finalists and the polish of the delivered
/// path, `docs/optimizer.md`, "Paths that hold under physics").
pub fn estimate(
    model: &Model,
    window: [f64; 4],
    config: &RunsConfig,
    searched: usize,
    robust: usize,
    threads: usize,
) -> Option<Estimate> {
    let fine = seconds_per_evaluation(model, window)?;
    let per = match (config.strategy, coarse_model(model, config.strategy)) {
        (Strategy::CoarseToFine { coarse_share, .. }, Some(coarse)) => {
            let coarse_s = seconds_per_evaluation(&coarse, window).unwrap_or(fine);
            (1.0 - coarse_share) * fine + coarse_share * coarse_s
        }
        _ => fine,
    };
    let both = if robust > 0 {
        let hele_shaw = seconds_per_evaluation(&hele_shaw_of(model), window).unwrap_or(fine);
        robust as f64 * (fine + hele_shaw)
    } else {
        0.0
    };
    Some(Estimate {
        per_evaluation_s: fine,
        seconds: (per * searched as f64 + both) / threads.max(1) as f64,
    })
}

/// `12.3 s`, `4 min 05 s`, `1 h 02 min`.
pub fn duration_text(seconds: f64) -> String {
    let s = seconds.max(0.0).round() as u64;
    if seconds < 60.0 {
        format!("{seconds:.1} s")
    } else if s < 3600 {
        format!("{} min {:02} s", s / 60, s % 60)
    } else {
        format!("{} h {:02} min", s / 3600, (s % 3600) / 60)
    }
}

/// Progress without a terminal: one line each time a quarter of the
/// evaluations is done.
pub struct Quarters {
    total: usize,
    next: usize,
    started: Instant,
}

impl Quarters {
    pub fn new(total: usize) -> Quarters {
        Quarters {
            total,
            next: 1,
            started: Instant::now(),
        }
    }

    /// The line to print now that `done` evaluations are done, if a new
    /// quarter was reached.
    pub fn line(&mut self, done: usize, best: f64) -> Option<String> {
        if self.next > 3 || done * 4 < self.total * self.next {
            return None;
        }
        while self.next <= 3 && done * 4 >= self.total * self.next {
            self.next += 1;
        }
        let elapsed = self.started.elapsed().as_secs_f64();
        let share = done as f64 / self.total.max(1) as f64;
        let left = elapsed * (1.0 - share) / share.max(1e-9);
        let best = if best.is_finite() {
            format!(", best objective {best:.5}")
        } else {
            String::new()
        };
        Some(format!(
            "  {:.0} % of the evaluations ({done}/{}) in {}{best}; about {} to go",
            100.0 * share,
            self.total,
            duration_text(elapsed),
            duration_text(left)
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_read_as_an_engineer_writes_them() {
        assert_eq!(duration_text(12.34), "12.3 s");
        assert_eq!(duration_text(245.0), "4 min 05 s");
        assert_eq!(duration_text(3720.0), "1 h 02 min");
    }

    #[test]
    fn a_line_per_quarter_and_no_more() {
        let mut q = Quarters::new(1000);
        assert!(q.line(100, 1.0).is_none());
        assert!(q.line(250, 1.0).unwrap().starts_with("  25 % "));
        assert!(q.line(260, 1.0).is_none());
        // A jump over two quarters gives one line.
        assert!(q.line(800, f64::INFINITY).unwrap().starts_with("  80 % "));
        assert!(q.line(1000, 1.0).is_none());
    }
}
