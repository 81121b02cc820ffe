//! Program text: numbers as the program prints them (and as a reader gets
//! them back), user text made inert for comments, the template rendered with
//! minijinja, and the line layout common to every dialect (`N` numbers,
//! `%` wrapping).

use super::emit::EmitError;
use super::profile::{CommentStyle, Profile};
use crate::geom::Point;

/// The longest comment text kept (LinuxCNC refuses lines over 256 characters).
const COMMENT_MAX_CHARS: usize = 120;

/// User text made inert for a comment: every character that could close or
/// open a comment, end the line, start a checksum (Marlin `*`) or make an
/// active comment (LinuxCNC `(MSG,`, `(DEBUG,`, `(LOGOPEN,` need the comma)
/// becomes a space; anything outside printable ASCII becomes `?`.
pub fn inert_text(text: &str) -> String {
    let cleaned: String = text
        .chars()
        .map(|c| match c {
            '(' | ')' | ';' | '%' | '*' | ',' => ' ',
            c if c.is_ascii_control() || c.is_whitespace() => ' ',
            c if !c.is_ascii() => '?',
            c => c,
        })
        .collect();
    let words: Vec<&str> = cleaned.split(' ').filter(|w| !w.is_empty()).collect();
    words.join(" ").chars().take(COMMENT_MAX_CHARS).collect()
}

/// A whole comment in the profile's style.
pub fn comment(style: CommentStyle, text: &str) -> String {
    match style {
        CommentStyle::Parens => format!("({})", inert_text(text)),
        CommentStyle::Semicolon => format!("; {}", inert_text(text)),
    }
}

/// Numbers as the program writes them, and as a reader gets them back.
pub struct Numbers {
    pub decimals: usize,
    /// `false`: only the values are wanted (the amount solve's moves, the
    /// optimizer's plans), and `text` gives empty strings.
    pub with_text: bool,
}

impl Numbers {
    pub fn text(&self, v: f64) -> String {
        if !self.with_text {
            return String::new();
        }
        let s = format!("{:.*}", self.decimals, v);
        // "-0.0000" reads as 0 but looks like a sign error to an operator.
        if s.trim_start_matches('-')
            .chars()
            .all(|c| c == '0' || c == '.')
        {
            s.trim_start_matches('-').to_string()
        } else {
            s
        }
    }

    /// `v` as the program prints it, read back: the nearest number of
    /// `decimals` places, without writing the text. `k / 10^d` for the
    /// integer `k` nearest `v·10^d` is the double nearest that decimal, as
    /// parsing the text gives; where `v·10^d` lies within rounding of a
    /// half, the product's own rounding could pick the wrong `k`, so the
    /// text decides.
    pub fn value(&self, v: f64) -> f64 {
        let scale = 10f64.powi(self.decimals as i32);
        let x = v * scale;
        let frac = (x - x.trunc()).abs();
        if !x.is_finite() || x.abs() >= 2f64.powi(30) || (frac - 0.5).abs() < 1e-6 {
            let text = Numbers {
                decimals: self.decimals,
                with_text: true,
            }
            .text(v);
            return text.parse().unwrap_or(v);
        }
        // + 0.0: "-0.0000" is printed as 0.
        x.round() / scale + 0.0
    }

    /// The value rounded as printed, and its text.
    pub fn round(&self, v: f64) -> (f64, String) {
        (self.value(v), self.text(v))
    }

    pub fn point(&self, p: Point) -> Point {
        [self.value(p[0]), self.value(p[1])]
    }
}

pub fn render<C: serde::Serialize>(
    profile: &Profile,
    style: CommentStyle,
    ctx: &C,
) -> Result<String, EmitError> {
    let name = profile.template.path.display().to_string();
    let fail = |e: minijinja::Error| EmitError::Template {
        template: name.clone(),
        message: match e.line() {
            Some(line) => format!("line {line}: {e}"),
            None => e.to_string(),
        },
    };
    let mut env = minijinja::Environment::new();
    env.set_undefined_behavior(minijinja::UndefinedBehavior::Strict);
    env.set_auto_escape_callback(|_| minijinja::AutoEscape::None);
    env.set_trim_blocks(true);
    env.set_lstrip_blocks(true);
    env.add_function("comment", move |text: String| comment(style, &text));
    env.add_template("program", &profile.template.text)
        .map_err(fail)?;
    env.get_template("program")
        .and_then(|t| t.render(ctx))
        .map_err(fail)
}

/// Line layout common to every dialect: blank lines dropped, `N` numbers on
/// every block that is not a comment, `%` or `O` line, `%` wrapping. `N`
/// numbers past the profile's `sequence_digits` are refused (Fanuc reads
/// five).
pub fn layout(rendered: &str, profile: &Profile) -> Result<String, EmitError> {
    let opener = match profile.program.comment {
        CommentStyle::Parens => '(',
        CommentStyle::Semicolon => ';',
    };
    let mut lines: Vec<String> = Vec::new();
    let mut number = 0u64;
    for line in rendered
        .lines()
        .map(str::trim_end)
        .filter(|l| !l.trim().is_empty())
    {
        let line = line.trim_start();
        match profile.program.line_number_step {
            Some(step) if !line.starts_with(['%', 'O', opener]) => {
                number += step as u64;
                let digits = profile.program.sequence_digits;
                if number >= 10u64.pow(digits.min(9)) {
                    return Err(EmitError::SequenceNumbers { number, digits });
                }
                lines.push(format!("N{number} {line}"));
            }
            _ => lines.push(line.to_string()),
        }
    }
    if profile.program.percent {
        lines.insert(0, "%".into());
        lines.push("%".into());
    }
    let mut text = lines.join("\n");
    text.push('\n');
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_value_is_its_printed_text_read_back() {
        // Halves, near-halves, negative zeros, large and tiny numbers, and a
        // sweep of pseudo-random ones (a fixed LCG: the test is the same
        // every time).
        let mut cases = vec![
            0.5, -0.5, 2.5, 0.00005, -0.00004, 1.23455, 1.23445, 599.99995,
        ];
        let mut x: u64 = 0x2545_F491_4F6C_DD1D;
        for _ in 0..20_000 {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let u = (x >> 11) as f64 / (1u64 << 53) as f64;
            cases.push((u - 0.3) * 2000.0);
            cases.push(((u * 1e5).round() + 0.5) / 1e5);
        }
        for decimals in 0..=6 {
            let n = Numbers {
                decimals,
                with_text: true,
            };
            for &v in &cases {
                let read: f64 = n.text(v).parse().unwrap();
                assert_eq!(
                    n.value(v).to_bits(),
                    read.to_bits(),
                    "{v} at {decimals} decimals"
                );
            }
        }
    }

    #[test]
    fn user_text_cannot_leave_the_comment() {
        assert_eq!(inert_text("pad ) ; G0 Z-50 ("), "pad G0 Z-50");
        assert_eq!(inert_text("a\nG0 Z-50\r%"), "a G0 Z-50");
        assert_eq!(inert_text("MSG,hello"), "MSG hello");
        assert_eq!(inert_text("Wärmeleitpaste*12"), "W?rmeleitpaste 12");
        assert_eq!(comment(CommentStyle::Parens, "x)y"), "(x y)");
        assert_eq!(comment(CommentStyle::Semicolon, "x\ny"), "; x y");
        assert_eq!(inert_text(&"a".repeat(500)).len(), COMMENT_MAX_CHARS);
    }

    #[test]
    fn numbers_print_without_negative_zero() {
        let n = Numbers {
            decimals: 3,
            with_text: true,
        };
        assert_eq!(n.text(-0.0001), "0.000");
        assert_eq!(n.text(-0.0006), "-0.001");
        assert_eq!(n.round(12.34567), (12.346, "12.346".to_string()));
    }
}
