//! Dispense paths: strokes (polylines laid with the nozzle on), their
//! segments, optional per-segment amounts and dots (`docs/model.md §2`),
//! and the `path.json` file format.
//!
//! `path.json` is `{"strokes": [[[x, y], ...], ...]}` with optional
//! `amount_mm3`, `lambda_mm3_per_mm` (one list per stroke, one value per
//! segment) and `dots` (`[[x, y, volume_mm3], ...]`), and a `comment`.
//! The keys that timplan's own result files add (`best.json`'s metrics,
//! configuration, …: [`RESULT_KEYS`]) are kept and ignored by the model.
//! Any other key is refused (issue 28): `"amount": 400` was once evaluated
//! at the default 1 350 mm³ without a word, and a misspelled
//! `lamda_mm3_per_mm` laid the product's amount instead of the program's.

use crate::geom::{Point, dist};
use serde_json::{Map, Value};

/// The keys a path file may have: the path's own.
pub const PATH_KEYS: [&str; 5] = [
    "strokes",
    "amount_mm3",
    "lambda_mm3_per_mm",
    "dots",
    "comment",
];

/// The keys timplan's result files (`best.json`) carry beside the path's,
/// so that a result can be read back as a path.
pub const RESULT_KEYS: [&str; 12] = [
    "product",
    "model_version",
    "converged",
    "metrics",
    "delivered",
    "regions",
    "run",
    "areas",
    "travel_mm",
    "config",
    "machine",
    "stroke_feeds_mm_per_min",
];

/// One uninterrupted polyline, dispensed with the nozzle on.
pub type Stroke = Vec<Point>;

/// A volume laid at a point while the head stands still.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dot {
    pub at: Point,
    pub volume_mm3: f64,
}

/// A dispense path.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Path {
    pub strokes: Vec<Stroke>,
    /// Total amount to lay; `None`: the path's own amount if it carries one
    /// (`lambda_mm3_per_mm` or dots), else the product's default (spec §2).
    pub amount_mm3: Option<f64>,
    /// Per-segment amount (mm³/mm), one list per stroke, one value per segment.
    pub lambda_mm3_per_mm: Option<Vec<Vec<f64>>>,
    pub dots: Vec<Dot>,
    /// Keys of the file that the model does not use, kept verbatim.
    pub extra: Map<String, Value>,
}

/// Why a `path.json` could not be read. `at` is a JSON pointer-like location
/// such as `strokes[1][3][0]`.
#[derive(Debug, thiserror::Error)]
pub enum PathError {
    #[error("{file}: not valid JSON: {message} (line {line}, column {column})")]
    Json {
        file: String,
        message: String,
        line: usize,
        column: usize,
    },
    #[error("{file}: {at}: {message}")]
    Field {
        file: String,
        at: String,
        message: String,
    },
    #[error("{file}: {source}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
}

impl Path {
    /// A path of the given strokes, nothing else.
    pub fn from_strokes(strokes: Vec<Stroke>) -> Path {
        Path {
            strokes,
            ..Path::default()
        }
    }

    /// Summed length of all strokes, mm.
    pub fn length_mm(&self) -> f64 {
        // Folded from +0.0: an empty float sum is -0.0, which prints as "-0".
        self.strokes
            .iter()
            .map(|s| crate::geom::polyline_length(s))
            .fold(0.0, |a, b| a + b)
    }

    /// Whether the path lays nothing on the grid: its strokes have zero total
    /// length and it has no dots (`docs/model.md §2`: then `V0 = 0` and all
    /// of the amount is lost). The commands refuse such a path as input.
    pub fn lays_nothing(&self) -> bool {
        self.length_mm() == 0.0 && self.dots.is_empty()
    }

    /// Number of segments (pieces between consecutive points) of all strokes.
    pub fn segment_count(&self) -> usize {
        self.strokes.iter().map(|s| s.len().saturating_sub(1)).sum()
    }

    /// Straight runs of all strokes: segments, with consecutive pieces in
    /// the same direction counted as one, and pieces of zero length not at
    /// all. A program read back comes as one piece per planned move (a
    /// serpentine of 9 segments as 768 pieces); this is what an engineer
    /// counts as its segments.
    pub fn straight_runs(&self) -> usize {
        let mut runs = 0;
        for stroke in &self.strokes {
            let mut last: Option<[f64; 2]> = None;
            for w in stroke.windows(2) {
                let d = [w[1][0] - w[0][0], w[1][1] - w[0][1]];
                let len = d[0].hypot(d[1]);
                if len == 0.0 {
                    continue;
                }
                let same = last.is_some_and(|l: [f64; 2]| {
                    let cross = l[0] * d[1] - l[1] * d[0];
                    let dot = l[0] * d[0] + l[1] * d[1];
                    dot > 0.0 && cross.abs() <= 1e-9 * len * l[0].hypot(l[1])
                });
                if !same {
                    runs += 1;
                }
                last = Some(d);
            }
        }
        runs
    }

    /// Whether the path carries its own amount (a program's): per-segment
    /// amounts or dots.
    pub fn has_own_amount(&self) -> bool {
        self.lambda_mm3_per_mm.is_some() || !self.dots.is_empty()
    }

    /// Reads a `path.json` file.
    pub fn load(file: &std::path::Path) -> Result<Path, PathError> {
        let name = file.display().to_string();
        let text = std::fs::read_to_string(file).map_err(|source| PathError::Io {
            file: name.clone(),
            source,
        })?;
        Path::from_json_str(&text, &name)
    }

    /// Parses `path.json` text; `file` names it in errors.
    pub fn from_json_str(text: &str, file: &str) -> Result<Path, PathError> {
        let value: Value = serde_json::from_str(text).map_err(|e| {
            // serde's text ends with the position, which the error gives
            // on its own: say it once.
            let text = e.to_string();
            let position = format!(" at line {} column {}", e.line(), e.column());
            PathError::Json {
                file: file.to_string(),
                message: text.strip_suffix(&position).unwrap_or(&text).to_string(),
                line: e.line(),
                column: e.column(),
            }
        })?;
        Path::from_json_value(value, file)
    }

    /// Builds a path from parsed JSON, checking every field.
    pub fn from_json_value(value: Value, file: &str) -> Result<Path, PathError> {
        let err = |at: &str, message: String| PathError::Field {
            file: file.to_string(),
            at: at.to_string(),
            message,
        };
        let Value::Object(mut map) = value else {
            return Err(err(
                "(top level)",
                "expected an object with a \"strokes\" list".into(),
            ));
        };
        let strokes_value = map.remove("strokes").ok_or_else(|| {
            err(
                "strokes",
                "missing; expected a list of strokes, each a list of [x, y] points".into(),
            )
        })?;
        if let Some(key) = map
            .keys()
            .find(|k| !PATH_KEYS.contains(&k.as_str()) && !RESULT_KEYS.contains(&k.as_str()))
        {
            let hint = PATH_KEYS
                .iter()
                .find(|known| resembles(key, known))
                .map_or_else(String::new, |known| format!(" (did you mean \"{known}\"?)"));
            return Err(err(
                key,
                format!(
                    "unknown key{hint}; a path file has \"strokes\" and may have \"amount_mm3\", \
                     \"lambda_mm3_per_mm\", \"dots\" and \"comment\" (and the keys of a \
                     timplan result file: {})",
                    RESULT_KEYS.join(", ")
                ),
            ));
        }
        let strokes_list = as_array(&strokes_value, "strokes", "a list of strokes", &err)?;
        let mut strokes = Vec::with_capacity(strokes_list.len());
        for (i, stroke) in strokes_list.iter().enumerate() {
            let at = format!("strokes[{i}]");
            let points = as_array(stroke, &at, "a list of [x, y] points", &err)?;
            let mut out = Vec::with_capacity(points.len());
            for (j, p) in points.iter().enumerate() {
                let at = format!("strokes[{i}][{j}]");
                let xy = numbers(p, &at, 2, &err)?;
                out.push([xy[0], xy[1]]);
            }
            strokes.push(out);
        }
        let amount_mm3 = match map.remove("amount_mm3") {
            None | Some(Value::Null) => None,
            Some(v) => {
                let a = number(&v, "amount_mm3", &err)?;
                if a <= 0.0 {
                    return Err(err("amount_mm3", format!("must be positive, got {a}")));
                }
                Some(a)
            }
        };
        let lambda_mm3_per_mm = match map.remove("lambda_mm3_per_mm") {
            None | Some(Value::Null) => None,
            Some(v) => {
                let lists = as_array(&v, "lambda_mm3_per_mm", "one list per stroke", &err)?;
                if lists.len() != strokes.len() {
                    return Err(err(
                        "lambda_mm3_per_mm",
                        format!(
                            "has {} lists but the path has {} strokes (one list per stroke)",
                            lists.len(),
                            strokes.len()
                        ),
                    ));
                }
                let mut out = Vec::with_capacity(lists.len());
                for (i, list) in lists.iter().enumerate() {
                    let at = format!("lambda_mm3_per_mm[{i}]");
                    let want = strokes[i].len().saturating_sub(1);
                    let values = numbers(list, &at, want, &err)?;
                    if let Some((k, l)) = values.iter().enumerate().find(|(_, l)| **l < 0.0) {
                        return Err(err(
                            &format!("{at}[{k}]"),
                            format!("must not be negative, got {l}"),
                        ));
                    }
                    out.push(values);
                }
                Some(out)
            }
        };
        let dots = match map.remove("dots") {
            None | Some(Value::Null) => Vec::new(),
            Some(v) => {
                let list = as_array(&v, "dots", "a list of [x, y, volume_mm3]", &err)?;
                let mut out = Vec::with_capacity(list.len());
                for (i, d) in list.iter().enumerate() {
                    let at = format!("dots[{i}]");
                    let xyv = numbers(d, &at, 3, &err)?;
                    if xyv[2] < 0.0 {
                        return Err(err(
                            &at,
                            format!("volume must not be negative, got {}", xyv[2]),
                        ));
                    }
                    out.push(Dot {
                        at: [xyv[0], xyv[1]],
                        volume_mm3: xyv[2],
                    });
                }
                out
            }
        };
        Ok(Path {
            strokes,
            amount_mm3,
            lambda_mm3_per_mm,
            dots,
            extra: map,
        })
    }

    /// The path as `path.json`, extra keys included.
    pub fn to_json_value(&self) -> Value {
        let mut map = self.extra.clone();
        let strokes: Vec<Value> = self
            .strokes
            .iter()
            .map(|s| {
                Value::from(
                    s.iter()
                        .map(|p| Value::from(vec![p[0], p[1]]))
                        .collect::<Vec<_>>(),
                )
            })
            .collect();
        map.insert("strokes".into(), Value::from(strokes));
        if let Some(a) = self.amount_mm3 {
            map.insert("amount_mm3".into(), Value::from(a));
        }
        if let Some(l) = &self.lambda_mm3_per_mm {
            map.insert(
                "lambda_mm3_per_mm".into(),
                serde_json::to_value(l).unwrap_or(Value::Null),
            );
        }
        if !self.dots.is_empty() {
            let dots: Vec<Value> = self
                .dots
                .iter()
                .map(|d| Value::from(vec![d.at[0], d.at[1], d.volume_mm3]))
                .collect();
            map.insert("dots".into(), Value::from(dots));
        }
        Value::Object(map)
    }

    /// Applies `f` to every point (strokes and dots).
    pub fn map_points(&self, f: impl Fn(Point) -> Point) -> Path {
        let mut out = self.clone();
        for s in &mut out.strokes {
            for p in s.iter_mut() {
                *p = f(*p);
            }
        }
        for d in &mut out.dots {
            d.at = f(d.at);
        }
        out
    }

    /// Each segment's length, per stroke.
    pub fn segment_lengths(&self) -> Vec<Vec<f64>> {
        self.strokes
            .iter()
            .map(|s| s.windows(2).map(|w| dist(w[0], w[1])).collect())
            .collect()
    }
}

fn as_array<'a, E>(
    v: &'a Value,
    at: &str,
    what: &str,
    err: &impl Fn(&str, String) -> E,
) -> Result<&'a Vec<Value>, E> {
    v.as_array()
        .ok_or_else(|| err(at, format!("expected {what}, got {}", kind(v))))
}

fn number<E>(v: &Value, at: &str, err: &impl Fn(&str, String) -> E) -> Result<f64, E> {
    match v.as_f64() {
        Some(x) if x.is_finite() => Ok(x),
        _ => Err(err(
            at,
            format!("expected a finite number, got {}", kind(v)),
        )),
    }
}

fn numbers<E>(
    v: &Value,
    at: &str,
    len: usize,
    err: &impl Fn(&str, String) -> E,
) -> Result<Vec<f64>, E> {
    let list = as_array(v, at, &format!("a list of {len} numbers"), err)?;
    if list.len() != len {
        return Err(err(
            at,
            format!("expected {len} numbers, got {}", list.len()),
        ));
    }
    list.iter()
        .enumerate()
        .map(|(k, x)| number(x, &format!("{at}[{k}]"), err))
        .collect()
}

fn kind(v: &Value) -> String {
    match v {
        Value::Null => "null".into(),
        Value::Bool(b) => format!("{b}"),
        Value::Number(n) => format!("{n}"),
        Value::String(s) => format!("the string {s:?}"),
        Value::Array(a) => format!("a list of {}", a.len()),
        Value::Object(_) => "an object".into(),
    }
}

/// Whether `key` looks like a slip for `known`: one is the start of the
/// other (`amount` for `amount_mm3`), or they differ by at most two edits
/// (`lamda_mm3_per_mm`).
fn resembles(key: &str, known: &str) -> bool {
    let (a, b): (Vec<char>, Vec<char>) = (
        key.to_lowercase().chars().collect(),
        known.chars().collect(),
    );
    if a.len() >= 3 && (b.starts_with(&a) || a.starts_with(&b)) {
        return true;
    }
    // Levenshtein distance, one row at a time.
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.iter().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let here = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != cb)).min(row[j] + 1).min(here + 1);
            prev = here;
        }
    }
    row[b.len()] <= 2
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_strokes_amount_lambda_dots_and_keeps_other_keys() {
        let p = Path::from_json_str(
            r#"{"strokes": [[[0, 0], [1, 0], [1, 2]]], "amount_mm3": 5,
                "lambda_mm3_per_mm": [[0.5, 0.25]], "dots": [[3, 4, 0.2]], "run": 7}"#,
            "p.json",
        )
        .unwrap();
        assert_eq!(p.strokes, vec![vec![[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]]]);
        assert_eq!(p.amount_mm3, Some(5.0));
        assert_eq!(p.lambda_mm3_per_mm, Some(vec![vec![0.5, 0.25]]));
        assert_eq!(
            p.dots,
            vec![Dot {
                at: [3.0, 4.0],
                volume_mm3: 0.2
            }]
        );
        assert_eq!(p.extra["run"], 7);
        let back = Path::from_json_value(p.to_json_value(), "again").unwrap();
        assert_eq!(back, p);
    }

    #[test]
    fn straight_runs_count_collinear_pieces_once() {
        let p = Path::from_strokes(vec![
            vec![
                [0.0, 0.0],
                [1.0, 0.0],
                [2.5, 0.0],
                [2.5, 0.0],
                [2.5, 3.0],
                [0.0, 3.0],
            ],
            vec![[5.0, 5.0], [6.0, 6.0]],
        ]);
        assert_eq!(p.segment_count(), 6);
        assert_eq!(p.straight_runs(), 4);
        // Turning back along the same line is a new run.
        let back = Path::from_strokes(vec![vec![[0.0, 0.0], [2.0, 0.0], [1.0, 0.0]]]);
        assert_eq!(back.straight_runs(), 2);
    }

    #[test]
    fn unknown_keys_are_refused_with_the_key_and_what_was_meant() {
        let message = |text: &str| Path::from_json_str(text, "p.json").unwrap_err().to_string();
        let m = message(r#"{"strokes": [[[0, 0], [1, 0]]], "amount": 400}"#);
        assert!(m.starts_with("p.json: amount: unknown key"), "{m}");
        assert!(m.contains(r#"did you mean "amount_mm3"?"#), "{m}");
        let m = message(r#"{"strokes": [[[0, 0], [1, 0]]], "lamda_mm3_per_mm": [[1]]}"#);
        assert!(m.contains(r#"did you mean "lambda_mm3_per_mm"?"#), "{m}");
        let m = message(r#"{"strokes": [[[0, 0], [1, 0]]], "speed": 3}"#);
        assert!(m.contains("unknown key; a path file has"), "{m}");
        // A result file reads back as a path, and a comment is kept.
        let p = Path::from_json_str(
            r#"{"strokes": [[[0, 0], [1, 0]]], "comment": "x", "metrics": {}, "config": {}}"#,
            "best.json",
        )
        .unwrap();
        assert_eq!(p.extra["comment"], "x");
    }

    #[test]
    fn wrong_lengths_and_non_numbers_are_positioned_errors() {
        let cases = [
            (r#"{"strokes": [[[0, 0], [1]]]}"#, "strokes[0][1]"),
            (r#"{"strokes": [[[0, "a"]]]}"#, "strokes[0][0][1]"),
            (
                r#"{"strokes": [[[0, 0], [1, 0]]], "lambda_mm3_per_mm": [[1, 2]]}"#,
                "lambda_mm3_per_mm[0]",
            ),
            (
                r#"{"strokes": [], "lambda_mm3_per_mm": [[1]]}"#,
                "lambda_mm3_per_mm",
            ),
            (r#"{"strokes": [], "dots": [[1, 2]]}"#, "dots[0]"),
            (r#"{"strokes": [], "amount_mm3": -1}"#, "amount_mm3"),
            (r#"{"paths": []}"#, "strokes"),
        ];
        for (text, at) in cases {
            match Path::from_json_str(text, "p.json") {
                Err(PathError::Field { at: got, .. }) => assert_eq!(got, at, "{text}"),
                other => panic!("{text}: expected an error at {at}, got {other:?}"),
            }
        }
    }

    #[test]
    fn syntax_errors_name_line_and_column() {
        match Path::from_json_str("{\n \"strokes\": [,]}", "p.json") {
            Err(e @ PathError::Json { line: 2, .. }) => {
                let text = e.to_string();
                assert_eq!(text.matches("line 2").count(), 1, "{text}");
                assert!(text.ends_with("(line 2, column 14)"), "{text}");
            }
            other => panic!("{other:?}"),
        }
    }
}
