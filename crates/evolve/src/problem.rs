//! What is minimised: the [`Problem`] trait and a closure adapter.

use crate::EvolveError;

/// A box-constrained minimisation problem.
///
/// Only [`bounds`](Problem::bounds) and [`cost`](Problem::cost) are
/// required. The engine evaluates candidates from several threads at once
/// (hence `Sync`), and only ever passes vectors that lie inside the bounds.
///
/// A non-finite cost (NaN, ±∞) is treated as the worst possible cost, `+∞`:
/// such a candidate is never preferred over one with a finite cost, and the
/// search never panics because of it. (`-∞` is *not* treated as a perfect
/// score, since it almost always signals a numerical failure.)
pub trait Problem: Sync {
    /// Inclusive `(lower, upper)` bounds, one pair per parameter. Bounds must
    /// be finite with `lower <= upper`; `lower == upper` fixes a parameter.
    fn bounds(&self) -> &[(f64, f64)];

    /// The cost of the candidate `x` (`x.len() == self.dimension()`); lower is
    /// better.
    fn cost(&self, x: &[f64]) -> f64;

    /// Number of parameters. Defaults to `self.bounds().len()`; an override
    /// that disagrees with it is reported as
    /// [`EvolveError::DimensionMismatch`].
    fn dimension(&self) -> usize {
        self.bounds().len()
    }

    /// The costs of several candidates, in order. When
    /// [`batched`](Problem::batched) is true the engine hands each
    /// population to this in one call (and the problem parallelises as it
    /// sees fit, e.g. sharing one pass over its data between candidates);
    /// otherwise it calls [`cost`](Problem::cost) per candidate. It must
    /// return exactly what `cost` would for each candidate.
    fn cost_many(&self, xs: &[Vec<f64>]) -> Vec<f64> {
        xs.iter().map(|x| self.cost(x)).collect()
    }

    /// Whether [`cost_many`](Problem::cost_many) is the better way to
    /// evaluate a population (default: no).
    fn batched(&self) -> bool {
        false
    }
}

/// Checks that `problem` is well posed: non-empty, consistent dimension,
/// finite and ordered bounds. Every strategy calls this before its first
/// evaluation.
pub fn validate_problem<P: Problem + ?Sized>(problem: &P) -> Result<(), EvolveError> {
    let bounds = problem.bounds();
    if bounds.is_empty() {
        return Err(EvolveError::EmptyBounds);
    }
    let dimension = problem.dimension();
    if dimension != bounds.len() {
        return Err(EvolveError::DimensionMismatch {
            dimension,
            bounds: bounds.len(),
        });
    }
    for (index, &(lower, upper)) in bounds.iter().enumerate() {
        if !lower.is_finite() || !upper.is_finite() {
            return Err(EvolveError::NonFiniteBound { index, lower, upper });
        }
        if lower > upper {
            return Err(EvolveError::InvertedBound { index, lower, upper });
        }
    }
    Ok(())
}

/// A [`Problem`] made of bounds and a closure.
///
/// ```
/// use wobble_evolve::{FnProblem, Problem};
/// let p = FnProblem::new(vec![(-1.0, 1.0); 2], |x: &[f64]| x[0].abs() + x[1].abs());
/// assert_eq!(p.dimension(), 2);
/// assert_eq!(p.cost(&[0.5, -0.25]), 0.75);
/// ```
#[derive(Debug, Clone)]
pub struct FnProblem<F> {
    bounds: Vec<(f64, f64)>,
    cost: F,
}

impl<F> FnProblem<F>
where
    F: Fn(&[f64]) -> f64 + Sync,
{
    /// Wraps `cost` with the given `(lower, upper)` bounds. Bounds are
    /// validated when a search starts, not here.
    pub fn new(bounds: Vec<(f64, f64)>, cost: F) -> Self {
        Self { bounds, cost }
    }
}

impl<F> Problem for FnProblem<F>
where
    F: Fn(&[f64]) -> f64 + Sync,
{
    fn bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }

    fn cost(&self, x: &[f64]) -> f64 {
        (self.cost)(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Lying;
    impl Problem for Lying {
        fn bounds(&self) -> &[(f64, f64)] {
            &[(0.0, 1.0)]
        }
        fn cost(&self, _: &[f64]) -> f64 {
            0.0
        }
        fn dimension(&self) -> usize {
            3
        }
    }

    fn check(bounds: Vec<(f64, f64)>) -> Result<(), EvolveError> {
        validate_problem(&FnProblem::new(bounds, |_: &[f64]| 0.0))
    }

    #[test]
    fn accepts_good_and_degenerate_bounds() {
        assert_eq!(check(vec![(-1.0, 1.0), (2.0, 2.0)]), Ok(()));
    }

    #[test]
    fn rejects_bad_bounds() {
        assert_eq!(check(vec![]), Err(EvolveError::EmptyBounds));
        assert!(matches!(
            check(vec![(0.0, 1.0), (1.0, 0.0)]),
            Err(EvolveError::InvertedBound { index: 1, .. })
        ));
        assert!(matches!(
            check(vec![(f64::NAN, 1.0)]),
            Err(EvolveError::NonFiniteBound { index: 0, .. })
        ));
        assert!(matches!(
            check(vec![(0.0, f64::INFINITY)]),
            Err(EvolveError::NonFiniteBound { index: 0, .. })
        ));
    }

    #[test]
    fn rejects_inconsistent_dimension() {
        assert_eq!(
            validate_problem(&Lying),
            Err(EvolveError::DimensionMismatch {
                dimension: 3,
                bounds: 1
            })
        );
    }

    #[test]
    fn works_through_dyn() {
        let p = FnProblem::new(vec![(0.0, 1.0)], |x: &[f64]| x[0]);
        let d: &dyn Problem = &p;
        assert_eq!(validate_problem(d), Ok(()));
        assert_eq!(d.cost(&[0.5]), 0.5);
    }
}
