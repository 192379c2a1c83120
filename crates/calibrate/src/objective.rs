//! What the global search and the refinement minimise: the [`Objective`]
//! trait, one line's fitness evaluator as an objective, and several lines
//! with one parameter vector ([`Joint`]).

use wobble_fitness::{FitnessEvaluator, Linearization};
use wobble_motion::ErrorParameters;

/// What the search and the refinement minimise: one line's fitness, or
/// several lines' fitness with one parameter vector (each line keeps its own
/// surface).
pub trait Objective: Sync {
    /// Soundings used.
    fn soundings(&self) -> usize;
    /// RMS about the surface(s), m.
    fn rms_m(&self, params: &ErrorParameters) -> f64;
    /// Surface coefficients fitted (for the degrees of freedom).
    fn surface_coefficients(&self) -> usize;
    /// Gauss–Newton sums (`JᵀJ`, `Jᵀr`, `rᵀr`) about `base` by forward
    /// differences (see [`FitnessEvaluator::linearize`]).
    fn linearize(&self, base: &ErrorParameters, perturbed: &[ErrorParameters], steps: &[f64]) -> Option<Linearization>;
    /// RMS with no correction, m (an evaluator knows it from preparing).
    fn rms_uncorrected_m(&self) -> f64 {
        self.rms_m(&ErrorParameters::NONE)
    }
    /// RMS of several candidates, each as [`Objective::rms_m`] gives it.
    fn rms_many(&self, params: &[ErrorParameters]) -> Vec<f64> {
        params.iter().map(|p| self.rms_m(p)).collect()
    }
    /// Whether [`Objective::rms_many`] beats one call per candidate.
    fn batched(&self) -> bool {
        false
    }
}

impl Objective for FitnessEvaluator {
    fn soundings(&self) -> usize {
        self.len()
    }
    fn rms_m(&self, params: &ErrorParameters) -> f64 {
        FitnessEvaluator::rms_m(self, params)
    }
    fn rms_uncorrected_m(&self) -> f64 {
        FitnessEvaluator::rms_uncorrected_m(self)
    }
    fn rms_many(&self, params: &[ErrorParameters]) -> Vec<f64> {
        FitnessEvaluator::rms_many(self, params)
    }
    fn batched(&self) -> bool {
        true
    }
    fn surface_coefficients(&self) -> usize {
        self.surface().terms()
    }
    fn linearize(&self, base: &ErrorParameters, perturbed: &[ErrorParameters], steps: &[f64]) -> Option<Linearization> {
        FitnessEvaluator::linearize(self, base, perturbed, steps)
    }
}

/// Several lines, one parameter vector.
pub struct Joint<'a>(pub Vec<&'a FitnessEvaluator>);

impl Objective for Joint<'_> {
    fn soundings(&self) -> usize {
        self.0.iter().map(|e| e.len()).sum()
    }
    fn rms_m(&self, params: &ErrorParameters) -> f64 {
        let n: usize = self.soundings();
        let sum: f64 = self.0.iter().map(|e| e.len() as f64 * e.rms_m(params).powi(2)).sum();
        (sum / n.max(1) as f64).sqrt()
    }
    fn surface_coefficients(&self) -> usize {
        self.0.iter().map(|e| e.surface().terms()).sum()
    }
    fn linearize(&self, base: &ErrorParameters, perturbed: &[ErrorParameters], steps: &[f64]) -> Option<Linearization> {
        // Each line has its own surface: the sums simply add.
        let mut total: Option<Linearization> = None;
        for e in &self.0 {
            let l = e.linearize(base, perturbed, steps)?;
            total = Some(match total {
                None => l,
                Some(mut t) => {
                    t.jtj.iter_mut().zip(&l.jtj).for_each(|(a, b)| *a += b);
                    t.jtr.iter_mut().zip(&l.jtr).for_each(|(a, b)| *a += b);
                    t.sum_sq_m2 += l.sum_sq_m2;
                    t.count += l.count;
                    t
                }
            });
        }
        total
    }
}
