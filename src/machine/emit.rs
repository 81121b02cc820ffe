//! The emitter (`docs/programs.md` step 6): renders a program plan through
//! the profile's minijinja template and, from the very same rounded numbers,
//! the canonical moves the text is meant to produce. The self-check reads
//! the text back and compares it with those moves, so a template that
//! strays, or a number that does not survive printing, stops the export.
//!
//! Every number reaches the template as text, already formatted with the
//! profile's decimals; user text reaches it only through `comment()`, which
//! strips whatever could end the comment or the line.

use super::feed::Feed;
use super::geometry::Element;
use super::plan::{Label, PlannedMove, ProgramPlan, START};
use super::profile::{Analog, DwellUnit, Kind, Profile, PumpAxis};
use super::render::{Numbers, inert_text, layout, render};
use crate::gcode::canon::Canon;
use serde::Serialize;

/// A rendered program and the moves it is meant to make.
#[derive(Debug, Clone, PartialEq)]
pub struct Emitted {
    pub text: String,
    pub moves: Vec<PlannedMove>,
}

/// A deliberate error in the text (not in the intended moves), so that tests
/// can show that the self-check catches an emitter that writes the wrong
/// number: the X word of element `element` of stroke `stroke` is off by
/// `dx_mm`.
#[doc(hidden)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Corruption {
    pub stroke: usize,
    pub element: usize,
    pub dx_mm: f64,
}

#[derive(Debug, thiserror::Error)]
pub enum EmitError {
    #[error("{template}: {message}")]
    Template { template: String, message: String },
    #[error(
        "{label}: the arc's ends coincide once rounded to {decimals} decimals, \
         so it would read as a full circle"
    )]
    DegenerateArc { label: Label, decimals: u32 },
    #[error("strokes[{stroke}] has no feed to run at")]
    NoFeed { stroke: usize },
    #[error(
        "the program needs block number N{number}, more than the profile's \
         program.sequence_digits = {digits} digits (use a larger line_number_step \
         budget, fewer strokes, or no line numbers)"
    )]
    SequenceNumbers { number: u64, digits: u32 },
}

#[derive(Serialize)]
struct Xy {
    x: String,
    y: String,
}

#[derive(Serialize)]
struct MoveCtx {
    kind: &'static str,
    x: String,
    y: String,
    i: String,
    j: String,
    /// The pump-axis word of an `axis` dispenser (` E0.0123`), else empty.
    pump: String,
}

#[derive(Serialize)]
struct StrokeCtx {
    number: usize,
    index: usize,
    start: Xy,
    end: Xy,
    /// Whole blocks, empty when there is none: the setpoint (`M68 E0 Q…`),
    /// the pre- and post-flow (a dwell, or a pump-axis move).
    setpoint: String,
    /// The dispenser-on block with this stroke's setpoint where the on
    /// command carries it (grbl `M4 S…`).
    on: String,
    /// This stroke's F (docs/programs.md, Dispenser kinds: each stroke's
    /// feed lays its own amount).
    feed: String,
    pre_flow: String,
    post_flow: String,
    moves: Vec<MoveCtx>,
}

#[derive(Serialize)]
struct Ctx {
    generator: String,
    product_name: String,
    description: String,
    notes: Vec<String>,
    lambda: String,
    pump_rate: String,
    feed: String,
    rapid_feed: String,
    approach_feed: String,
    blend: String,
    safe_z: String,
    dispense_z: String,
    /// The snap-off lift block (`G1 Z… F…`), empty when the profile has none.
    snap_off: String,
    work_offset: String,
    /// Sets an analog output back to 0 at the end (`M68 E0 Q0`), or empty.
    setpoint_off: String,
    on: String,
    off: String,
    program_number: String,
    strokes: Vec<StrokeCtx>,
}

/// The pump axis's words, rounded so that the printed travel adds up to
/// the intended volume within half a last digit over the whole program.
struct PumpWords<'a> {
    num: &'a Numbers,
    letter: String,
    mm3_per_unit: f64,
    relative: bool,
    /// Intended and printed axis position.
    target: f64,
    printed: f64,
}

impl PumpWords<'_> {
    /// The word for `volume_mm3` more, and the travel the reader will get.
    fn advance(&mut self, volume_mm3: f64) -> (String, f64) {
        self.target += volume_mm3 / self.mm3_per_unit;
        let (position, text) = self.num.round(self.target);
        if self.relative {
            let (travel, text) = self.num.round(position - self.printed);
            self.printed += travel;
            (format!("{}{text}", self.letter), travel)
        } else {
            let travel = position - self.printed;
            self.printed = position;
            (format!("{}{text}", self.letter), travel)
        }
    }
}

/// One stroke's feed as the program words it: the F word, the setpoint (an
/// analog pump's), the block that sets it or the on command that carries
/// it, and an axis pump's feed for pre- and post-flow.
struct StrokeWords {
    feed: Feed,
    f: (f64, String),
    setpoint: Option<(f64, String)>,
    setpoint_block: String,
    on_text: String,
    /// An axis pump's pre- and post-flow move the axis alone, as fast as it
    /// delivers the dispensing rate, so that they take the profile's times.
    pump_feed: Option<(f64, String)>,
}

impl StrokeWords {
    fn new(
        feed: &Feed,
        num: &Numbers,
        analog: Option<&Analog>,
        axis: Option<&PumpAxis>,
        on: Option<&str>,
    ) -> Self {
        let setpoint = feed.setpoint.map(|q| num.round(q));
        let (setpoint_block, on_text) = match (analog, &setpoint) {
            (Some(a), Some((_, q))) => match &a.command {
                Some(command) => (
                    format!("{command} {}{q}", a.word),
                    on.unwrap_or_default().to_string(),
                ),
                None => (
                    String::new(),
                    format!("{} {}{q}", on.unwrap_or_default(), a.word),
                ),
            },
            _ => (String::new(), on.unwrap_or_default().to_string()),
        };
        StrokeWords {
            feed: *feed,
            f: num.round(feed.feed_mm_per_min),
            setpoint,
            setpoint_block,
            on_text,
            pump_feed: axis.map(|a| num.round(60.0 * feed.pump_rate_mm3_per_s / a.mm3_per_unit)),
        }
    }
}

/// `value` of every stroke's feed for a comment: the one value when the
/// strokes share it, else each stroke's in turn, `a / b`.
fn per_stroke_text(words: &[StrokeWords], value: impl Fn(&StrokeWords) -> String) -> String {
    let mut texts: Vec<String> = words.iter().map(value).collect();
    if texts.windows(2).all(|w| w[0] == w[1]) {
        texts.truncate(1);
    }
    texts.join(" / ")
}

/// Renders `plan` for `profile` and lists the moves the text must produce.
pub fn emit(
    plan: &ProgramPlan,
    profile: &Profile,
    corruption: Option<&Corruption>,
) -> Result<Emitted, EmitError> {
    build(plan, profile, corruption, true)
}

/// The moves `emit` would list, without rendering the text (`text` is
/// empty): what the amount solve needs on each of its steps.
pub fn moves_only(plan: &ProgramPlan, profile: &Profile) -> Result<Emitted, EmitError> {
    build(plan, profile, None, false)
}

fn build(
    plan: &ProgramPlan,
    profile: &Profile,
    corruption: Option<&Corruption>,
    with_text: bool,
) -> Result<Emitted, EmitError> {
    let num = Numbers {
        decimals: profile.program.decimals as usize,
        with_text,
    };
    let d = &profile.dispenser;
    let (safe_z, safe_z_text) = num.round(profile.safe_z_machine_mm());
    let (dispense_z, dispense_z_text) = num.round(profile.dispense_z_machine_mm());
    let (snap_z, snap_z_text) =
        num.round(profile.dispense_z_machine_mm() + profile.heights.snap_off_mm);
    let approach = num.round(profile.approach_feed_mm_per_min());
    let axis = d.axis.as_ref().filter(|_| d.kind == Kind::Axis);
    let mut pump = axis.map(|a| PumpWords {
        num: &num,
        letter: a.letter.clone(),
        mm3_per_unit: a.mm3_per_unit,
        relative: a.relative,
        target: 0.0,
        printed: 0.0,
    });
    let dwell = |seconds: f64| -> (f64, String) {
        if seconds <= 0.0 {
            return (0.0, String::new());
        }
        let (value, text) = match d.dwell_unit {
            DwellUnit::S => num.round(seconds),
            DwellUnit::Ms => {
                let ms = (seconds * 1000.0).round();
                (ms / 1000.0, format!("{ms:.0}"))
            }
        };
        (value, format!("{} {}{}", d.dwell, d.dwell_word, text))
    };
    let analog = d.analog.as_ref().filter(|_| d.kind == Kind::Analog);
    // Each stroke's own feed, setpoint and pump words (docs/programs.md,
    // Dispenser kinds: per-stroke amounts).
    let words: Vec<StrokeWords> = plan
        .feeds
        .iter()
        .map(|f| StrokeWords::new(f, &num, analog, axis, d.on.as_deref()))
        .collect();
    let first_words = words.first();
    let setpoint_on = first_words.is_some_and(|w| w.setpoint.is_some());

    let mut moves = vec![PlannedMove {
        canon: Canon::Rapid {
            to: [START[0], START[1], safe_z],
        },
        label: Label::Lift,
    }];
    let push =
        |moves: &mut Vec<PlannedMove>, canon, label| moves.push(PlannedMove { canon, label });
    // A pre- or post-flow: a dwell, or the pump axis alone.
    let flow = |moves: &mut Vec<PlannedMove>,
                pump: &mut Option<PumpWords>,
                w: &StrokeWords,
                seconds: f64,
                label: Label|
     -> String {
        if seconds <= 0.0 {
            return String::new();
        }
        match (pump.as_mut(), &w.pump_feed) {
            (Some(p), Some((f, f_text))) => {
                let (word, travel) = p.advance(w.feed.pump_rate_mm3_per_s * seconds);
                push(
                    moves,
                    Canon::Pump {
                        travel,
                        alone: true,
                        feed_per_min: *f,
                    },
                    label,
                );
                format!("G1 {word} F{f_text}")
            }
            _ => {
                let (s, text) = dwell(seconds);
                push(moves, Canon::Dwell { seconds: s }, label);
                text
            }
        }
    };
    let mut strokes = Vec::with_capacity(plan.strokes.len());
    for (s, stroke) in plan.strokes.iter().enumerate() {
        let Some(w) = words.get(s).or(first_words) else {
            return Err(EmitError::NoFeed { stroke: s });
        };
        let feed = &w.f;
        let start = num.point(stroke.start);
        push(
            &mut moves,
            Canon::Rapid {
                to: [start[0], start[1], safe_z],
            },
            Label::Approach { stroke: s },
        );
        // The last approach at feed, never a rapid onto the part.
        push(
            &mut moves,
            Canon::Line {
                to: [start[0], start[1], dispense_z],
                feed_mm_per_min: approach.0,
            },
            Label::Descent { stroke: s },
        );
        if let Some((q, _)) = w.setpoint {
            push(
                &mut moves,
                Canon::Setpoint { value: q },
                Label::On { stroke: s },
            );
        }
        if d.on.is_some() {
            push(
                &mut moves,
                Canon::Dispenser {
                    on: true,
                    timing: d.on_timing,
                },
                Label::On { stroke: s },
            );
        }
        let pre_flow = flow(
            &mut moves,
            &mut pump,
            w,
            d.pre_flow_s,
            Label::PreFlow { stroke: s },
        );
        let mut at = start;
        let mut move_ctx = Vec::with_capacity(stroke.elements.len());
        for (k, e) in stroke.elements.iter().enumerate() {
            let label = Label::Dispense {
                stroke: s,
                origin: e.origin,
            };
            let to = num.point(e.element.end());
            let nudge = corruption
                .filter(|c| c.stroke == s && c.element == k)
                .map_or(0.0, |c| c.dx_mm);
            let (x, y) = (num.text(to[0] + nudge), num.text(to[1]));
            let pump_word = match pump.as_mut() {
                Some(p) => {
                    let (word, travel) = p.advance(w.feed.lambda_mm3_per_mm * e.element.length(at));
                    push(
                        &mut moves,
                        Canon::Pump {
                            travel,
                            alone: false,
                            feed_per_min: feed.0,
                        },
                        label,
                    );
                    format!(" {word}")
                }
                None => String::new(),
            };
            match e.element {
                Element::Line { .. } => {
                    push(
                        &mut moves,
                        Canon::Line {
                            to: [to[0], to[1], dispense_z],
                            feed_mm_per_min: feed.0,
                        },
                        label,
                    );
                    move_ctx.push(MoveCtx {
                        kind: "line",
                        x,
                        y,
                        i: String::new(),
                        j: String::new(),
                        pump: pump_word,
                    });
                }
                Element::Arc {
                    center, clockwise, ..
                } => {
                    if to == at {
                        return Err(EmitError::DegenerateArc {
                            label,
                            decimals: profile.program.decimals,
                        });
                    }
                    let c = num.point(center);
                    let (i, i_text) = num.round(c[0] - at[0]);
                    let (j, j_text) = num.round(c[1] - at[1]);
                    push(
                        &mut moves,
                        Canon::Arc {
                            to: [to[0], to[1], dispense_z],
                            center: [at[0] + i, at[1] + j],
                            clockwise,
                            turns: 0,
                            feed_mm_per_min: feed.0,
                        },
                        label,
                    );
                    move_ctx.push(MoveCtx {
                        kind: if clockwise { "cw" } else { "ccw" },
                        x,
                        y,
                        i: i_text,
                        j: j_text,
                        pump: pump_word,
                    });
                }
            }
            at = to;
        }
        let post_flow = flow(
            &mut moves,
            &mut pump,
            w,
            d.post_flow_s,
            Label::PostFlow { stroke: s },
        );
        if d.off.is_some() {
            push(
                &mut moves,
                Canon::Dispenser {
                    on: false,
                    timing: d.off_timing,
                },
                Label::Off { stroke: s },
            );
        }
        if profile.heights.snap_off_mm > 0.0 {
            push(
                &mut moves,
                Canon::Line {
                    to: [at[0], at[1], snap_z],
                    feed_mm_per_min: approach.0,
                },
                Label::SnapOff { stroke: s },
            );
        }
        push(
            &mut moves,
            Canon::Rapid {
                to: [at[0], at[1], safe_z],
            },
            Label::Retract { stroke: s },
        );
        strokes.push(StrokeCtx {
            number: s + 1,
            index: s,
            start: Xy {
                x: num.text(start[0]),
                y: num.text(start[1]),
            },
            end: Xy {
                x: num.text(at[0]),
                y: num.text(at[1]),
            },
            setpoint: w.setpoint_block.clone(),
            on: w.on_text.clone(),
            feed: feed.1.clone(),
            pre_flow,
            post_flow,
            moves: move_ctx,
        });
    }

    // An analog output keeps its value after the program: set it back to 0.
    let setpoint_off = match analog.and_then(|a| a.command.as_ref().map(|c| (c, a))) {
        Some((command, a)) if setpoint_on && !plan.strokes.is_empty() => {
            push(
                &mut moves,
                Canon::Setpoint { value: 0.0 },
                Label::Off {
                    stroke: plan.strokes.len() - 1,
                },
            );
            format!("{command} {}{}", a.word, num.text(0.0))
        }
        _ => String::new(),
    };
    let style = profile.program.comment;
    let ctx = Ctx {
        generator: format!("timplan {}", env!("CARGO_PKG_VERSION")),
        product_name: inert_text(&plan.product_name),
        description: inert_text(&profile.description),
        notes: plan.notes.iter().map(|n| inert_text(n)).collect(),
        lambda: per_stroke_text(&words, |w| format!("{:.4}", w.feed.lambda_mm3_per_mm)),
        pump_rate: per_stroke_text(&words, |w| format!("{:.3}", w.feed.pump_rate_mm3_per_s)),
        feed: per_stroke_text(&words, |w| w.f.1.clone()),
        rapid_feed: num.text(profile.motion.rapid_feed_mm_per_min),
        approach_feed: approach.1.clone(),
        blend: num.text(profile.motion.junction_deviation_mm),
        safe_z: safe_z_text,
        dispense_z: dispense_z_text,
        snap_off: if profile.heights.snap_off_mm > 0.0 {
            format!("G1 Z{snap_z_text} F{}", approach.1)
        } else {
            String::new()
        },
        work_offset: profile.program.work_offset.clone(),
        setpoint_off,
        on: first_words.map_or_else(|| d.on.clone().unwrap_or_default(), |w| w.on_text.clone()),
        off: d.off.clone().unwrap_or_default(),
        program_number: profile
            .program
            .program_number
            .map_or(String::new(), |n| n.to_string()),
        strokes,
    };
    if !with_text {
        return Ok(Emitted {
            text: String::new(),
            moves,
        });
    }
    let rendered = render(profile, style, &ctx)?;
    Ok(Emitted {
        text: layout(&rendered, profile)?,
        moves,
    })
}
