//! RS274NGC parameters (`docs/programs.md`, Import): numbered `#1`–`#5602`,
//! named `#<x>` (local to the subroutine call that set it) and `#<_x>`
//! (global). The persistent ones start as in a fresh LinuxCNC `.var` file:
//! all zero but `#5220` = 1 (G54 selected). The predefined, read-only
//! values (`#<_x>`, `#5420`, ...) are the interpreter's to answer
//! (`interp::Interpreter` implements `expr::Params` over this store).

use std::collections::HashMap;

/// LinuxCNC's `RS274NGC_MAX_PARAMETERS`.
pub const MAX_NUMBERED: usize = 5602;

/// The coordinate system selected (1 = G54 … 9 = G59.3).
pub const COORD_SYSTEM: usize = 5220;
/// G28's stored position: X, Y, Z at 5161…5163.
pub const G28_HOME: usize = 5161;
/// G30's stored position.
pub const G30_HOME: usize = 5181;
/// Whether the G92 offsets apply (1) or not (0), then X, Y, Z at 5211….
pub const G92_ENABLED: usize = 5210;
pub const G92_OFFSET: usize = 5211;
/// G54's X at 5221; each system has 20 (X…W at +0…+8, R at +9).
pub const G54_OFFSET: usize = 5221;

/// The first offset parameter of coordinate system `n` (1…9).
pub fn system_offset(n: usize) -> usize {
    G54_OFFSET + 20 * (n - 1)
}

/// The parameter store.
#[derive(Debug, Clone)]
pub struct Store {
    numbered: Vec<f64>,
    globals: HashMap<String, f64>,
    /// One map per call level; the last is the running one.
    locals: Vec<HashMap<String, f64>>,
}

impl Default for Store {
    fn default() -> Store {
        let mut numbered = vec![0.0; MAX_NUMBERED + 1];
        numbered[COORD_SYSTEM] = 1.0;
        Store {
            numbered,
            globals: HashMap::new(),
            locals: vec![HashMap::new()],
        }
    }
}

/// A numbered parameter's index from its value, if it is one.
pub fn index(value: f64) -> Result<usize, String> {
    let n = value.round();
    if (value - n).abs() > 1e-4 || !(1.0..=MAX_NUMBERED as f64).contains(&n) {
        return Err(format!(
            "#{value} is no parameter: numbered parameters run from #1 to #{MAX_NUMBERED}"
        ));
    }
    Ok(n as usize)
}

impl Store {
    pub fn get(&self, n: usize) -> f64 {
        self.numbered[n]
    }

    pub fn set(&mut self, n: usize, value: f64) {
        self.numbered[n] = value;
    }

    /// A named parameter set by the program, if it was.
    pub fn named(&self, name: &str) -> Option<f64> {
        if name.starts_with('_') {
            self.globals.get(name).copied()
        } else {
            self.locals.last().and_then(|m| m.get(name)).copied()
        }
    }

    pub fn set_named(&mut self, name: &str, value: f64) {
        if name.starts_with('_') {
            self.globals.insert(name.to_string(), value);
        } else if let Some(scope) = self.locals.last_mut() {
            scope.insert(name.to_string(), value);
        }
    }

    /// A subroutine call: `#1`…`#30` become the arguments (the rest 0) and
    /// named locals start empty; returns the caller's `#1`…`#30`.
    pub fn enter(&mut self, args: &[f64]) -> [f64; 30] {
        let mut saved = [0.0; 30];
        saved.copy_from_slice(&self.numbered[1..=30]);
        for (k, slot) in self.numbered[1..=30].iter_mut().enumerate() {
            *slot = args.get(k).copied().unwrap_or(0.0);
        }
        self.locals.push(HashMap::new());
        saved
    }

    /// The return from a call: the caller's `#1`…`#30` and locals come back.
    pub fn leave(&mut self, saved: &[f64; 30]) {
        self.numbered[1..=30].copy_from_slice(saved);
        if self.locals.len() > 1 {
            self.locals.pop();
        }
    }
}
