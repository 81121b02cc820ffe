//! Our own (μ/μ_w, λ)-CMA-ES (`docs/optimizer.md`, "CMA-ES"), written after
//! Hansen's tutorial (arXiv:1604.00772, 2016) with its default parameters:
//! weighted recombination of the μ best (positive weights), cumulative
//! step-size adaptation, rank-one and rank-μ covariance updates (the rank-μ
//! update with the tutorial's negative weights for the worst). Each update
//! line names the tutorial equation it implements, as the CyberAgent
//! `cmaes` library does.
//!
//! It promises:
//! - an ask/tell interface, so that the caller decides how candidates are
//!   evaluated (one by one, in batches, across runs);
//! - box bounds: a candidate outside the box is resampled up to 100 times,
//!   then clipped (spec);
//! - determinism: one `Xoshiro256PlusPlus` stream seeded from the
//!   configuration is the only randomness, and every reduction runs in a
//!   fixed order, so a seed gives the same bits on any machine and thread
//!   count;
//! - no panic on bad input: configurations and told values are checked.
//!
//! `minimize` / `minimize_batch` (in `driver`) run a budget with optional
//! IPOP restarts.

mod config;
mod driver;
mod eigen;
mod params;
mod stagnation;

pub use config::{CmaesConfig, CmaesError};
pub use driver::{Minimized, Restarts, RunSummary, minimize, minimize_batch};
pub use params::default_population;
pub use stagnation::Stagnation;

use config::validate;
use eigen::{Decomposition, decompose};
use nalgebra::DMatrix;
use params::Strategy;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::collections::VecDeque;

/// Resamples of a candidate outside the box before it is clipped (spec).
const MAX_RESAMPLES: usize = 100;

/// One CMA-ES run: the search distribution `N(m, σ² C)` and its paths.
#[derive(Debug, Clone)]
pub struct Cmaes {
    strategy: Strategy,
    mean: Vec<f64>,
    sigma: f64,
    c: DMatrix<f64>,
    eigen: Decomposition,
    p_sigma: Vec<f64>,
    p_c: Vec<f64>,
    generation: usize,
    evaluations_told: usize,
    eigen_at_evaluations: usize,
    /// `(1 − c_σ)^{2(g+1)}` for the `h_σ` test, kept as a running product
    /// rather than a power of a growing exponent.
    p_sigma_decay: f64,
    /// The run's best told value after each of the last generations.
    best_history: VecDeque<f64>,
    best: Option<(Vec<f64>, f64)>,
    breakdown: bool,
    /// The configuration of the first run: its box, σ0, and the start mean
    /// that centres an unbounded restart.
    cfg: CmaesConfig,
    rng: Xoshiro256PlusPlus,
}

impl Cmaes {
    pub fn new(cfg: &CmaesConfig) -> Result<Cmaes, CmaesError> {
        validate(cfg)?;
        let rng = Xoshiro256PlusPlus::seed_from_u64(cfg.seed);
        let population = cfg
            .population
            .unwrap_or_else(|| default_population(cfg.mean0.len()));
        Cmaes::start(cfg.mean0.clone(), cfg.clone(), population, rng)
    }

    fn start(
        mean: Vec<f64>,
        cfg: CmaesConfig,
        population: usize,
        rng: Xoshiro256PlusPlus,
    ) -> Result<Cmaes, CmaesError> {
        let n = mean.len();
        let strategy = Strategy::new(n, population)?;
        Ok(Cmaes {
            strategy,
            mean,
            sigma: cfg.sigma0,
            c: DMatrix::identity(n, n),
            eigen: Decomposition::identity(n),
            p_sigma: vec![0.0; n],
            p_c: vec![0.0; n],
            generation: 0,
            evaluations_told: 0,
            eigen_at_evaluations: 0,
            p_sigma_decay: 1.0,
            best_history: VecDeque::new(),
            best: None,
            breakdown: false,
            cfg,
            rng,
        })
    }

    /// IPOP (spec): a fresh run with `population` candidates from a new
    /// random mean, uniform in the box (unbounded: in `mean0 ± 2 σ0`), drawn
    /// from this run's own random stream, which the new run continues.
    pub fn restarted(mut self, population: usize) -> Result<Cmaes, CmaesError> {
        let sigma0 = self.cfg.sigma0;
        let (low, width) = match self.cfg.bounds {
            Some((low, high)) => (vec![low; self.strategy.n], high - low),
            None => (
                self.cfg.mean0.iter().map(|m| m - 2.0 * sigma0).collect(),
                4.0 * sigma0,
            ),
        };
        let mean: Vec<f64> = low
            .iter()
            .map(|lo| {
                let u: f64 = self.rng.random();
                lo + u * width
            })
            .collect();
        Cmaes::start(mean, self.cfg, population, self.rng)
    }

    /// One generation: λ candidates from `N(m, σ² C)`, inside the box.
    pub fn ask(&mut self) -> Vec<Vec<f64>> {
        (0..self.strategy.lambda)
            .map(|_| self.sample_candidate())
            .collect()
    }

    fn sample_candidate(&mut self) -> Vec<f64> {
        let n = self.strategy.n;
        let mut z = vec![0.0; n];
        let mut y = vec![0.0; n];
        let mut x = vec![0.0; n];
        for _ in 0..=MAX_RESAMPLES {
            for zi in z.iter_mut() {
                *zi = self.rng.sample(StandardNormal); // (eq. 38)
            }
            self.eigen.scale(&z, &mut y); // (eq. 39)
            for i in 0..n {
                x[i] = self.mean[i] + self.sigma * y[i]; // (eq. 40)
            }
            if self.is_feasible(&x) {
                return x;
            }
        }
        // spec: after 100 resamples, clip; a coordinate that overflowed
        // falls back to the mean's.
        for (xi, mi) in x.iter_mut().zip(&self.mean) {
            if !xi.is_finite() {
                *xi = *mi;
            }
            if let Some((low, high)) = self.cfg.bounds {
                *xi = xi.clamp(low, high);
            }
        }
        x
    }

    fn is_feasible(&self, x: &[f64]) -> bool {
        match self.cfg.bounds {
            Some((low, high)) => x.iter().all(|v| (low..=high).contains(v)),
            None => x.iter().all(|v| v.is_finite()),
        }
    }

    /// Updates the distribution from one evaluated generation (all λ
    /// candidates, in any order). Lower values are better; NaN ranks last.
    /// After a numerical breakdown the distribution stays frozen: the
    /// generation is counted and its best kept, nothing else changes.
    pub fn tell(&mut self, evaluated: &[(Vec<f64>, f64)]) -> Result<(), CmaesError> {
        self.check_told(evaluated)?;
        let mut order: Vec<usize> = (0..evaluated.len()).collect();
        order.sort_by(|&a, &b| rank_value(evaluated[a].1).total_cmp(&rank_value(evaluated[b].1)));
        self.generation += 1;
        self.record_best(&evaluated[order[0]]);
        if !self.breakdown {
            self.update(evaluated, &order);
        }
        Ok(())
    }

    /// The tutorial's update of `m`, `σ`, `p_σ`, `p_c` and `C` from the
    /// ranked generation `evaluated[order[0]]` (best) … `evaluated[order[λ−1]]`.
    fn update(&mut self, evaluated: &[(Vec<f64>, f64)], order: &[usize]) {
        let s = &self.strategy;
        let n = s.n;

        // y_{i:λ} = (x_{i:λ} − m) / σ, best first.
        let ranked: Vec<Vec<f64>> = order
            .iter()
            .map(|&k| {
                evaluated[k]
                    .0
                    .iter()
                    .zip(&self.mean)
                    .map(|(x, m)| (x - m) / self.sigma)
                    .collect()
            })
            .collect();

        // (eq. 41) ⟨y⟩_w = Σ w_i y_{i:λ}
        let mut y_w = vec![0.0; n];
        for (w, y) in s.weights[..s.mu].iter().zip(&ranked) {
            for i in 0..n {
                y_w[i] += w * y[i];
            }
        }
        // (eq. 42) m ← m + c_m σ ⟨y⟩_w
        let mean: Vec<f64> = (0..n)
            .map(|i| self.mean[i] + s.c_m * self.sigma * y_w[i])
            .collect();

        // (eq. 43) p_σ ← (1 − c_σ) p_σ + √(c_σ (2 − c_σ) μ_eff) C^{-1/2} ⟨y⟩_w
        let whitened = self.eigen.whiten(&y_w);
        let p_sigma_gain = (s.c_sigma * (2.0 - s.c_sigma) * s.mu_eff).sqrt();
        let p_sigma: Vec<f64> = (0..n)
            .map(|i| (1.0 - s.c_sigma) * self.p_sigma[i] + p_sigma_gain * whitened[i])
            .collect();
        let p_sigma_norm = norm(&p_sigma);

        // (eq. 44) σ ← σ exp((c_σ / d_σ) (‖p_σ‖ / E‖N(0, I)‖ − 1))
        let sigma =
            self.sigma * libm::exp((s.c_sigma / s.d_sigma) * (p_sigma_norm / s.chi_n - 1.0));

        // h_σ (with eq. 45): stall p_c while ‖p_σ‖ is large, so that C does
        // not grow too fast after a quick change of σ.
        let p_sigma_decay = self.p_sigma_decay * (1.0 - s.c_sigma) * (1.0 - s.c_sigma);
        let h_sigma =
            p_sigma_norm / (1.0 - p_sigma_decay).sqrt() < (1.4 + 2.0 / (n as f64 + 1.0)) * s.chi_n;
        let h = if h_sigma { 1.0 } else { 0.0 };

        // (eq. 45) p_c ← (1 − c_c) p_c + h_σ √(c_c (2 − c_c) μ_eff) ⟨y⟩_w
        let p_c_gain = h * (s.c_c * (2.0 - s.c_c) * s.mu_eff).sqrt();
        let p_c: Vec<f64> = (0..n)
            .map(|i| (1.0 - s.c_c) * self.p_c[i] + p_c_gain * y_w[i])
            .collect();

        // (eq. 46) w°_i = w_i for w_i ≥ 0, else w_i n / ‖C^{-1/2} y_{i:λ}‖²:
        // a bad step shrinks C along it by at most what a step of typical
        // length would. (A zero step adds nothing whatever its weight.)
        let weights_circ: Vec<f64> = s
            .weights
            .iter()
            .zip(&ranked)
            .map(|(&w, y)| {
                if w >= 0.0 {
                    return w;
                }
                let length_sq = norm(&self.eigen.whiten(y)).powi(2);
                if length_sq > 0.0 {
                    w * n as f64 / length_sq
                } else {
                    0.0
                }
            })
            .collect();
        // δ(h_σ) = (1 − h_σ) c_c (2 − c_c) (with eq. 47)
        let delta_h = (1.0 - h) * s.c_c * (2.0 - s.c_c);
        let weight_sum: f64 = s.weights.iter().sum();
        // (eq. 47) C ← (1 + c_1 δ(h_σ) − c_1 − c_μ Σw_j) C + c_1 p_c p_cᵀ + c_μ Σ w°_i y_{i:λ} y_{i:λ}ᵀ
        let keep = 1.0 + s.c_1 * delta_h - s.c_1 - s.c_mu * weight_sum;
        let mut c = DMatrix::zeros(n, n);
        for j in 0..n {
            for i in j..n {
                let mut rank_mu = 0.0;
                for (w, y) in weights_circ.iter().zip(&ranked) {
                    rank_mu += w * y[i] * y[j];
                }
                let value = keep * self.c[(i, j)] + s.c_1 * p_c[i] * p_c[j] + s.c_mu * rank_mu;
                c[(i, j)] = value;
                c[(j, i)] = value;
            }
        }

        let evaluations_told = self.evaluations_told + s.lambda;
        let eigen_due =
            (evaluations_told - self.eigen_at_evaluations) as f64 > s.eigen_interval_evaluations;
        self.evaluations_told = evaluations_told;

        let finite = sigma.is_finite()
            && sigma > 0.0
            && [&mean, &p_sigma, &p_c]
                .iter()
                .all(|v| v.iter().all(|x| x.is_finite()))
            && c.iter().all(|x| x.is_finite());
        let eigen = match (finite, eigen_due) {
            (false, _) => None,
            (true, false) => Some(None),
            (true, true) => decompose(&mut c).map(Some),
        };
        let Some(eigen) = eigen else {
            // The distribution stays as it was; sampling goes on from it.
            self.breakdown = true;
            return;
        };
        if let Some(eigen) = eigen {
            self.eigen = eigen;
            self.eigen_at_evaluations = evaluations_told;
        }
        self.mean = mean;
        self.sigma = sigma;
        self.p_sigma = p_sigma;
        self.p_sigma_decay = p_sigma_decay;
        self.p_c = p_c;
        self.c = c;
    }

    fn check_told(&self, evaluated: &[(Vec<f64>, f64)]) -> Result<(), CmaesError> {
        let n = self.strategy.n;
        if evaluated.len() != self.strategy.lambda {
            return Err(CmaesError::TellCount {
                expected: self.strategy.lambda,
                got: evaluated.len(),
            });
        }
        for (index, (x, _)) in evaluated.iter().enumerate() {
            if x.len() != n {
                return Err(CmaesError::TellDimension {
                    index,
                    expected: n,
                    got: x.len(),
                });
            }
            if let Some((coordinate, value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(CmaesError::TellNonFinite {
                    index,
                    coordinate,
                    value: *value,
                });
            }
        }
        Ok(())
    }

    pub fn mean(&self) -> &[f64] {
        &self.mean
    }
    pub fn sigma(&self) -> f64 {
        self.sigma
    }
    /// Generations told so far.
    pub fn generation(&self) -> usize {
        self.generation
    }
    /// λ, the candidates per generation.
    pub fn population(&self) -> usize {
        self.strategy.lambda
    }
    pub fn dimension(&self) -> usize {
        self.strategy.n
    }
    /// Condition number of `C` at its last eigendecomposition.
    pub fn condition(&self) -> f64 {
        self.eigen.condition()
    }
    /// The best candidate told so far and its value.
    pub fn best(&self) -> Option<(&[f64], f64)> {
        self.best.as_ref().map(|(x, v)| (x.as_slice(), *v))
    }
}

/// The value a candidate is ranked by: NaN is worse than anything.
fn rank_value(value: f64) -> f64 {
    if value.is_nan() { f64::INFINITY } else { value }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

#[cfg(test)]
mod tests;
