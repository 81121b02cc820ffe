//! Whether the nozzle can lay the bead the model assumes (issue 32;
//! `docs/programs.md`, "The bead under the nozzle").
//!
//! The model lays `λ` mm³ per mm as a bead `bead_width` wide
//! (`docs/model.md §2`), so its cross-section `λ ≈ bead_width × h` stands
//! `h = λ / bead_width` tall. A nozzle that moves `dispense_z` above the
//! part shapes the top of the bead it lays: the usual bead-dispensing
//! practice sets the dispense gap to about the bead's height, and whatever
//! stands above the tip is pushed aside by it. So a bead of more than
//! `bead_width × dispense_z` per mm is not laid as the model has it: the
//! tip runs through it and it comes out about `λ / dispense_z` wide.
//! (A rounded cross-section, `λ = π/4 · w · h`, would stand taller still:
//! the rectangle is the lenient bound.)
//!
//! On an engineer's baseplate `λ` came out at 14.9 mm³/mm with a 2.5 mm
//! bead: 6 mm tall, under a nozzle 0.8 mm above the part.

use std::fmt;

/// A bead the nozzle cannot lay as modelled, with the numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TallBead {
    pub lambda_mm3_per_mm: f64,
    pub bead_width_mm: f64,
    pub dispense_z_mm: f64,
}

impl TallBead {
    /// `Some` when `λ` stands taller at `bead_width` than the nozzle's
    /// height above the part.
    pub fn check(
        lambda_mm3_per_mm: f64,
        bead_width_mm: f64,
        dispense_z_mm: f64,
    ) -> Option<TallBead> {
        (lambda_mm3_per_mm > bead_width_mm * dispense_z_mm).then_some(TallBead {
            lambda_mm3_per_mm,
            bead_width_mm,
            dispense_z_mm,
        })
    }

    pub fn height_mm(&self) -> f64 {
        self.lambda_mm3_per_mm / self.bead_width_mm
    }

    /// The most `λ` this bead width and nozzle height lay as modelled.
    pub fn lambda_max(&self) -> f64 {
        self.bead_width_mm * self.dispense_z_mm
    }
}

impl fmt::Display for TallBead {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "λ = {:.2} mm³/mm with bead_width = {} mm is a bead {:.1} mm tall, but the nozzle \
             runs dispense_z = {} mm above the part: it would run through the bead and lay it \
             about {:.1} mm wide. As modelled it lays at most {:.2} mm³/mm. Change one of: \
             dispense_z ≥ {:.1} mm (the profile's [heights]); bead_width ≥ {:.1} mm (the \
             product's [process], if the nozzle lays so wide a bead); a longer path (more \
             segments or strokes: λ = amount / path length); or less material (a smaller gap, \
             or amount_factor)",
            self.lambda_mm3_per_mm,
            self.bead_width_mm,
            self.height_mm(),
            self.dispense_z_mm,
            self.lambda_mm3_per_mm / self.dispense_z_mm,
            self.lambda_max(),
            self.height_mm(),
            self.lambda_mm3_per_mm / self.dispense_z_mm,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_baseplate_bead_is_refused_and_a_flat_one_is_not() {
        // The figures: 14.9 mm³/mm, 2.5 mm wide, nozzle at 0.8 mm.
        let tall = TallBead::check(14.9, 2.5, 0.8).expect("6 mm tall under 0.8 mm");
        assert!((tall.height_mm() - 5.96).abs() < 1e-12);
        assert!((tall.lambda_max() - 2.0).abs() < 1e-12);
        let text = tall.to_string();
        assert!(
            text.contains("6.0 mm tall") && text.contains("dispense_z ≥ 6.0 mm"),
            "{text}"
        );
        assert_eq!(
            TallBead::check(2.0, 2.5, 0.8),
            None,
            "exactly the nozzle's height"
        );
        assert_eq!(TallBead::check(1.2, 2.5, 0.8), None);
    }
}
