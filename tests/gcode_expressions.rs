//! The expression evaluator against an independent evaluation: a table of
//! random expression trees printed as RS274NGC text and evaluated by
//! Python's float arithmetic under LinuxCNC's rules
//! (`tests/data/gcode/make_expressions.py`, seed fixed). Every value must
//! agree; every domain error (division by zero, SQRT of a negative, ...)
//! and every malformed text must be an error, never a panic.

use timplan::gcode::expr::{self, Params};

/// No parameters: the table's expressions use none.
struct NoParams;

impl Params for NoParams {
    fn numbered(&self, index: f64) -> Result<f64, String> {
        Err(format!("#{index}"))
    }
    fn named(&self, name: &str) -> Result<f64, String> {
        Err(format!("#<{name}>"))
    }
    fn exists(&self, _: &str) -> bool {
        false
    }
}

#[test]
fn every_expression_of_the_table_has_pythons_value_or_error() {
    let table = include_str!("data/gcode/expressions.txt");
    let (mut values, mut errors, mut malformed, mut mutated) = (0, 0, 0, 0);
    for (k, line) in table.lines().enumerate() {
        let (expected, text) = line.split_once('\t').expect("value<TAB>text");
        let read = std::panic::catch_unwind(|| expr::read(text).map(|e| e.eval(&NoParams)));
        let read = read.unwrap_or_else(|_| panic!("line {}: panicked on {text:?}", k + 1));
        match expected {
            "malformed" => {
                assert!(read.is_err(), "line {}: {text:?} read as {read:?}", k + 1);
                malformed += 1;
            }
            "mutated" => mutated += 1,
            "error" => {
                // No value: an error, or an infinity or NaN (which the
                // interpreter refuses in a word).
                let value = read.unwrap_or_else(|e| panic!("line {}: {text:?}: {e:?}", k + 1));
                assert!(
                    value.as_ref().map_or(true, |v| !v.is_finite()),
                    "line {}: {text:?} gave {value:?}",
                    k + 1
                );
                errors += 1;
            }
            v => {
                let want: f64 = v.parse().unwrap();
                let got = read
                    .unwrap_or_else(|e| panic!("line {}: {text:?}: {e:?}", k + 1))
                    .unwrap_or_else(|e| panic!("line {}: {text:?}: {e}", k + 1));
                let scale = want.abs().max(1.0);
                assert!(
                    (got - want).abs() <= 1e-9 * scale,
                    "line {}: {text:?} is {got}, Python says {want}",
                    k + 1
                );
                values += 1;
            }
        }
    }
    assert!(values > 1000 && errors > 100 && malformed > 20 && mutated > 100);
}

#[test]
fn the_manuals_rules_hold() {
    let v = |t: &str| expr::read(t).unwrap().eval(&NoParams).unwrap();
    assert_eq!(v("[2 ** 3 ** 2]"), 64.0, "left to right");
    assert_eq!(v("[1 + 2 * 3 - 4 / 8]"), 6.5);
    assert_eq!(v("[1 LT 2 AND 3]"), 1.0, "comparison before AND");
    assert_eq!(v("[-7 MOD 3]"), 2.0, "MOD is never negative");
    assert_eq!(v("ROUND[-2.5]"), -3.0, "half away from zero");
    assert_eq!(v("[1 EQ 1.00005]"), 1.0, "EQ within 0.0001");
    assert_eq!(v("ATAN[1]/[-1]"), 135.0);
    assert_eq!(v("- [2] "), -2.0);
    assert_eq!(v("[fix[-1.5] + fup[1.2]]"), -2.0 + 2.0);
    for bad in [
        "[1 / 0]",
        "SQRT[-1]",
        "LN[0]",
        "ACOS[2]",
        "[-8 ** 0.5]",
        "[1 MOD 0]",
    ] {
        assert!(expr::read(bad).unwrap().eval(&NoParams).is_err(), "{bad}");
    }
}
