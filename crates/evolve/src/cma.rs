//! Covariance matrix adaptation evolution strategy (Hansen 2016, "The CMA
//! Evolution Strategy: A Tutorial"): [`CmaEs`].

use rand::Rng;

use crate::linalg::symmetric_eigen;
use crate::parallelism::evaluate;
use crate::problem::validate_problem;
use crate::progress::Progress;
use crate::sampling::{clip, unit};
use crate::{EvolveError, Observer, Parallelism, Problem, SearchResult, Strategy, Termination};

/// (μ/μ_w, λ)-CMA-ES with cumulative step-size adaptation and the
/// tutorial's default learning rates.
///
/// The search runs in normalised coordinates, each free parameter's box
/// mapped to `[0, 1]` (parameters with `lower == upper` are held fixed and
/// take no part). A sample is mapped into the box by periodic reflection
/// before evaluation, so every evaluated candidate is feasible while the
/// distribution itself is unconstrained. The initial mean is a uniformly
/// random point of the box and the initial step size is
/// [`initial_sigma`](Self::initial_sigma) (a fraction of each box width).
///
/// Best on smooth, non-separable, moderately multimodal costs with few
/// parameters; without restarts its small default population makes it
/// weaker than [`DifferentialEvolution`](crate::DifferentialEvolution) on
/// strongly multimodal costs.
///
/// ```
/// use rand::SeedableRng;
/// use wobble_evolve::standard_functions::Rosenbrock;
/// use wobble_evolve::{CmaEs, NoObserver, Strategy, Termination};
///
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
/// let stop = Termination::new(2000).with_cost_threshold(1e-12);
/// let r = CmaEs::default()
///     .minimize(&Rosenbrock::new(4), &mut rng, &stop, &mut NoObserver)
///     .expect("valid problem");
/// assert!(r.best_cost <= 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct CmaEs {
    /// Offspring per generation λ; `None` means `4 + ⌊3 ln n⌋` for `n` free
    /// parameters. At least 4.
    pub population_size: Option<usize>,
    /// Initial step size as a fraction of the box widths, in `(0, 1]`.
    pub initial_sigma: f64,
    /// How offspring costs are evaluated.
    pub parallelism: Parallelism,
}

impl Default for CmaEs {
    fn default() -> Self {
        Self {
            population_size: None,
            initial_sigma: 0.3,
            parallelism: Parallelism::default(),
        }
    }
}

/// Largest step size kept (in box widths): beyond it sampling is uniform
/// over the box anyway.
const MAX_SIGMA: f64 = 1e2;

impl CmaEs {
    /// Smallest population accepted.
    pub const MIN_POPULATION: usize = 4;

    /// Sets [`population_size`](Self::population_size) (`Some(n)`).
    pub fn with_population_size(mut self, population_size: usize) -> Self {
        self.population_size = Some(population_size);
        self
    }

    /// Sets [`initial_sigma`](Self::initial_sigma).
    pub fn with_initial_sigma(mut self, initial_sigma: f64) -> Self {
        self.initial_sigma = initial_sigma;
        self
    }

    /// Sets [`parallelism`](Self::parallelism).
    pub fn with_parallelism(mut self, parallelism: Parallelism) -> Self {
        self.parallelism = parallelism;
        self
    }

    /// The population size used for `free` free parameters.
    pub fn population_for(&self, free: usize) -> usize {
        self.population_size
            .unwrap_or_else(|| 4 + (3.0 * (free.max(1) as f64).ln()).floor() as usize)
    }

    /// Checks the configuration for `free` free parameters.
    pub fn validate(&self, free: usize) -> Result<(), EvolveError> {
        let n = self.population_for(free);
        if n < Self::MIN_POPULATION {
            return Err(EvolveError::PopulationTooSmall {
                got: n,
                min: Self::MIN_POPULATION,
            });
        }
        if !(self.initial_sigma > 0.0 && self.initial_sigma <= 1.0) {
            return Err(EvolveError::InvalidParameter {
                name: "initial_sigma",
                value: self.initial_sigma,
                expected: "in (0, 1]",
            });
        }
        Ok(())
    }
}

/// Strategy constants for `n` free parameters and `lambda` offspring.
struct Constants {
    mu: usize,
    weights: Vec<f64>,
    mu_eff: f64,
    c_sigma: f64,
    d_sigma: f64,
    c_c: f64,
    c_1: f64,
    c_mu: f64,
    chi_n: f64,
}

impl Constants {
    fn new(n: usize, lambda: usize) -> Self {
        let nf = n.max(1) as f64;
        let mu = (lambda / 2).max(1);
        let raw: Vec<f64> = (1..=mu)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln())
            .collect();
        let sum: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / sum).collect();
        let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let c_1 = 2.0 / ((nf + 1.3).powi(2) + mu_eff);
        let c_mu = (1.0 - c_1)
            .min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff))
            .max(0.0);
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        Self {
            mu,
            weights,
            mu_eff,
            c_sigma,
            d_sigma,
            c_c,
            c_1,
            c_mu,
            chi_n,
        }
    }
}

/// A standard normal deviate (Box–Muller; `1 − u` keeps the log finite).
fn normal<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    let u1 = 1.0 - unit(rng);
    let u2 = unit(rng);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Periodic reflection of `t` into `[0, 1]`.
fn reflect(t: f64) -> f64 {
    if !t.is_finite() {
        return 0.5;
    }
    let r = t.rem_euclid(2.0);
    clip(if r > 1.0 { 2.0 - r } else { r }, 0.0, 1.0)
}

/// Distribution state in normalised coordinates.
struct Distribution {
    n: usize,
    mean: Vec<f64>,
    sigma: f64,
    /// Covariance, row-major `n × n`.
    cov: Vec<f64>,
    p_sigma: Vec<f64>,
    p_c: Vec<f64>,
    /// Eigenvectors of `cov` (columns) and square roots of its eigenvalues.
    basis: Vec<f64>,
    scales: Vec<f64>,
}

impl Distribution {
    fn new(mean: Vec<f64>, sigma: f64) -> Self {
        let n = mean.len();
        let identity: Vec<f64> = (0..n * n)
            .map(|idx| if idx / n == idx % n { 1.0 } else { 0.0 })
            .collect();
        Self {
            n,
            mean,
            sigma,
            cov: identity.clone(),
            p_sigma: vec![0.0; n],
            p_c: vec![0.0; n],
            basis: identity,
            scales: vec![1.0; n],
        }
    }

    /// Recomputes `basis` and `scales` from `cov`.
    fn decompose(&mut self) {
        let (values, vectors) = symmetric_eigen(&self.cov, self.n);
        let max = values.iter().fold(0.0f64, |m, &v| m.max(v));
        let floor = (max * 1e-14).max(f64::MIN_POSITIVE);
        self.scales = values.iter().map(|&v| v.max(floor).sqrt()).collect();
        self.basis = vectors;
    }

    /// `B (s ∘ z)` for a vector `z` of `n` values.
    fn transform(&self, z: &[f64], s: &[f64]) -> Vec<f64> {
        let n = self.n;
        (0..n)
            .map(|i| (0..n).map(|k| self.basis[i * n + k] * s[k] * z[k]).sum())
            .collect()
    }

    /// `C^{-1/2} y = B D⁻¹ Bᵀ y`.
    fn inv_sqrt_times(&self, y: &[f64]) -> Vec<f64> {
        let n = self.n;
        let bt_y: Vec<f64> = (0..n)
            .map(|k| (0..n).map(|i| self.basis[i * n + k] * y[i]).sum())
            .collect();
        let inv: Vec<f64> = self.scales.iter().map(|s| 1.0 / s).collect();
        self.transform(&bt_y, &inv)
    }

    fn is_finite(&self) -> bool {
        self.sigma.is_finite() && self.mean.iter().all(|v| v.is_finite()) && self.cov.iter().all(|v| v.is_finite())
    }
}

impl Strategy for CmaEs {
    fn minimize<P, R, O>(
        &self,
        problem: &P,
        rng: &mut R,
        termination: &Termination,
        observer: &mut O,
    ) -> Result<SearchResult, EvolveError>
    where
        P: Problem + ?Sized,
        R: Rng + ?Sized,
        O: Observer + ?Sized,
    {
        validate_problem(problem)?;
        let bounds = problem.bounds();
        let free: Vec<usize> = (0..bounds.len()).filter(|&j| bounds[j].1 > bounds[j].0).collect();
        let n = free.len();
        self.validate(n)?;
        termination.validate()?;
        let lambda = self.population_for(n);
        let k = Constants::new(n, lambda);

        let to_phenotype = |g: &[f64]| -> Vec<f64> {
            let mut x: Vec<f64> = bounds.iter().map(|&(lo, _)| lo).collect();
            for (&j, &t) in free.iter().zip(g) {
                let (lo, hi) = bounds[j];
                x[j] = clip(lo + reflect(t) * (hi - lo), lo, hi);
            }
            x
        };

        let mean: Vec<f64> = (0..n).map(|_| unit(rng)).collect();
        let mut dist = Distribution::new(mean, self.initial_sigma);
        let mut progress = Progress::new(termination);
        loop {
            dist.decompose();
            let mut steps: Vec<Vec<f64>> = Vec::with_capacity(lambda);
            let mut phenotypes: Vec<Vec<f64>> = Vec::with_capacity(lambda);
            for _ in 0..lambda {
                let z: Vec<f64> = (0..n).map(|_| normal(rng)).collect();
                let y = dist.transform(&z, &dist.scales);
                let g: Vec<f64> = dist.mean.iter().zip(&y).map(|(m, y)| m + dist.sigma * y).collect();
                phenotypes.push(to_phenotype(&g));
                steps.push(y);
            }
            let costs = evaluate(problem, &phenotypes, self.parallelism);
            progress.consider(&phenotypes, &costs);

            let mut order: Vec<usize> = (0..lambda).collect();
            order.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]).then(a.cmp(&b)));
            update(&mut dist, &k, &steps, &order, progress.generation());
            if !dist.is_finite() {
                // Numerical breakdown: restart the distribution around the
                // box centre (deterministic, no RNG use).
                dist = Distribution::new(vec![0.5; n], self.initial_sigma);
            }

            if let Some(reason) = progress.end_generation(&costs, lambda, observer) {
                return Ok(progress.finish(reason));
            }
            progress.next_generation();
        }
    }
}

/// One CMA update from the sampled steps `y` ranked by `order`.
fn update(dist: &mut Distribution, k: &Constants, steps: &[Vec<f64>], order: &[usize], g: usize) {
    let n = dist.n;
    if n == 0 {
        return;
    }
    let selected: Vec<&Vec<f64>> = order.iter().take(k.mu).map(|&i| &steps[i]).collect();
    let y_w: Vec<f64> = (0..n)
        .map(|j| selected.iter().zip(&k.weights).map(|(y, w)| w * y[j]).sum())
        .collect();
    for (m, y) in dist.mean.iter_mut().zip(&y_w) {
        *m += dist.sigma * y;
    }

    let c_inv_y = dist.inv_sqrt_times(&y_w);
    let a_sigma = (k.c_sigma * (2.0 - k.c_sigma) * k.mu_eff).sqrt();
    for (p, v) in dist.p_sigma.iter_mut().zip(&c_inv_y) {
        *p = (1.0 - k.c_sigma) * *p + a_sigma * v;
    }
    let ps_norm = dist.p_sigma.iter().map(|v| v * v).sum::<f64>().sqrt();
    let correction = (1.0 - (1.0 - k.c_sigma).powf(2.0 * (g as f64 + 1.0))).sqrt();
    let h_sigma = ps_norm / correction.max(f64::MIN_POSITIVE) < (1.4 + 2.0 / (n as f64 + 1.0)) * k.chi_n;
    let h = if h_sigma { 1.0 } else { 0.0 };
    let a_c = (k.c_c * (2.0 - k.c_c) * k.mu_eff).sqrt();
    for (p, y) in dist.p_c.iter_mut().zip(&y_w) {
        *p = (1.0 - k.c_c) * *p + h * a_c * y;
    }

    let delta = (1.0 - h) * k.c_c * (2.0 - k.c_c);
    let keep = 1.0 - k.c_1 - k.c_mu;
    for i in 0..n {
        for j in i..n {
            let rank_mu: f64 = selected.iter().zip(&k.weights).map(|(y, w)| w * y[i] * y[j]).sum();
            let old = dist.cov[i * n + j];
            let new = keep * old + k.c_1 * (dist.p_c[i] * dist.p_c[j] + delta * old) + k.c_mu * rank_mu;
            dist.cov[i * n + j] = new;
            dist.cov[j * n + i] = new;
        }
    }

    let factor = ((k.c_sigma / k.d_sigma) * (ps_norm / k.chi_n - 1.0)).exp();
    dist.sigma = (dist.sigma * factor).min(MAX_SIGMA);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::standard_functions::{Rosenbrock, Sphere};
    use crate::{FnProblem, NoObserver, StopReason};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn serial() -> CmaEs {
        CmaEs::default().with_parallelism(Parallelism::Serial)
    }

    #[test]
    fn reflection_folds_into_unit_interval() {
        assert_eq!(reflect(0.25), 0.25);
        assert_eq!(reflect(1.25), 0.75);
        assert_eq!(reflect(-0.25), 0.25);
        assert_eq!(reflect(2.5), 0.5);
        assert_eq!(reflect(f64::NAN), 0.5);
    }

    #[test]
    fn normal_deviates_have_unit_moments() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let z: Vec<f64> = (0..20_000).map(|_| normal(&mut rng)).collect();
        let mean = z.iter().sum::<f64>() / z.len() as f64;
        let var = z.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / z.len() as f64;
        assert!(mean.abs() < 0.03 && (var - 1.0).abs() < 0.05, "{mean} {var}");
    }

    #[test]
    fn default_constants() {
        assert_eq!(CmaEs::default().population_for(1), 4);
        assert_eq!(CmaEs::default().population_for(10), 10);
        let k = Constants::new(10, 10);
        assert_eq!(k.mu, 5);
        assert!((k.weights.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(k.c_1 + k.c_mu <= 1.0);
    }

    #[test]
    fn rejects_bad_config() {
        assert!(serial().with_population_size(3).validate(2).is_err());
        assert!(serial().with_initial_sigma(0.0).validate(2).is_err());
        assert!(serial().with_initial_sigma(f64::NAN).validate(2).is_err());
    }

    #[test]
    fn solves_smooth_problems() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let t = Termination::new(3000).with_cost_threshold(1e-12);
        let r = serial()
            .minimize(&Sphere::new(6), &mut rng, &t, &mut NoObserver)
            .expect("valid");
        assert_eq!(r.stopped_because, StopReason::CostThreshold);
        let r = serial()
            .minimize(&Rosenbrock::new(3), &mut rng, &t, &mut NoObserver)
            .expect("valid");
        assert_eq!(r.stopped_because, StopReason::CostThreshold);
    }

    #[test]
    fn fixed_parameters_and_boundary_optimum() {
        let p = FnProblem::new(vec![(-1.0, 2.0), (0.5, 0.5), (0.0, 1.0)], |x: &[f64]| {
            (x[0] - 3.0).powi(2) + x[1] + (x[2] - 0.25).powi(2)
        });
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let r = serial()
            .minimize(&p, &mut rng, &Termination::new(300), &mut NoObserver)
            .expect("valid");
        assert_eq!(r.best_x[1], 0.5);
        assert!((r.best_x[0] - 2.0).abs() < 1e-6, "{:?}", r.best_x);
        assert!((r.best_x[2] - 0.25).abs() < 1e-6, "{:?}", r.best_x);
    }

    #[test]
    fn all_fixed_and_all_nan() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let fixed = FnProblem::new(vec![(1.0, 1.0); 2], |x: &[f64]| x[0] + x[1]);
        let r = serial()
            .minimize(&fixed, &mut rng, &Termination::new(3), &mut NoObserver)
            .expect("valid");
        assert_eq!((r.best_x, r.best_cost), (vec![1.0, 1.0], 2.0));
        let nan = FnProblem::new(vec![(0.0, 1.0); 3], |_: &[f64]| f64::NAN);
        let r = serial()
            .minimize(&nan, &mut rng, &Termination::new(50), &mut NoObserver)
            .expect("valid");
        assert_eq!(r.best_cost, f64::INFINITY);
        assert!(r.best_x.iter().all(|v| (0.0..=1.0).contains(v)));
    }
}
