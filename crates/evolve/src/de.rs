//! Differential evolution (Storn & Price 1997) with dither and
//! midpoint-to-bound repair: [`DifferentialEvolution`].

use rand::Rng;

use crate::parallelism::evaluate;
use crate::problem::validate_problem;
use crate::progress::Progress;
use crate::sampling::{clip, distinct_indices, index, random_point, unit};
use crate::{EvolveError, Observer, Parallelism, Problem, SearchResult, Strategy, Termination};

/// How the mutant (donor) vector is built. All variants use binomial
/// crossover ("bin").
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum DeVariant {
    /// `v = x_r1 + F (x_r2 − x_r3)`: the most robust on multimodal costs.
    #[default]
    Rand1Bin,
    /// `v = x_best + F (x_r1 − x_r2)`: fastest, greediest.
    Best1Bin,
    /// `v = x_i + F (x_best − x_i) + F (x_r1 − x_r2)`: in between.
    CurrentToBest1Bin,
}

/// Synchronous (generation-based) differential evolution.
///
/// Each generation builds one trial vector per member `x_i`: a mutant from
/// the chosen [`DeVariant`] with a mutation factor `F` drawn uniformly from
/// [`mutation_factor`](Self::mutation_factor) for every trial ("dither"),
/// then binomial crossover with rate [`crossover_rate`](Self::crossover_rate)
/// (at least one component from the mutant). A mutant component that leaves
/// `[lower, upper]` is replaced by the midpoint between the bound it crossed
/// and the parent's component, which keeps trials feasible without piling
/// them on the bounds. All trials are evaluated together (possibly in
/// parallel), and a trial replaces its parent if its cost is `<=` the
/// parent's.
///
/// ```
/// use rand::SeedableRng;
/// use wobble_evolve::standard_functions::Rosenbrock;
/// use wobble_evolve::{DifferentialEvolution, NoObserver, Strategy, Termination};
///
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
/// let stop = Termination::new(3000).with_cost_threshold(1e-10);
/// let r = DifferentialEvolution::default()
///     .minimize(&Rosenbrock::new(2), &mut rng, &stop, &mut NoObserver)
///     .expect("valid problem");
/// assert!((r.best_x[0] - 1.0).abs() < 1e-4 && (r.best_x[1] - 1.0).abs() < 1e-4);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DifferentialEvolution {
    /// Population size; `None` means `max(10 × dimension, 20)`. At least 4.
    pub population_size: Option<usize>,
    /// Mutant construction.
    pub variant: DeVariant,
    /// `(min, max)` of the dithered mutation factor `F`; `0 < min <= max <=
    /// 2`. Equal values give a constant `F`.
    pub mutation_factor: (f64, f64),
    /// Binomial crossover rate `CR` in `[0, 1]`.
    pub crossover_rate: f64,
    /// How trial costs are evaluated.
    pub parallelism: Parallelism,
}

impl Default for DifferentialEvolution {
    fn default() -> Self {
        Self {
            population_size: None,
            variant: DeVariant::default(),
            mutation_factor: (0.5, 0.9),
            crossover_rate: 0.9,
            parallelism: Parallelism::default(),
        }
    }
}

impl DifferentialEvolution {
    /// Smallest population accepted (the target plus three distinct others).
    pub const MIN_POPULATION: usize = 4;

    /// Sets [`population_size`](Self::population_size) (`Some(n)`).
    pub fn with_population_size(mut self, population_size: usize) -> Self {
        self.population_size = Some(population_size);
        self
    }

    /// Sets [`variant`](Self::variant).
    pub fn with_variant(mut self, variant: DeVariant) -> Self {
        self.variant = variant;
        self
    }

    /// Sets [`mutation_factor`](Self::mutation_factor) to `(min, max)`.
    pub fn with_mutation_factor(mut self, min: f64, max: f64) -> Self {
        self.mutation_factor = (min, max);
        self
    }

    /// Sets [`crossover_rate`](Self::crossover_rate).
    pub fn with_crossover_rate(mut self, crossover_rate: f64) -> Self {
        self.crossover_rate = crossover_rate;
        self
    }

    /// Sets [`parallelism`](Self::parallelism).
    pub fn with_parallelism(mut self, parallelism: Parallelism) -> Self {
        self.parallelism = parallelism;
        self
    }

    /// The population size used for a problem of `dimension` parameters.
    pub fn population_for(&self, dimension: usize) -> usize {
        self.population_size
            .unwrap_or_else(|| dimension.saturating_mul(10).max(20))
    }

    /// Checks the configuration for a problem of `dimension` parameters.
    pub fn validate(&self, dimension: usize) -> Result<(), EvolveError> {
        let n = self.population_for(dimension);
        if n < Self::MIN_POPULATION {
            return Err(EvolveError::PopulationTooSmall {
                got: n,
                min: Self::MIN_POPULATION,
            });
        }
        let (f_min, f_max) = self.mutation_factor;
        if !(f_min > 0.0 && f_min <= 2.0) {
            return Err(EvolveError::InvalidParameter {
                name: "mutation_factor.0",
                value: f_min,
                expected: "in (0, 2]",
            });
        }
        if !(f_max >= f_min && f_max <= 2.0) {
            return Err(EvolveError::InvalidParameter {
                name: "mutation_factor.1",
                value: f_max,
                expected: "in [mutation_factor.0, 2]",
            });
        }
        if !(0.0..=1.0).contains(&self.crossover_rate) {
            return Err(EvolveError::InvalidParameter {
                name: "crossover_rate",
                value: self.crossover_rate,
                expected: "in [0, 1]",
            });
        }
        Ok(())
    }

    /// One trial vector for member `i`.
    fn trial<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        population: &[Vec<f64>],
        best: usize,
        i: usize,
        bounds: &[(f64, f64)],
    ) -> Vec<f64> {
        let (f_min, f_max) = self.mutation_factor;
        let f = f_min + unit(rng) * (f_max - f_min);
        let [r1, r2, r3] = distinct_indices::<3, _>(rng, population.len(), i);
        let x = &population[i];
        let (a, b, c) = (&population[r1], &population[r2], &population[r3]);
        let xb = &population[best];
        let j_rand = index(rng, bounds.len());
        (0..bounds.len())
            .map(|j| {
                let take_mutant = unit(rng) < self.crossover_rate || j == j_rand;
                if !take_mutant {
                    return x[j];
                }
                let v = match self.variant {
                    DeVariant::Rand1Bin => a[j] + f * (b[j] - c[j]),
                    DeVariant::Best1Bin => xb[j] + f * (a[j] - b[j]),
                    DeVariant::CurrentToBest1Bin => x[j] + f * (xb[j] - x[j]) + f * (a[j] - b[j]),
                };
                let (lo, hi) = bounds[j];
                let repaired = if v < lo {
                    0.5 * (lo + x[j])
                } else if v > hi {
                    0.5 * (hi + x[j])
                } else {
                    v
                };
                clip(repaired, lo, hi)
            })
            .collect()
    }
}

/// Index of the lowest cost (first one on ties).
fn argmin(costs: &[f64]) -> usize {
    let mut best = 0;
    for (i, &c) in costs.iter().enumerate() {
        if c < costs[best] {
            best = i;
        }
    }
    best
}

impl Strategy for DifferentialEvolution {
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
        self.validate(bounds.len())?;
        termination.validate()?;
        let n = self.population_for(bounds.len());

        let mut progress = Progress::new(termination);
        let mut population: Vec<Vec<f64>> = (0..n).map(|_| random_point(rng, bounds)).collect();
        let mut costs = evaluate(problem, &population, self.parallelism);
        progress.consider(&population, &costs);
        if let Some(reason) = progress.end_generation(&costs, n, observer) {
            return Ok(progress.finish(reason));
        }

        loop {
            progress.next_generation();
            let best = argmin(&costs);
            let trials: Vec<Vec<f64>> = (0..n).map(|i| self.trial(rng, &population, best, i, bounds)).collect();
            let trial_costs = evaluate(problem, &trials, self.parallelism);
            progress.consider(&trials, &trial_costs);
            for (i, (trial, tc)) in trials.into_iter().zip(trial_costs).enumerate() {
                if tc <= costs[i] {
                    population[i] = trial;
                    costs[i] = tc;
                }
            }
            if let Some(reason) = progress.end_generation(&costs, n, observer) {
                return Ok(progress.finish(reason));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::standard_functions::Sphere;
    use crate::{FnProblem, NoObserver, StopReason};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn serial() -> DifferentialEvolution {
        DifferentialEvolution::default().with_parallelism(Parallelism::Serial)
    }

    #[test]
    fn default_population_rule() {
        let de = DifferentialEvolution::default();
        assert_eq!(de.population_for(1), 20);
        assert_eq!(de.population_for(5), 50);
        assert_eq!(de.with_population_size(7).population_for(5), 7);
    }

    #[test]
    fn rejects_bad_config() {
        let p = Sphere::new(2);
        let t = Termination::new(3);
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let mut run = |de: DifferentialEvolution| de.minimize(&p, &mut rng, &t, &mut NoObserver);
        assert_eq!(
            run(serial().with_population_size(3)),
            Err(EvolveError::PopulationTooSmall { got: 3, min: 4 })
        );
        assert!(run(serial().with_mutation_factor(0.0, 0.5)).is_err());
        assert!(run(serial().with_mutation_factor(0.8, 0.5)).is_err());
        assert!(run(serial().with_mutation_factor(0.5, f64::NAN)).is_err());
        assert!(run(serial().with_crossover_rate(1.5)).is_err());
        assert!(run(serial().with_crossover_rate(f64::NAN)).is_err());
    }

    #[test]
    fn every_variant_solves_sphere() {
        for variant in [DeVariant::Rand1Bin, DeVariant::Best1Bin, DeVariant::CurrentToBest1Bin] {
            let mut rng = ChaCha8Rng::seed_from_u64(3);
            let t = Termination::new(1000).with_cost_threshold(1e-10);
            let r = serial()
                .with_variant(variant)
                .minimize(&Sphere::new(3), &mut rng, &t, &mut NoObserver)
                .expect("valid");
            assert_eq!(r.stopped_because, StopReason::CostThreshold, "{variant:?}");
            assert!(r.best_cost <= 1e-10);
            assert_eq!(r.evaluations, 30 * (r.generations + 1));
        }
    }

    #[test]
    fn fixed_parameter_and_boundary_optimum() {
        // Optimum at the upper bound of x0, x1 fixed by lower == upper.
        let p = FnProblem::new(vec![(-1.0, 2.0), (0.5, 0.5)], |x: &[f64]| (x[0] - 3.0).powi(2) + x[1]);
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let r = serial()
            .minimize(&p, &mut rng, &Termination::new(200), &mut NoObserver)
            .expect("valid");
        assert_eq!(r.best_x[1], 0.5);
        assert!((r.best_x[0] - 2.0).abs() < 1e-9, "{:?}", r.best_x);
    }

    #[test]
    fn non_finite_costs_are_worst_not_panics() {
        let p = FnProblem::new(vec![(-1.0, 1.0); 2], |x: &[f64]| {
            if x[0] < 0.0 {
                f64::NAN
            } else {
                x[0] * x[0] + x[1] * x[1]
            }
        });
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let r = serial()
            .minimize(&p, &mut rng, &Termination::new(300), &mut NoObserver)
            .expect("valid");
        assert!(r.best_cost.is_finite() && r.best_cost < 1e-8);
        let all_nan = FnProblem::new(vec![(0.0, 1.0)], |_: &[f64]| f64::NAN);
        let r = serial()
            .minimize(&all_nan, &mut rng, &Termination::new(5), &mut NoObserver)
            .expect("valid");
        assert_eq!(r.best_cost, f64::INFINITY);
        assert_eq!(r.best_x.len(), 1);
    }

    #[test]
    fn zero_generations_evaluates_initial_population_only() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let r = serial()
            .minimize(&Sphere::new(2), &mut rng, &Termination::new(0), &mut NoObserver)
            .expect("valid");
        assert_eq!((r.generations, r.evaluations), (0, 20));
        assert_eq!(r.stopped_because, StopReason::MaxGenerations);
    }

    #[test]
    fn flat_cost_stalls() {
        let flat = FnProblem::new(vec![(0.0, 1.0); 3], |_: &[f64]| 1.0);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let t = Termination::new(1000).with_stall(10, 1e-9);
        let r = serial().minimize(&flat, &mut rng, &t, &mut NoObserver).expect("valid");
        assert_eq!((r.stopped_because, r.generations), (StopReason::Stalled, 10));
    }

    #[test]
    fn evaluation_budget_is_respected() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let t = Termination::new(1000).with_max_evaluations(105);
        let r = serial()
            .minimize(&Sphere::new(2), &mut rng, &t, &mut NoObserver)
            .expect("valid");
        assert_eq!(r.stopped_because, StopReason::MaxEvaluations);
        assert_eq!(r.evaluations, 100);
    }
}
