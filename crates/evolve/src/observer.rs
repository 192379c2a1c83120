//! Watching a search generation by generation: [`Observer`] and
//! [`GenerationReport`].

/// A snapshot handed to an [`Observer`] after every generation.
///
/// Generation `0` is the evaluated initial population; generation `g ≥ 1`
/// is the population after the `g`-th round of variation and selection.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct GenerationReport<'a> {
    /// Generation index (`0` = initial population).
    pub generation: usize,
    /// Cost evaluations performed so far, this generation included.
    pub evaluations: usize,
    /// Best cost found so far (over every evaluated candidate). Never
    /// increases from one report to the next.
    pub best_cost: f64,
    /// The candidate that achieved `best_cost`.
    pub best_x: &'a [f64],
    /// Mean cost of the current population (`+∞` if any member has a
    /// non-finite cost).
    pub mean_cost: f64,
}

/// Receives a [`GenerationReport`] after each generation. The default
/// method does nothing, so an implementation overrides only what it needs.
///
/// Observers run on the calling thread, between generations; they cannot
/// influence the search, so they cannot break its determinism.
pub trait Observer {
    /// Called once per generation, initial population included.
    fn on_generation(&mut self, report: &GenerationReport<'_>) {
        let _ = report;
    }
}

/// An observer that ignores everything.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NoObserver;

impl Observer for NoObserver {}

/// An observer made from a closure; see [`observer_fn`].
#[derive(Debug, Clone)]
pub struct FnObserver<F>(pub F);

impl<F> Observer for FnObserver<F>
where
    F: FnMut(&GenerationReport<'_>),
{
    fn on_generation(&mut self, report: &GenerationReport<'_>) {
        (self.0)(report);
    }
}

/// Wraps a closure as an [`Observer`].
///
/// ```
/// use rand::SeedableRng;
/// use wobble_evolve::standard_functions::Sphere;
/// use wobble_evolve::{DifferentialEvolution, GenerationReport, Strategy, Termination, observer_fn};
///
/// let mut best = Vec::new();
/// let mut observer = observer_fn(|r: &GenerationReport<'_>| best.push(r.best_cost));
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
/// DifferentialEvolution::default()
///     .minimize(&Sphere::new(2), &mut rng, &Termination::new(10), &mut observer)
///     .expect("valid problem");
/// assert_eq!(best.len(), 11); // initial population + 10 generations
/// assert!(best.windows(2).all(|w| w[1] <= w[0]));
/// ```
pub fn observer_fn<F>(f: F) -> FnObserver<F>
where
    F: FnMut(&GenerationReport<'_>),
{
    FnObserver(f)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report(best_x: &[f64]) -> GenerationReport<'_> {
        GenerationReport {
            generation: 3,
            evaluations: 40,
            best_cost: 1.5,
            best_x,
            mean_cost: 2.0,
        }
    }

    #[test]
    fn closure_observer_sees_reports() {
        let mut generations = Vec::new();
        {
            let mut obs = observer_fn(|r: &GenerationReport<'_>| generations.push(r.generation));
            obs.on_generation(&report(&[1.0]));
            obs.on_generation(&report(&[2.0]));
        }
        assert_eq!(generations, vec![3, 3]);
    }

    #[test]
    fn no_observer_is_usable_as_dyn() {
        let mut obs = NoObserver;
        let dyn_obs: &mut dyn Observer = &mut obs;
        dyn_obs.on_generation(&report(&[0.0]));
    }
}
