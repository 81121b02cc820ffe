//! The strategy parameters of Hansen's tutorial (arXiv:1604.00772, Table 1):
//! they depend on the dimension `n` and the population `λ` alone, never on
//! the objective. The mean is recombined from the μ best with positive
//! weights; the rank-μ update also gives the λ − μ worst negative weights
//! (the tutorial's default, "active" CMA), which the textbook figures of
//! `docs/optimizer.md` need: with positive weights only, the 10-D ellipsoid
//! takes a median of 5 932 evaluations instead of about 4 300.

use super::CmaesError;

/// Default population `4 + ⌊3 ln n⌋` (eq. 48).
pub fn default_population(n: usize) -> usize {
    4 + (3.0 * libm::log(n as f64)).floor() as usize
}

/// Everything Table 1 fixes for a given `(n, λ)`.
#[derive(Debug, Clone)]
pub struct Strategy {
    pub n: usize,
    pub lambda: usize,
    pub mu: usize,
    /// `w_1 ≥ … ≥ w_μ > 0` summing to 1, then `0 ≥ w_{μ+1} ≥ … ≥ w_λ`.
    pub weights: Vec<f64>,
    pub mu_eff: f64,
    pub c_m: f64,
    pub c_sigma: f64,
    pub d_sigma: f64,
    pub c_c: f64,
    pub c_1: f64,
    pub c_mu: f64,
    /// `E‖N(0, I)‖`.
    pub chi_n: f64,
    /// Evaluations between two eigendecompositions of `C`.
    pub eigen_interval_evaluations: f64,
}

impl Strategy {
    pub fn new(n: usize, lambda: usize) -> Result<Strategy, CmaesError> {
        if lambda < 2 {
            return Err(CmaesError::Population { population: lambda });
        }
        let nf = n as f64;
        let mu = lambda / 2;

        // (eq. 49) w'_i = ln((λ+1)/2) − ln i, i = 1..λ: positive for the μ best.
        let raw: Vec<f64> = (1..=lambda)
            .map(|i| libm::log((lambda as f64 + 1.0) / 2.0) - libm::log(i as f64))
            .collect();
        let (best, worst) = raw.split_at(mu);
        let variance_effective =
            |w: &[f64]| w.iter().sum::<f64>().powi(2) / w.iter().map(|w| w * w).sum::<f64>();
        let mu_eff = variance_effective(best);
        let mu_eff_minus = if worst.iter().any(|w| *w != 0.0) {
            variance_effective(worst)
        } else {
            0.0
        };

        // (eq. 55) step-size control.
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;

        // (eq. 56) cumulation for the rank-one update.
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);

        // Table 1, α_cov = 2: rank-one and rank-μ learning rates, in the form
        // the reference `cmaes` library (0.13) uses; the 1e-8 keeps
        // 1 − c_1 − c_μ > 0 for very large populations.
        let alpha_cov = 2.0;
        let c_1 = alpha_cov / ((nf + 1.3).powi(2) + mu_eff);
        let c_mu = (1.0 - c_1 - 1e-8).min(
            alpha_cov * (mu_eff - 2.0 + 1.0 / mu_eff)
                / ((nf + 2.0).powi(2) + alpha_cov * mu_eff / 2.0),
        );

        // (eq. 50–52) the negative weights' total: small enough that the
        // rank-one and rank-μ updates keep their balance (50), that the
        // negative side's μ_eff⁻ counts (51), and that C stays positive
        // definite (52).
        let alpha_mu_minus = 1.0 + c_1 / c_mu;
        let alpha_mu_eff_minus = 1.0 + 2.0 * mu_eff_minus / (mu_eff + 2.0);
        let alpha_posdef_minus = (1.0 - c_1 - c_mu) / (nf * c_mu);
        let negative_total = alpha_mu_minus
            .min(alpha_mu_eff_minus)
            .min(alpha_posdef_minus);

        // (eq. 53) positive weights sum to 1, negative ones to −negative_total.
        let positive_sum: f64 = raw.iter().filter(|w| **w >= 0.0).sum();
        let negative_sum: f64 = -raw.iter().filter(|w| **w < 0.0).sum::<f64>();
        let weights: Vec<f64> = raw
            .iter()
            .map(|w| {
                if *w >= 0.0 {
                    w / positive_sum
                } else {
                    negative_total * w / negative_sum
                }
            })
            .collect();

        // E‖N(0, I)‖ ≈ √n (1 − 1/(4n) + 1/(21 n²)) (with eq. 44).
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));

        // Tutorial B.2 / its source: refreshing B and D once every
        // λ/(c_1 + c_μ)/n/10 evaluations keeps the O(n³) work at O(n²) per
        // sample without hurting the adaptation.
        let eigen_interval_evaluations = lambda as f64 / (c_1 + c_mu) / nf / 10.0;

        Ok(Strategy {
            n,
            lambda,
            mu,
            weights,
            mu_eff,
            c_m: 1.0, // (eq. 54)
            c_sigma,
            d_sigma,
            c_c,
            c_1,
            c_mu,
            chi_n,
            eigen_interval_evaluations,
        })
    }

    /// Generations without improvement after which a run is flat (spec:
    /// `10 + ⌈30 n / λ⌉`).
    pub fn flat_window(&self) -> usize {
        10 + (30 * self.n).div_ceil(self.lambda)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_population_is_4_plus_floor_3_ln_n() {
        assert_eq!(default_population(1), 4);
        assert_eq!(default_population(2), 6); // 3 ln 2 = 2.08
        assert_eq!(default_population(10), 10); // 3 ln 10 = 6.91
        assert_eq!(default_population(22), 13); // 3 ln 22 = 9.27
    }

    #[test]
    fn table_1_values_for_n_10_lambda_10() {
        let s = Strategy::new(10, 10).unwrap();
        assert_eq!(s.mu, 5);
        // w'_i = ln 5.5 − ln i: 1.7047, 1.0116, 0.6061, 0.3185, 0.0953 (sum
        // 3.7362), then −0.0870 … −0.5978 (sum −1.7932).
        let positive = [0.456_27, 0.270_75, 0.162_23, 0.085_23, 0.025_51];
        // Negative side scaled to min(α_μ⁻ = 1 + c_1/c_μ = 1.7583,
        // α_μeff⁻ = 2.5440, α_posdef⁻ = 4.7859) in total.
        let negative = [-0.085_32, -0.236_48, -0.367_41, -0.482_91, -0.586_22];
        let expected = positive.iter().chain(&negative);
        for (w, e) in s.weights.iter().zip(expected) {
            assert!((w - e).abs() < 1e-4, "{w} vs {e}");
        }
        assert_eq!(s.weights.len(), 10);
        assert!((s.weights[..5].iter().sum::<f64>() - 1.0).abs() < 1e-15);
        assert!((s.weights[5..].iter().sum::<f64>() + 1.758_34).abs() < 1e-5);
        assert!((s.mu_eff - 3.1672).abs() < 1e-4, "{}", s.mu_eff);
        assert!((s.c_sigma - 5.1672 / 18.1672).abs() < 1e-4);
        assert!((s.d_sigma - (1.0 + s.c_sigma)).abs() < 1e-15); // √(2.17/11) < 1
        assert!((s.c_c - 4.3167 / 14.6334).abs() < 1e-4);
        assert!((s.c_1 - 0.015_283_8).abs() < 1e-7);
        assert!((s.c_mu - 2.0 * (1.1672 + 0.31574) / (144.0 + 3.1672)).abs() < 1e-5);
        assert!((s.chi_n - 3.0847).abs() < 1e-4, "{}", s.chi_n);
    }

    #[test]
    fn flat_window_is_10_plus_ceil_30n_over_lambda() {
        assert_eq!(Strategy::new(10, 10).unwrap().flat_window(), 40);
        assert_eq!(Strategy::new(22, 13).unwrap().flat_window(), 10 + 51); // 660/13 = 50.8
    }

    #[test]
    fn population_below_two_is_an_error() {
        assert!(matches!(
            Strategy::new(3, 1),
            Err(CmaesError::Population { population: 1 })
        ));
    }
}
