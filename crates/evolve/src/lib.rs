//! # wobble-evolve
//!
//! A small, generic evolutionary-search engine: box-constrained
//! minimisation of a black-box cost by population-based strategies. It knows
//! nothing about sonar; the wobble calibrator plugs its cost in through the
//! [`Problem`] trait.
//!
//! * [`Problem`]: bounds plus a cost (lower is better; a non-finite cost
//!   counts as `+∞`). [`FnProblem`] wraps a closure.
//! * [`Strategy`]: [`DifferentialEvolution`] (the robust default) and the
//!   real-coded [`GeneticAlgorithm`] of Yun et al. (2022), plus a
//!   [`CmaEs`] for smooth costs; [`Algorithm`] selects one at run time.
//! * [`Termination`] (generations, cost threshold, evaluation budget, stall)
//!   ends a search with a [`SearchResult`] and a [`StopReason`].
//! * [`Observer`] receives a [`GenerationReport`] after every generation
//!   ([`NoObserver`], [`observer_fn`]).
//! * [`standard_functions`]: sphere, Rosenbrock and Rastrigin test problems.
//!
//! Determinism: every random number comes from the caller's RNG, drawn on
//! the calling thread in a fixed order. Costs of a population may be
//! evaluated in parallel ([`Parallelism::Rayon`], the default) with results
//! bit-identical to [`Parallelism::Serial`].
//!
//! May depend on: `rand`, `rayon` and `thiserror`. Nothing else of wobble.
//!
//! ```
//! use rand::SeedableRng;
//! use wobble_evolve::standard_functions::Sphere;
//! use wobble_evolve::{DifferentialEvolution, NoObserver, StopReason, Strategy, Termination};
//!
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(42);
//! let termination = Termination::new(1_000).with_cost_threshold(1e-10);
//! let result = DifferentialEvolution::default()
//!     .minimize(&Sphere::new(3), &mut rng, &termination, &mut NoObserver)
//!     .expect("the sphere problem is well posed");
//! assert_eq!(result.stopped_because, StopReason::CostThreshold);
//! assert!(result.best_cost <= 1e-10);
//! assert!(result.best_x.iter().all(|x| x.abs() < 1e-4));
//! ```

mod algorithm;
mod cma;
mod de;
mod error;
mod ga;
mod linalg;
mod observer;
mod parallelism;
mod problem;
mod progress;
mod result;
mod sampling;
pub mod standard_functions;
mod strategy;
mod termination;

pub use algorithm::Algorithm;
pub use cma::CmaEs;
pub use de::{DeVariant, DifferentialEvolution};
pub use error::EvolveError;
pub use ga::{Crossover, GeneticAlgorithm};
pub use observer::{FnObserver, GenerationReport, NoObserver, Observer, observer_fn};
pub use parallelism::Parallelism;
pub use problem::{FnProblem, Problem, validate_problem};
pub use result::SearchResult;
pub use strategy::Strategy;
pub use termination::{StopReason, Termination};

/// The `rand` this crate is built against, so callers can name the exact
/// [`rand::Rng`] trait the strategies accept.
pub use rand;
