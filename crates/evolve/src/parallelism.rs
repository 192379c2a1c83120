//! How a population's costs are evaluated: [`Parallelism`].

use rayon::prelude::*;

use crate::Problem;

/// Whether the costs of a population are evaluated on the calling thread or
/// spread over rayon's thread pool.
///
/// The choice never changes a result: random numbers are drawn only on the
/// calling thread, in a fixed order, and each cost depends only on its own
/// candidate, so both modes return bit-identical [`SearchResult`]s for the
/// same seed. To bound the threads used, run the search inside
/// `rayon::ThreadPool::install`. A problem that is
/// [`batched`](crate::Problem::batched) receives each population whole and
/// parallelises it itself, whichever mode is set.
///
/// [`SearchResult`]: crate::SearchResult
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub enum Parallelism {
    /// Evaluate one candidate after the other on the calling thread (best for
    /// very cheap costs).
    Serial,
    /// Evaluate candidates in parallel with rayon (best for costly costs).
    #[default]
    Rayon,
}

/// Costs of `candidates` in order, with non-finite costs replaced by `+∞`.
pub(crate) fn evaluate<P: Problem + ?Sized>(
    problem: &P,
    candidates: &[Vec<f64>],
    parallelism: Parallelism,
) -> Vec<f64> {
    if problem.batched() {
        let costs = problem.cost_many(candidates);
        if costs.len() == candidates.len() {
            return costs.into_iter().map(sanitize).collect();
        }
        // A batch of the wrong length is a broken problem: fall back to
        // one cost per candidate rather than misattribute costs.
    }
    let cost = |x: &Vec<f64>| sanitize(problem.cost(x));
    match parallelism {
        Parallelism::Serial => candidates.iter().map(cost).collect(),
        Parallelism::Rayon => candidates.par_iter().map(cost).collect(),
    }
}

/// A finite cost, or `+∞` for NaN and ±∞.
pub(crate) fn sanitize(cost: f64) -> f64 {
    if cost.is_finite() { cost } else { f64::INFINITY }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::FnProblem;

    /// A problem that says it is batched evaluates through `cost_many`,
    /// with the same costs (sanitised) as one by one.
    #[test]
    fn batched_problems_evaluate_through_cost_many() {
        struct Batched(std::sync::atomic::AtomicUsize);
        impl Problem for Batched {
            fn bounds(&self) -> &[(f64, f64)] {
                &[(-1.0, 1.0)]
            }
            fn cost(&self, x: &[f64]) -> f64 {
                if x[0] > 0.5 { f64::NAN } else { x[0] * x[0] }
            }
            fn cost_many(&self, xs: &[Vec<f64>]) -> Vec<f64> {
                self.0.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                xs.iter().map(|x| self.cost(x)).collect()
            }
            fn batched(&self) -> bool {
                true
            }
        }
        let problem = Batched(std::sync::atomic::AtomicUsize::new(0));
        let xs = vec![vec![0.1], vec![0.9], vec![-0.3]];
        for parallelism in [Parallelism::Serial, Parallelism::Rayon] {
            assert_eq!(
                evaluate(&problem, &xs, parallelism),
                vec![0.010000000000000002, f64::INFINITY, 0.09]
            );
        }
        assert_eq!(problem.0.load(std::sync::atomic::Ordering::Relaxed), 2);
    }

    #[test]
    fn serial_and_rayon_agree_and_sanitize() {
        let p = FnProblem::new(vec![(-10.0, 10.0)], |x: &[f64]| {
            if x[0] < -5.0 {
                f64::NAN
            } else if x[0] > 5.0 {
                f64::NEG_INFINITY
            } else {
                x[0].sin()
            }
        });
        let candidates: Vec<Vec<f64>> = (0..200).map(|i| vec![-10.0 + 0.1 * i as f64]).collect();
        let a = evaluate(&p, &candidates, Parallelism::Serial);
        let b = evaluate(&p, &candidates, Parallelism::Rayon);
        assert_eq!(a.len(), 200);
        assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
        assert_eq!(a[0], f64::INFINITY);
        assert_eq!(a[199], f64::INFINITY);
        assert!(a.iter().all(|c| !c.is_nan() && *c != f64::NEG_INFINITY));
    }
}
