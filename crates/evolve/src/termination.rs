//! When a search stops: [`Termination`] and [`StopReason`].

use crate::EvolveError;

/// Stopping criteria. The search stops at the end of the first generation
/// for which any criterion holds (checked in the order of [`StopReason`]'s
/// variants); the initial population is always evaluated.
///
/// `Termination::default()` is `Termination::new(100)`: 100 generations and
/// nothing else, the budget of the Yun et al. (2022) genetic algorithm.
/// Differential evolution usually wants more generations plus a
/// [`cost_threshold`](Termination::cost_threshold) or a stall criterion.
#[derive(Debug, Clone, PartialEq)]
pub struct Termination {
    /// Maximum number of generations after the initial population (`0`
    /// evaluates the initial population only).
    pub max_generations: usize,
    /// Stop as soon as the best cost is `<=` this value.
    pub cost_threshold: Option<f64>,
    /// Evaluation budget. A generation is never started if it would push the
    /// evaluation count past the budget, so `evaluations <= max_evaluations`
    /// whenever the budget is at least the initial population size.
    pub max_evaluations: Option<usize>,
    /// Stop when the best cost improved, over the last `stall_generations`
    /// generations, by no more than `stall_tolerance × |old best|`.
    pub stall_generations: Option<usize>,
    /// Relative tolerance of the stall criterion (finite, `>= 0`).
    pub stall_tolerance: f64,
}

impl Default for Termination {
    fn default() -> Self {
        Self::new(100)
    }
}

impl Termination {
    /// Default relative tolerance of the stall criterion.
    pub const DEFAULT_STALL_TOLERANCE: f64 = 1e-12;

    /// Stop after `max_generations` generations, and on nothing else.
    pub fn new(max_generations: usize) -> Self {
        Self {
            max_generations,
            cost_threshold: None,
            max_evaluations: None,
            stall_generations: None,
            stall_tolerance: Self::DEFAULT_STALL_TOLERANCE,
        }
    }

    /// Sets [`max_generations`](Termination::max_generations).
    pub fn with_max_generations(mut self, max_generations: usize) -> Self {
        self.max_generations = max_generations;
        self
    }

    /// Sets [`cost_threshold`](Termination::cost_threshold).
    pub fn with_cost_threshold(mut self, threshold: f64) -> Self {
        self.cost_threshold = Some(threshold);
        self
    }

    /// Sets [`max_evaluations`](Termination::max_evaluations).
    pub fn with_max_evaluations(mut self, max_evaluations: usize) -> Self {
        self.max_evaluations = Some(max_evaluations);
        self
    }

    /// Sets the stall criterion: at most `tolerance` relative improvement
    /// over `generations` generations.
    pub fn with_stall(mut self, generations: usize, tolerance: f64) -> Self {
        self.stall_generations = Some(generations);
        self.stall_tolerance = tolerance;
        self
    }

    /// Checks that the criteria make sense (called by every strategy).
    pub fn validate(&self) -> Result<(), EvolveError> {
        if let Some(t) = self.cost_threshold
            && t.is_nan()
        {
            return Err(EvolveError::InvalidParameter {
                name: "cost_threshold",
                value: t,
                expected: "not NaN",
            });
        }
        if self.stall_generations == Some(0) {
            return Err(EvolveError::InvalidParameter {
                name: "stall_generations",
                value: 0.0,
                expected: "at least 1",
            });
        }
        if !(self.stall_tolerance.is_finite() && self.stall_tolerance >= 0.0) {
            return Err(EvolveError::InvalidParameter {
                name: "stall_tolerance",
                value: self.stall_tolerance,
                expected: "finite and >= 0",
            });
        }
        Ok(())
    }
}

/// Why a search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum StopReason {
    /// The best cost reached [`Termination::cost_threshold`].
    CostThreshold,
    /// [`Termination::max_generations`] generations were run.
    MaxGenerations,
    /// Another generation would have exceeded [`Termination::max_evaluations`].
    MaxEvaluations,
    /// The stall criterion ([`Termination::stall_generations`]) fired.
    Stalled,
}

/// Whether the best cost went from `old` to `new` with at most `tolerance`
/// relative improvement. Both are best-so-far costs, so `new <= old`.
pub(crate) fn is_stalled(old: f64, new: f64, tolerance: f64) -> bool {
    if old.is_infinite() {
        // No finite cost yet: stalled unless one has appeared.
        return new.is_infinite();
    }
    old - new <= tolerance * old.abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_matches_paper_budget() {
        let t = Termination::default();
        assert_eq!(t.max_generations, 100);
        assert_eq!(t.cost_threshold, None);
        assert_eq!(t.validate(), Ok(()));
    }

    #[test]
    fn builders_set_fields() {
        let t = Termination::new(5)
            .with_max_generations(7)
            .with_cost_threshold(1e-3)
            .with_max_evaluations(99)
            .with_stall(4, 1e-6);
        assert_eq!(t.max_generations, 7);
        assert_eq!(t.cost_threshold, Some(1e-3));
        assert_eq!(t.max_evaluations, Some(99));
        assert_eq!(t.stall_generations, Some(4));
        assert_eq!(t.stall_tolerance, 1e-6);
    }

    #[test]
    fn rejects_nonsense() {
        assert!(Termination::new(1).with_cost_threshold(f64::NAN).validate().is_err());
        assert!(Termination::new(1).with_stall(0, 0.0).validate().is_err());
        assert!(Termination::new(1).with_stall(3, -1.0).validate().is_err());
        assert!(Termination::new(1).with_stall(3, f64::INFINITY).validate().is_err());
    }

    #[test]
    fn stall_rule() {
        assert!(is_stalled(1.0, 1.0, 0.0));
        assert!(!is_stalled(1.0, 0.5, 0.1));
        assert!(is_stalled(1.0, 0.95, 0.1));
        assert!(is_stalled(0.0, 0.0, 0.0));
        assert!(!is_stalled(-1.0, -2.0, 0.5));
        assert!(is_stalled(f64::INFINITY, f64::INFINITY, 0.0));
        assert!(!is_stalled(f64::INFINITY, 3.0, 0.0));
    }
}
