//! The common interface of all search strategies: [`Strategy`].

use rand::Rng;

use crate::{EvolveError, Observer, Problem, SearchResult, Termination};

/// A population-based minimiser.
///
/// Determinism: all randomness comes from `rng`, which is used only on the
/// calling thread and in a fixed order, so the same strategy, problem,
/// termination and RNG state give the same [`SearchResult`] — whatever the
/// [`Parallelism`](crate::Parallelism) and the number of threads.
///
/// The method is generic (not object-safe); to choose a strategy at run
/// time use the [`Algorithm`](crate::Algorithm) enum.
pub trait Strategy {
    /// Minimises `problem.cost` within `problem.bounds()`.
    ///
    /// # Errors
    ///
    /// Returns an [`EvolveError`] before any evaluation if the problem, the
    /// strategy's configuration or `termination` is invalid.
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
        O: Observer + ?Sized;
}
