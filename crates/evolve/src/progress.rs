//! Book-keeping shared by all strategies: best-so-far, evaluation count,
//! observer reports and stopping decisions.

use std::collections::VecDeque;

use crate::termination::is_stalled;
use crate::{GenerationReport, Observer, SearchResult, StopReason, Termination};

/// Tracks a running search.
pub(crate) struct Progress<'t> {
    termination: &'t Termination,
    generation: usize,
    evaluations: usize,
    best_x: Vec<f64>,
    best_cost: f64,
    /// Best cost at the end of the last `stall_generations + 1` generations.
    history: VecDeque<f64>,
}

impl<'t> Progress<'t> {
    /// A search that has evaluated nothing yet.
    pub(crate) fn new(termination: &'t Termination) -> Self {
        Self {
            termination,
            generation: 0,
            evaluations: 0,
            best_x: Vec::new(),
            best_cost: f64::INFINITY,
            history: VecDeque::new(),
        }
    }

    /// Current generation index (`0` = initial population).
    pub(crate) fn generation(&self) -> usize {
        self.generation
    }

    /// Starts the next generation.
    pub(crate) fn next_generation(&mut self) {
        self.generation += 1;
    }

    /// Counts freshly evaluated candidates and updates the best-so-far
    /// (strict improvement only, first one wins ties).
    pub(crate) fn consider(&mut self, candidates: &[Vec<f64>], costs: &[f64]) {
        self.evaluations += candidates.len();
        for (x, &c) in candidates.iter().zip(costs) {
            if c < self.best_cost || self.best_x.is_empty() {
                self.best_cost = c;
                self.best_x.clone_from(x);
            }
        }
    }

    /// Reports the finished generation and decides whether to stop.
    /// `population_costs` are the costs of the population that survives the
    /// generation; `next_evaluations` is what the next generation would
    /// cost.
    pub(crate) fn end_generation<O: Observer + ?Sized>(
        &mut self,
        population_costs: &[f64],
        next_evaluations: usize,
        observer: &mut O,
    ) -> Option<StopReason> {
        observer.on_generation(&GenerationReport {
            generation: self.generation,
            evaluations: self.evaluations,
            best_cost: self.best_cost,
            best_x: &self.best_x,
            mean_cost: mean(population_costs),
        });

        let t = self.termination;
        if let Some(stall) = t.stall_generations {
            self.history.push_back(self.best_cost);
            while self.history.len() > stall.saturating_add(1) {
                self.history.pop_front();
            }
        }

        if t.cost_threshold.is_some_and(|th| self.best_cost <= th) {
            return Some(StopReason::CostThreshold);
        }
        if self.generation >= t.max_generations {
            return Some(StopReason::MaxGenerations);
        }
        if t.max_evaluations
            .is_some_and(|max| self.evaluations.saturating_add(next_evaluations) > max)
        {
            return Some(StopReason::MaxEvaluations);
        }
        if let Some(stall) = t.stall_generations
            && self.history.len() > stall
            && let (Some(&old), Some(&new)) = (self.history.front(), self.history.back())
            && is_stalled(old, new, t.stall_tolerance)
        {
            return Some(StopReason::Stalled);
        }
        None
    }

    /// Fraction of the budget used, in `[0, 1]`: the larger of the
    /// generation and evaluation fractions (used by schedules that shrink
    /// step sizes over the run).
    pub(crate) fn budget_fraction(&self) -> f64 {
        let t = self.termination;
        let by_generations = if t.max_generations == 0 {
            1.0
        } else {
            self.generation as f64 / t.max_generations as f64
        };
        let by_evaluations = match t.max_evaluations {
            Some(0) => 1.0,
            Some(max) => self.evaluations as f64 / max as f64,
            None => 0.0,
        };
        by_generations.max(by_evaluations).clamp(0.0, 1.0)
    }

    /// The final result.
    pub(crate) fn finish(self, stopped_because: StopReason) -> SearchResult {
        SearchResult {
            best_x: self.best_x,
            best_cost: self.best_cost,
            evaluations: self.evaluations,
            generations: self.generation,
            stopped_because,
        }
    }
}

/// Mean of sanitized costs (`+∞` if any is infinite, `+∞` for none).
fn mean(costs: &[f64]) -> f64 {
    if costs.is_empty() {
        return f64::INFINITY;
    }
    costs.iter().sum::<f64>() / costs.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::NoObserver;

    fn run(t: &Termination, bests: &[f64], per_gen: usize) -> (StopReason, usize) {
        let mut p = Progress::new(t);
        for (g, &b) in bests.iter().enumerate() {
            if g > 0 {
                p.next_generation();
            }
            p.consider(&vec![vec![b]; per_gen], &vec![b; per_gen]);
            if let Some(r) = p.end_generation(&[b], per_gen, &mut NoObserver) {
                return (r, p.generation);
            }
        }
        panic!("did not stop");
    }

    #[test]
    fn stops_on_each_criterion() {
        let bests = [5.0, 4.0, 3.0, 3.0, 3.0, 3.0, 2.0, 1.0, 0.0];
        assert_eq!(run(&Termination::new(3), &bests, 1), (StopReason::MaxGenerations, 3));
        assert_eq!(
            run(&Termination::new(100).with_cost_threshold(1.0), &bests, 1),
            (StopReason::CostThreshold, 7)
        );
        // 10 per generation, budget 45: gens 0..=3 use 40, a 5th would exceed.
        assert_eq!(
            run(&Termination::new(100).with_max_evaluations(45), &bests, 10),
            (StopReason::MaxEvaluations, 3)
        );
        assert_eq!(
            run(&Termination::new(100).with_stall(3, 0.0), &bests, 1),
            (StopReason::Stalled, 5)
        );
        assert_eq!(
            run(&Termination::new(8).with_stall(4, 0.0), &bests, 1),
            (StopReason::MaxGenerations, 8)
        );
    }

    #[test]
    fn best_is_first_of_ties_and_budget_fraction() {
        let t = Termination::new(4).with_max_evaluations(100);
        let mut p = Progress::new(&t);
        p.consider(&[vec![1.0], vec![2.0], vec![3.0]], &[f64::INFINITY, 1.0, 1.0]);
        assert_eq!(p.best_x, vec![2.0]);
        assert_eq!(p.budget_fraction(), 0.03);
        p.next_generation();
        assert_eq!(p.budget_fraction(), 0.25);
    }

    #[test]
    fn all_infinite_keeps_a_candidate() {
        let t = Termination::new(0);
        let mut p = Progress::new(&t);
        p.consider(&[vec![7.0]], &[f64::INFINITY]);
        let r = p.finish(StopReason::MaxGenerations);
        assert_eq!(r.best_x, vec![7.0]);
        assert_eq!(r.best_cost, f64::INFINITY);
    }
}
