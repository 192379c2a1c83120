//! Levenberg–Marquardt refinement and least-squares uncertainties.
//!
//! Matrix-free: each iteration asks the objective for `JᵀJ`, `Jᵀr` and
//! `rᵀr` (accumulated in one pass over the soundings, forward differences),
//! so no residual vector or Jacobian is stored per sounding. The small
//! systems are solved with faer.

use crate::objective::Objective;
use crate::params::{Bounds, ParameterSet};
use faer::Mat;
use faer::Side;
use faer::linalg::solvers::DenseSolveCore;
use wobble_motion::ErrorParameters;

/// The outcome of a least-squares refinement.
#[derive(Debug, Clone, PartialEq)]
pub struct Refinement {
    /// The refined parameters (unsolved ones as given).
    pub parameters: ErrorParameters,
    /// 1σ uncertainty of each solved parameter (SI), in the set's order;
    /// `None` if the normal matrix is singular.
    pub sigma: Option<Vec<f64>>,
    /// Correlation matrix of the solved parameters.
    pub correlation: Option<Vec<Vec<f64>>>,
    /// RMS of the residuals at the solution, m.
    pub rms_m: f64,
    /// Iterations run.
    pub iterations: usize,
    /// Fitness evaluations spent (a linearisation over k parameters counts k + 1).
    pub evaluations: usize,
}

/// Perturbation steps: a thousandth of each parameter's typical size, and
/// 0.1 ms for latency. The prepared evaluator recognises a single-parameter
/// step and differentiates exactly instead (all five parameters), so these
/// steps are taken as differences only for soundings on the scalar path
/// and by objectives without exact derivatives. (A latency step much below
/// 0.1 ms would be quantised: epoch times are multiples of 2⁻²² s.)
pub(crate) fn steps(set: &ParameterSet) -> Vec<f64> {
    set.members()
        .iter()
        .map(|p| match p {
            crate::params::Parameter::Latency => 1e-4,
            _ => p.typical_step() * 1e-3,
        })
        .collect()
}

/// The parameters at `x` (the members of `set`, the rest from `fixed`)
/// with member `j` moved by `steps[j]`, one vector per member: the points
/// a linearisation differentiates towards.
pub(crate) fn perturbations(
    set: &ParameterSet,
    x: &[f64],
    fixed: &ErrorParameters,
    steps: &[f64],
) -> Vec<ErrorParameters> {
    (0..x.len())
        .map(|j| {
            let mut xp = x.to_vec();
            xp[j] += steps[j];
            set.expand(&xp, fixed)
        })
        .collect()
}

fn linearize(
    objective: &(impl Objective + ?Sized),
    set: &ParameterSet,
    x: &[f64],
    fixed: &ErrorParameters,
) -> Option<(Mat<f64>, Vec<f64>, f64, usize)> {
    let h = steps(set);
    let base = set.expand(x, fixed);
    let perturbed = perturbations(set, x, fixed, &h);
    let l = objective.linearize(&base, &perturbed, &h)?;
    let k = x.len();
    let jtj = Mat::<f64>::from_fn(k, k, |i, j| l.jtj[i * k + j]);
    Some((jtj, l.jtr, l.sum_sq_m2, l.count))
}

/// Covariance `s²(JᵀJ)⁻¹` with `s² = Σr² / (N − k − surface terms)`.
pub(crate) fn covariance(jtj: &Mat<f64>, sum_sq: f64, n: usize, k: usize, surface_terms: usize) -> Option<Mat<f64>> {
    let dof = n.checked_sub(k + surface_terms)?.max(1) as f64;
    let s2 = sum_sq / dof;
    // Scale to unit diagonal before inverting, for conditioning.
    let d: Vec<f64> = (0..k).map(|i| jtj[(i, i)].sqrt()).collect();
    if d.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
        return None;
    }
    let scaled = Mat::<f64>::from_fn(k, k, |i, j| jtj[(i, j)] / (d[i] * d[j]));
    let inv = scaled.llt(Side::Lower).ok()?.inverse();
    Some(Mat::<f64>::from_fn(k, k, |i, j| s2 * inv[(i, j)] / (d[i] * d[j])))
}

/// Refines `start` by Levenberg–Marquardt on all the objective's soundings,
/// keeping the solved parameters within `bounds`.
pub fn refine(
    objective: &(impl Objective + ?Sized),
    set: &ParameterSet,
    start: &ErrorParameters,
    bounds: &Bounds,
    mut on_iteration: impl FnMut(usize, f64),
) -> Option<Refinement> {
    faer::set_global_parallelism(faer::Par::Seq);
    let members = set.members();
    let k = members.len();
    let limits = bounds.for_set(set);
    let n = objective.soundings().max(1) as f64;
    let cost_of = |x: &[f64]| {
        let rms = objective.rms_m(&set.expand(x, start));
        rms * rms * n
    };
    let mut x = set.project(start);
    // The cost at `x` comes with each linearisation (rᵀr is one of its
    // sums), so the start costs no extra evaluation.
    let mut cost = f64::NAN;
    let mut evaluations = 0;
    let mut lambda = 1e-6;
    let mut iterations = 0;
    // The last linearisation, kept for the covariance when the final step
    // was statistically negligible (the Jacobian does not change over it).
    let mut last: Option<(Mat<f64>, f64, usize)> = None;
    let surface_terms = objective.surface_coefficients();
    for iteration in 0..40 {
        iterations = iteration + 1;
        let (jtj, jtr, sum_sq, count) = linearize(objective, set, &x, start)?;
        evaluations += k + 1;
        if iteration == 0 {
            cost = sum_sq;
            if !cost.is_finite() {
                return None;
            }
        }
        let mut accepted = false;
        let mut converged = false;
        let mut negligible = false;
        let sigma_of: Option<Vec<f64>> = covariance(&jtj, sum_sq, count, k, surface_terms)
            .map(|c| (0..k).map(|i| c[(i, i)].max(0.0).sqrt()).collect());
        for _ in 0..12 {
            let a = Mat::<f64>::from_fn(k, k, |i, j| {
                jtj[(i, j)] + if i == j { lambda * jtj[(i, i)] } else { 0.0 }
            });
            let Ok(llt) = a.llt(Side::Lower) else {
                lambda *= 10.0;
                continue;
            };
            let inv = llt.inverse();
            let step: Vec<f64> = (0..k)
                .map(|i| -(0..k).map(|j| inv[(i, j)] * jtr[j]).sum::<f64>())
                .collect();
            let trial: Vec<f64> = (0..k)
                .map(|i| (x[i] + step[i]).clamp(limits[i].0, limits[i].1))
                .collect();
            // A Gauss–Newton step (λ still tiny) below a twentieth of each
            // parameter's 1σ changes nothing that can be measured: the model
            // is near-linear over it, so `x` is the minimum to that
            // precision. Stop there without evaluating the step.
            if lambda <= 1e-6
                && sigma_of
                    .as_ref()
                    .is_some_and(|s| (0..k).all(|i| (trial[i] - x[i]).abs() <= 0.05 * s[i]))
            {
                negligible = true;
                converged = true;
                accepted = true;
                break;
            }
            let cost_trial = cost_of(&trial);
            evaluations += 1;
            if cost_trial <= cost {
                let small = (0..k).all(|i| (trial[i] - x[i]).abs() < 1e-7 * members[i].typical_step());
                let flat = (cost - cost_trial) <= 1e-13 * cost;
                // As above: this step landed on the minimum.
                negligible = sigma_of
                    .as_ref()
                    .is_some_and(|s| (0..k).all(|i| (trial[i] - x[i]).abs() <= 0.05 * s[i]));
                x = trial;
                cost = cost_trial;
                lambda = (lambda / 10.0).max(1e-12);
                accepted = true;
                converged = small || flat || negligible;
                break;
            }
            lambda *= 10.0;
        }
        on_iteration(iterations, (cost / n).sqrt());
        last = Some((jtj, sum_sq, count));
        if !accepted || converged {
            if !negligible {
                last = None;
            }
            break;
        }
    }
    let parameters = set.expand(&x, start);
    let (jtj, sum_sq, count) = match last {
        Some(l) => l,
        None => {
            let (jtj, _, sum_sq, count) = linearize(objective, set, &x, start)?;
            evaluations += k + 1;
            (jtj, sum_sq, count)
        }
    };
    let cov = covariance(&jtj, sum_sq, count, k, surface_terms);
    let (sigma, correlation) = match cov {
        Some(c) => {
            let s: Vec<f64> = (0..k).map(|i| c[(i, i)].max(0.0).sqrt()).collect();
            let corr = (0..k)
                .map(|i| {
                    (0..k)
                        .map(|j| c[(i, j)] / (s[i] * s[j]).max(f64::MIN_POSITIVE))
                        .collect()
                })
                .collect();
            (Some(s), Some(corr))
        }
        None => (None, None),
    };
    Some(Refinement {
        parameters,
        sigma,
        correlation,
        rms_m: (cost / n).sqrt(),
        iterations,
        evaluations,
    })
}
