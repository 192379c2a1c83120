//! The real-coded genetic algorithm of Yun et al. (2022):
//! [`GeneticAlgorithm`].

use rand::Rng;

use crate::parallelism::evaluate;
use crate::problem::validate_problem;
use crate::progress::Progress;
use crate::sampling::{clip, random_point, uniform, unit};
use crate::{EvolveError, Observer, Parallelism, Problem, SearchResult, Strategy, Termination};

/// How two parents are recombined.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Crossover {
    /// Whole arithmetic crossover: with one `λ ~ U(0, 1)` per pair, the
    /// children are `λ a + (1 − λ) b` and `(1 − λ) a + λ b`.
    Arithmetic,
    /// BLX-α: each child gene is uniform in `[min − α d, max + α d]` of the
    /// parents' genes (`d = |a − b|`), clipped to the bounds.
    Blend {
        /// The extension `α >= 0` (0.5 is the classic choice).
        alpha: f64,
    },
}

impl Default for Crossover {
    fn default() -> Self {
        Crossover::Blend { alpha: 0.5 }
    }
}

/// Generational real-coded GA with roulette-wheel selection and elitism,
/// as used by Yun et al. (2022) for multibeam wobble calibration.
///
/// * Initialisation: uniform within the bounds.
/// * Selection: roulette wheel on the fitness
///   `fᵢ = 1 / (1 + (cᵢ − c_min) / s)`, with `c_min` the population's best
///   cost and `s` the mean of `cᵢ − c_min`. This keeps the paper's idea
///   (fitness inversely related to cost) but is defined for zero and
///   negative costs and invariant to shifting or scaling the cost, so the
///   selection pressure does not vanish or explode as costs approach `0`.
///   The best member has fitness 1, an average one ½; members with a
///   non-finite cost get 0 (if all are equal or non-finite, selection is
///   uniform).
/// * Crossover: with probability
///   [`crossover_probability`](Self::crossover_probability) a selected pair
///   is recombined ([`Crossover`]), otherwise copied.
/// * Mutation: each gene of a child mutates with probability
///   [`mutation_probability`](Self::mutation_probability) by Michalewicz's
///   non-uniform mutation: towards a random bound by
///   `Δ = (distance to that bound) · (1 − r^((1 − t)^b))`, `r ~ U(0, 1)`,
///   `t` the fraction of the budget used (the larger of
///   generations / `max_generations` and evaluations / `max_evaluations`),
///   `b` = [`mutation_shape`](Self::mutation_shape). Steps stay within the
///   bounds and shrink to zero at the end of the budget.
/// * Elitism: the [`elite_count`](Self::elite_count) best members pass
///   unchanged (and are not re-evaluated); the rest of the next population
///   are children.
///
/// ```
/// use rand::SeedableRng;
/// use wobble_evolve::standard_functions::Sphere;
/// use wobble_evolve::{GeneticAlgorithm, NoObserver, Strategy, Termination};
///
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
/// let r = GeneticAlgorithm::default()
///     .minimize(&Sphere::new(3), &mut rng, &Termination::default(), &mut NoObserver)
///     .expect("valid problem");
/// assert!(r.best_cost < 1e-2);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct GeneticAlgorithm {
    /// Population size (at least 2).
    pub population_size: usize,
    /// Probability that a selected pair is recombined, in `[0, 1]`.
    pub crossover_probability: f64,
    /// Probability that a child's gene is mutated, in `[0, 1]`.
    pub mutation_probability: f64,
    /// Number of best members copied unchanged into the next generation
    /// (less than the population size).
    pub elite_count: usize,
    /// Recombination operator.
    pub crossover: Crossover,
    /// Exponent `b > 0` of the non-uniform mutation schedule (larger = faster
    /// shrinking steps).
    pub mutation_shape: f64,
    /// How children's costs are evaluated.
    pub parallelism: Parallelism,
}

impl Default for GeneticAlgorithm {
    /// The paper's settings: population 50, crossover 0.5, mutation 0.5,
    /// with two elites, BLX-0.5 and Michalewicz's `b = 5`. Use with
    /// `Termination::default()` (100 generations) for the paper's budget.
    fn default() -> Self {
        Self {
            population_size: 50,
            crossover_probability: 0.5,
            mutation_probability: 0.5,
            elite_count: 2,
            crossover: Crossover::default(),
            mutation_shape: 5.0,
            parallelism: Parallelism::default(),
        }
    }
}

impl GeneticAlgorithm {
    /// Smallest population accepted.
    pub const MIN_POPULATION: usize = 2;

    /// Sets [`population_size`](Self::population_size).
    pub fn with_population_size(mut self, population_size: usize) -> Self {
        self.population_size = population_size;
        self
    }

    /// Sets [`crossover_probability`](Self::crossover_probability).
    pub fn with_crossover_probability(mut self, p: f64) -> Self {
        self.crossover_probability = p;
        self
    }

    /// Sets [`mutation_probability`](Self::mutation_probability).
    pub fn with_mutation_probability(mut self, p: f64) -> Self {
        self.mutation_probability = p;
        self
    }

    /// Sets [`elite_count`](Self::elite_count).
    pub fn with_elite_count(mut self, elite_count: usize) -> Self {
        self.elite_count = elite_count;
        self
    }

    /// Sets [`crossover`](Self::crossover).
    pub fn with_crossover(mut self, crossover: Crossover) -> Self {
        self.crossover = crossover;
        self
    }

    /// Sets [`mutation_shape`](Self::mutation_shape).
    pub fn with_mutation_shape(mut self, b: f64) -> Self {
        self.mutation_shape = b;
        self
    }

    /// Sets [`parallelism`](Self::parallelism).
    pub fn with_parallelism(mut self, parallelism: Parallelism) -> Self {
        self.parallelism = parallelism;
        self
    }

    /// Checks the configuration.
    pub fn validate(&self) -> Result<(), EvolveError> {
        if self.population_size < Self::MIN_POPULATION {
            return Err(EvolveError::PopulationTooSmall {
                got: self.population_size,
                min: Self::MIN_POPULATION,
            });
        }
        if self.elite_count >= self.population_size {
            return Err(EvolveError::InvalidParameter {
                name: "elite_count",
                value: self.elite_count as f64,
                expected: "less than population_size",
            });
        }
        for (name, p) in [
            ("crossover_probability", self.crossover_probability),
            ("mutation_probability", self.mutation_probability),
        ] {
            if !(0.0..=1.0).contains(&p) {
                return Err(EvolveError::InvalidParameter {
                    name,
                    value: p,
                    expected: "in [0, 1]",
                });
            }
        }
        if let Crossover::Blend { alpha } = self.crossover
            && !(alpha.is_finite() && alpha >= 0.0)
        {
            return Err(EvolveError::InvalidParameter {
                name: "crossover.alpha",
                value: alpha,
                expected: "finite and >= 0",
            });
        }
        if !(self.mutation_shape.is_finite() && self.mutation_shape > 0.0) {
            return Err(EvolveError::InvalidParameter {
                name: "mutation_shape",
                value: self.mutation_shape,
                expected: "finite and > 0",
            });
        }
        Ok(())
    }

    /// Two children of parents `a` and `b`.
    fn recombine<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        a: &[f64],
        b: &[f64],
        bounds: &[(f64, f64)],
    ) -> (Vec<f64>, Vec<f64>) {
        match self.crossover {
            Crossover::Arithmetic => {
                let l = unit(rng);
                let mix = |w: f64| -> Vec<f64> {
                    a.iter()
                        .zip(b)
                        .zip(bounds)
                        .map(|((&x, &y), &(lo, hi))| clip(w * x + (1.0 - w) * y, lo, hi))
                        .collect()
                };
                (mix(l), mix(1.0 - l))
            }
            Crossover::Blend { alpha } => {
                let child = |rng: &mut R| -> Vec<f64> {
                    a.iter()
                        .zip(b)
                        .zip(bounds)
                        .map(|((&x, &y), &(lo, hi))| {
                            let d = (x - y).abs();
                            let low = clip(x.min(y) - alpha * d, lo, hi);
                            let high = clip(x.max(y) + alpha * d, lo, hi);
                            uniform(rng, low, high)
                        })
                        .collect()
                };
                let c1 = child(rng);
                let c2 = child(rng);
                (c1, c2)
            }
        }
    }

    /// Non-uniform mutation of `x` in place; `t` is the budget fraction used.
    fn mutate<R: Rng + ?Sized>(&self, rng: &mut R, x: &mut [f64], bounds: &[(f64, f64)], t: f64) {
        let exponent = (1.0 - t).max(0.0).powf(self.mutation_shape);
        for (v, &(lo, hi)) in x.iter_mut().zip(bounds) {
            if unit(rng) >= self.mutation_probability {
                continue;
            }
            let up = unit(rng) < 0.5;
            let shrink = 1.0 - unit(rng).powf(exponent);
            let moved = if up {
                *v + (hi - *v) * shrink
            } else {
                *v - (*v - lo) * shrink
            };
            *v = clip(moved, lo, hi);
        }
    }
}

/// Roulette-wheel cumulative weights for `costs` (see [`GeneticAlgorithm`]).
fn roulette_wheel(costs: &[f64]) -> Vec<f64> {
    let finite = costs.iter().filter(|c| c.is_finite());
    let c_min = finite.clone().fold(f64::INFINITY, |m, &c| m.min(c));
    let n_finite = finite.clone().count();
    let scale = if n_finite == 0 {
        0.0
    } else {
        finite.map(|&c| (c - c_min) / n_finite as f64).sum::<f64>()
    };
    let weight = |c: f64| -> f64 {
        if n_finite == 0 {
            1.0
        } else if !c.is_finite() {
            0.0
        } else if scale > 0.0 && scale.is_finite() {
            1.0 / (1.0 + (c - c_min) / scale)
        } else {
            1.0
        }
    };
    let mut total = 0.0;
    costs
        .iter()
        .map(|&c| {
            total += weight(c);
            total
        })
        .collect()
}

/// Spins the wheel once.
fn spin<R: Rng + ?Sized>(rng: &mut R, cumulative: &[f64]) -> usize {
    let total = cumulative.last().copied().unwrap_or(0.0);
    let u = unit(rng) * total;
    cumulative
        .partition_point(|&c| c <= u)
        .min(cumulative.len().saturating_sub(1))
}

/// Indices of the `k` lowest costs, best first (lower index on ties).
fn elites(costs: &[f64], k: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..costs.len()).collect();
    order.sort_by(|&i, &j| costs[i].total_cmp(&costs[j]).then(i.cmp(&j)));
    order.truncate(k);
    order
}

impl Strategy for GeneticAlgorithm {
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
        self.validate()?;
        termination.validate()?;
        let bounds = problem.bounds();
        let n = self.population_size;
        let children_per_generation = n - self.elite_count;

        let mut progress = Progress::new(termination);
        let mut population: Vec<Vec<f64>> = (0..n).map(|_| random_point(rng, bounds)).collect();
        let mut costs = evaluate(problem, &population, self.parallelism);
        progress.consider(&population, &costs);
        if let Some(reason) = progress.end_generation(&costs, children_per_generation, observer) {
            return Ok(progress.finish(reason));
        }

        loop {
            progress.next_generation();
            let t = progress.budget_fraction();
            let wheel = roulette_wheel(&costs);
            let mut children = Vec::with_capacity(children_per_generation + 1);
            while children.len() < children_per_generation {
                let a = &population[spin(rng, &wheel)];
                let b = &population[spin(rng, &wheel)];
                let (mut c1, mut c2) = if unit(rng) < self.crossover_probability {
                    self.recombine(rng, a, b, bounds)
                } else {
                    (a.clone(), b.clone())
                };
                self.mutate(rng, &mut c1, bounds, t);
                self.mutate(rng, &mut c2, bounds, t);
                children.push(c1);
                children.push(c2);
            }
            children.truncate(children_per_generation);
            let child_costs = evaluate(problem, &children, self.parallelism);
            progress.consider(&children, &child_costs);

            let keep = elites(&costs, self.elite_count);
            let mut next: Vec<Vec<f64>> = Vec::with_capacity(n);
            let mut next_costs = Vec::with_capacity(n);
            for &i in &keep {
                next.push(std::mem::take(&mut population[i]));
                next_costs.push(costs[i]);
            }
            next.extend(children);
            next_costs.extend(child_costs);
            population = next;
            costs = next_costs;

            if let Some(reason) = progress.end_generation(&costs, children_per_generation, observer) {
                return Ok(progress.finish(reason));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::standard_functions::Sphere;
    use crate::{FnProblem, NoObserver, StopReason, observer_fn};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn serial() -> GeneticAlgorithm {
        GeneticAlgorithm::default().with_parallelism(Parallelism::Serial)
    }

    #[test]
    fn default_is_the_papers() {
        let ga = GeneticAlgorithm::default();
        assert_eq!(ga.population_size, 50);
        assert_eq!(ga.crossover_probability, 0.5);
        assert_eq!(ga.mutation_probability, 0.5);
        assert_eq!(ga.validate(), Ok(()));
    }

    #[test]
    fn rejects_bad_config() {
        assert!(serial().with_population_size(1).validate().is_err());
        assert!(serial().with_elite_count(50).validate().is_err());
        assert!(serial().with_crossover_probability(-0.1).validate().is_err());
        assert!(serial().with_mutation_probability(f64::NAN).validate().is_err());
        assert!(
            serial()
                .with_crossover(Crossover::Blend { alpha: -1.0 })
                .validate()
                .is_err()
        );
        assert!(serial().with_mutation_shape(0.0).validate().is_err());
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        assert_eq!(
            serial()
                .with_population_size(0)
                .minimize(&Sphere::new(2), &mut rng, &Termination::new(1), &mut NoObserver),
            Err(EvolveError::PopulationTooSmall { got: 0, min: 2 })
        );
    }

    #[test]
    fn roulette_weights() {
        // Best gets 1, the mean-excess member 1/2, non-finite 0.
        let w = roulette_wheel(&[2.0, 0.0, f64::INFINITY, 4.0]);
        // c_min 0, s = (2 + 0 + 4) / 3 = 2.
        let weights: Vec<f64> = w
            .iter()
            .scan(0.0, |prev, &c| {
                let d = c - *prev;
                *prev = c;
                Some(d)
            })
            .collect();
        let expected = [0.5, 1.0, 0.0, 1.0 / 3.0];
        assert!(weights.iter().zip(expected).all(|(w, e)| (w - e).abs() < 1e-12));
        // Negative and equal costs.
        let w = roulette_wheel(&[-3.0, -3.0]);
        assert_eq!(w, vec![1.0, 2.0]);
        let w = roulette_wheel(&[f64::INFINITY; 3]);
        assert_eq!(w, vec![1.0, 2.0, 3.0]);
        // The wheel never picks a zero-weight slot.
        let wheel = roulette_wheel(&[f64::INFINITY, 1.0, f64::INFINITY]);
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        assert!((0..200).all(|_| spin(&mut rng, &wheel) == 1));
    }

    #[test]
    fn elites_are_best_first() {
        assert_eq!(elites(&[3.0, 1.0, 2.0, 1.0], 3), vec![1, 3, 2]);
        assert_eq!(elites(&[3.0], 0), Vec::<usize>::new());
    }

    #[test]
    fn both_crossovers_improve_sphere() {
        for crossover in [Crossover::Arithmetic, Crossover::Blend { alpha: 0.5 }] {
            let mut rng = ChaCha8Rng::seed_from_u64(4);
            let r = serial()
                .with_crossover(crossover)
                .minimize(&Sphere::new(3), &mut rng, &Termination::default(), &mut NoObserver)
                .expect("valid");
            assert!(r.best_cost < 1e-2, "{crossover:?}: {}", r.best_cost);
            assert_eq!(r.generations, 100);
            assert_eq!(r.evaluations, 50 + 100 * 48);
            assert_eq!(r.stopped_because, StopReason::MaxGenerations);
        }
    }

    #[test]
    fn elitism_keeps_best_in_population() {
        // With elites, the population's mean can never be below its best and
        // the reported best never increases.
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let mut last = f64::INFINITY;
        let mut obs = observer_fn(|r: &crate::GenerationReport<'_>| {
            assert!(r.best_cost <= last);
            assert!(r.mean_cost >= r.best_cost);
            last = r.best_cost;
        });
        serial()
            .minimize(&Sphere::new(4), &mut rng, &Termination::new(30), &mut obs)
            .expect("valid");
    }

    #[test]
    fn negative_and_nan_costs() {
        let p = FnProblem::new(vec![(-2.0, 2.0); 2], |x: &[f64]| {
            if x[1] > 1.5 {
                f64::NAN
            } else {
                -10.0 + (x[0] - 1.0).powi(2) + x[1] * x[1]
            }
        });
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let r = serial()
            .minimize(&p, &mut rng, &Termination::default(), &mut NoObserver)
            .expect("valid");
        assert!(r.best_cost < -9.99, "{}", r.best_cost);
    }
}
