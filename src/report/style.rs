//! The look shared by every picture: colours, number formatting, fonts and
//! HTML escaping. Numbers are written with fixed decimals (trailing zeros
//! trimmed), so the same input always gives the same bytes.

/// An sRGB colour, 8 bits per channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    pub const WHITE: Rgb = Rgb(255, 255, 255);

    /// `#rrggbb`.
    pub fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }

    /// `self` moved towards `other` by `t` in `[0, 1]` (0: `self`).
    pub fn towards(self, other: Rgb, t: f64) -> Rgb {
        let t = unit(t);
        let mix = |a: u8, b: u8| (f64::from(a) + (f64::from(b) - f64::from(a)) * t).round() as u8;
        Rgb(
            mix(self.0, other.0),
            mix(self.1, other.1),
            mix(self.2, other.2),
        )
    }
}

/// Cooling surface.
pub const COOLING: Rgb = Rgb(76, 175, 80);
/// Taboo zones.
pub const TABOO: Rgb = Rgb(211, 47, 47);
pub const COOLING_EDGE: Rgb = Rgb(27, 94, 32);
pub const TABOO_EDGE: Rgb = Rgb(127, 0, 0);
/// Vents (through-holes that let air out: `docs/model.md §1`), outlined
/// dashed in blue over their own fill, so that a vented screw hole is told
/// from a closed one at a glance.
pub const VENT_EDGE: Rgb = Rgb(21, 101, 192);
/// The bead of material as laid (light yellow) and its rim.
pub const BEAD: Rgb = Rgb(255, 241, 118);
pub const BEAD_EDGE: Rgb = Rgb(158, 125, 0);
/// The path's centre line, arrows and markers.
pub const PATH_INK: Rgb = Rgb(33, 33, 33);
/// Squeezed material, drawn over the target areas.
pub const MATERIAL: Rgb = Rgb(97, 97, 97);
/// Trapped air after squeezing.
pub const VOID: Rgb = Rgb(255, 214, 0);
/// Cooling cells the material has not reached (coverage per region).
pub const DRY: Rgb = Rgb(106, 27, 154);
/// Trapped air right after dispensing.
pub const INITIAL_VOID: Rgb = Rgb(255, 145, 0);
pub const INK: Rgb = Rgb(33, 33, 33);
pub const MUTED: Rgb = Rgb(117, 117, 117);
pub const FRAME: Rgb = Rgb(158, 158, 158);
pub const GRID_LINE: Rgb = Rgb(230, 230, 230);
/// Ground where a picture reaches past the grid (not modelled).
pub const OUTSIDE_GRID: Rgb = Rgb(238, 238, 238);

/// Opacity of the grey over a cell that is fully covered: a little below 1
/// so that covered taboo (red) still shows through as reddish grey.
pub const MATERIAL_MAX_OPACITY: f64 = 0.85;

/// A qualitative palette for runs and series (Tableau 10).
pub const PALETTE: [Rgb; 10] = [
    Rgb(31, 119, 180),
    Rgb(255, 127, 14),
    Rgb(44, 160, 44),
    Rgb(214, 39, 40),
    Rgb(148, 103, 189),
    Rgb(140, 86, 75),
    Rgb(227, 119, 194),
    Rgb(127, 127, 127),
    Rgb(188, 189, 34),
    Rgb(23, 190, 207),
];

/// Sequential colour scale for amounts (viridis, sampled at 9 stops), `t`
/// in `[0, 1]` from low (dark blue) to high (yellow).
pub fn sequential(t: f64) -> Rgb {
    const STOPS: [Rgb; 9] = [
        Rgb(68, 1, 84),
        Rgb(71, 45, 123),
        Rgb(59, 82, 139),
        Rgb(44, 114, 142),
        Rgb(33, 145, 140),
        Rgb(40, 174, 128),
        Rgb(94, 201, 98),
        Rgb(173, 220, 48),
        Rgb(253, 231, 37),
    ];
    let x = unit(t) * (STOPS.len() - 1) as f64;
    let k = (x.floor() as usize).min(STOPS.len() - 2);
    STOPS[k].towards(STOPS[k + 1], x - k as f64)
}

/// `x` clamped to `[0, 1]`; NaN reads as 0 (nothing there).
pub fn unit(x: f64) -> f64 {
    if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) }
}

/// `x` with at most `decimals` decimals, trailing zeros and a negative zero
/// dropped: `num(2.50, 3) == "2.5"`, `num(-0.0001, 3) == "0"`.
pub fn num(x: f64, decimals: usize) -> String {
    if !x.is_finite() {
        return if x.is_nan() {
            "NaN".into()
        } else if x > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        };
    }
    let mut s = format!("{x:.decimals$}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" {
        s = "0".into();
    }
    s
}

/// A share in `[0, 1]` as a percentage with one decimal: `0.917 → "91.7 %"`.
pub fn percent(x: f64) -> String {
    if x.is_finite() {
        format!("{:.1} %", x * 100.0)
    } else {
        num(x, 0)
    }
}

/// A value for a table or a tick label: four significant digits, scientific
/// notation outside `[1e-3, 1e6)`.
pub fn sig(x: f64) -> String {
    if !x.is_finite() {
        return num(x, 0);
    }
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if !(1e-3..1e6).contains(&a) {
        let s = format!("{x:.3e}");
        // 1.500e4 → 1.5e4
        return match s.split_once('e') {
            Some((m, e)) => {
                let m = if m.contains('.') {
                    m.trim_end_matches('0').trim_end_matches('.')
                } else {
                    m
                };
                format!("{m}e{e}")
            }
            None => s,
        };
    }
    let digits = 4 - 1 - a.log10().floor() as i32;
    num(x, digits.max(0) as usize)
}

/// Escapes text for HTML content and attribute values.
pub fn html_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

/// Font stack for every picture (DejaVu Sans is on Linux machines and
/// browsers fall back to their sans-serif).
pub const FONT: &str = "DejaVu Sans, Helvetica, Arial, sans-serif";

/// Width of `text` in px at `size_px`, estimated for laying out labels
/// (a sans-serif glyph averages about 0.58 em).
pub fn text_width_px(text: &str, size_px: f64) -> f64 {
    text.chars().count() as f64 * size_px * 0.58
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_fixed_decimals_without_trailing_zeros() {
        assert_eq!(num(2.5, 3), "2.5");
        assert_eq!(num(2.0, 3), "2");
        assert_eq!(num(1.23456, 3), "1.235");
        assert_eq!(num(-0.0001, 3), "0");
        assert_eq!(num(120.0, 0), "120");
        assert_eq!(num(f64::INFINITY, 2), "inf");
    }

    #[test]
    fn significant_digits_switch_to_scientific_outside_the_readable_range() {
        assert_eq!(sig(0.086457), "0.08646");
        assert_eq!(sig(1234.5678), "1235");
        assert_eq!(sig(15000000.0), "1.5e7");
        assert_eq!(sig(0.00012), "1.2e-4");
        assert_eq!(sig(0.0), "0");
    }

    #[test]
    fn colour_blend_ends_and_middle() {
        assert_eq!(Rgb::WHITE.towards(COOLING, 0.0), Rgb::WHITE);
        assert_eq!(Rgb::WHITE.towards(COOLING, 1.0), COOLING);
        assert_eq!(
            Rgb(0, 0, 0).towards(Rgb(200, 100, 50), 0.5),
            Rgb(100, 50, 25)
        );
        assert_eq!(Rgb::WHITE.towards(COOLING, f64::NAN), Rgb::WHITE);
    }

    #[test]
    fn sequential_scale_runs_from_dark_to_light() {
        let luma = |c: Rgb| 0.3 * f64::from(c.0) + 0.59 * f64::from(c.1) + 0.11 * f64::from(c.2);
        let mut last = -1.0;
        for k in 0..=20 {
            let l = luma(sequential(k as f64 / 20.0));
            assert!(l > last, "step {k}: {l} after {last}");
            last = l;
        }
    }

    #[test]
    fn html_escape_covers_markup_characters() {
        assert_eq!(
            html_escape(r#"<a & "b" 'c'>"#),
            "&lt;a &amp; &quot;b&quot; &#39;c&#39;&gt;"
        );
    }
}
