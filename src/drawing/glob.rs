//! Layer globs (`docs/cad.md`, "Mapping layers to regions"): layer names
//! compare case-insensitively, as CAD programs treat them; `*` matches any
//! run of characters and `?` one character.

/// True when `name` matches `glob`.
pub fn layer_matches(glob: &str, name: &str) -> bool {
    let glob: Vec<char> = glob.to_lowercase().chars().collect();
    let name: Vec<char> = name.to_lowercase().chars().collect();
    matches(&glob, &name)
}

/// Classic backtracking over the last `*`: linear in practice for names.
fn matches(glob: &[char], name: &[char]) -> bool {
    let (mut g, mut n) = (0, 0);
    let mut star: Option<(usize, usize)> = None;
    while n < name.len() {
        if g < glob.len() && (glob[g] == '?' || glob[g] == name[n]) {
            g += 1;
            n += 1;
        } else if g < glob.len() && glob[g] == '*' {
            star = Some((g, n));
            g += 1;
        } else if let Some((sg, sn)) = star {
            g = sg + 1;
            n = sn + 1;
            star = Some((sg, sn + 1));
        } else {
            return false;
        }
    }
    glob[g..].iter().all(|&c| c == '*')
}

#[cfg(test)]
mod tests {
    use super::layer_matches;

    #[test]
    fn globs_match_case_insensitively_with_star_and_question_mark() {
        assert!(layer_matches("TIM", "tim"));
        assert!(layer_matches("KEEPOUT*", "keepout-usb"));
        assert!(layer_matches("KEEPOUT*", "KEEPOUT"));
        assert!(layer_matches("pad?", "PAD2"));
        assert!(layer_matches("*out*", "KEEPOUT-1"));
        assert!(!layer_matches("pad?", "PAD"));
        assert!(!layer_matches("TIM", "TIM2"));
        assert!(!layer_matches("KEEPOUT*", "SCREWS"));
    }
}
