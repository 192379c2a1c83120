//! Levenberg–Marquardt refinement and least-squares uncertainties.

use crate::calibrate::Objective;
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
    /// Residual evaluations spent.
    pub evaluations: usize,
}

/// Jacobian of the residuals by forward differences, column-major (one
/// `Vec` per solved parameter). The residuals include the refit of the
/// surface, so this is the variable-projection Jacobian.
fn jacobian(
    evaluator: &(impl Objective + ?Sized),
    set: &ParameterSet,
    x: &[f64],
    fixed: &ErrorParameters,
    r0: &[f64],
) -> Option<Vec<Vec<f64>>> {
    let members = set.members();
    let mut columns = Vec::with_capacity(members.len());
    for (j, p) in members.iter().enumerate() {
        let h = p.typical_step() * 1e-3;
        let mut xp = x.to_vec();
        xp[j] += h;
        let rp = evaluator.residuals(&set.expand(&xp, fixed))?;
        columns.push(rp.iter().zip(r0).map(|(a, b)| (a - b) / h).collect());
    }
    Some(columns)
}

/// `JᵀJ` (k×k) and `Jᵀr` from columns.
fn normal_equations(columns: &[Vec<f64>], r: &[f64]) -> (Mat<f64>, Vec<f64>) {
    let k = columns.len();
    let mut jtj = Mat::<f64>::zeros(k, k);
    let mut jtr = vec![0.0; k];
    for a in 0..k {
        for b in 0..=a {
            let v: f64 = columns[a].iter().zip(&columns[b]).map(|(x, y)| x * y).sum();
            jtj[(a, b)] = v;
            jtj[(b, a)] = v;
        }
        jtr[a] = columns[a].iter().zip(r).map(|(x, y)| x * y).sum();
    }
    (jtj, jtr)
}

/// Covariance `s²(JᵀJ)⁻¹` with `s² = Σr² / (N − k − surface terms)`.
fn covariance(jtj: &Mat<f64>, sum_sq: f64, n: usize, k: usize, surface_terms: usize) -> Option<Mat<f64>> {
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

/// Refines `start` by Levenberg–Marquardt on the residuals of all the
/// evaluator's soundings, keeping the solved parameters within `bounds`.
pub fn refine(
    evaluator: &(impl Objective + ?Sized),
    set: &ParameterSet,
    start: &ErrorParameters,
    bounds: &Bounds,
    mut on_iteration: impl FnMut(usize, f64),
) -> Option<Refinement> {
    faer::set_global_parallelism(faer::Par::Seq);
    let members = set.members();
    let k = members.len();
    let limits = bounds.for_set(set);
    let mut x = set.project(start);
    let mut r = evaluator.residuals(&set.expand(&x, start))?;
    let mut evaluations = 1;
    let mut cost: f64 = r.iter().map(|v| v * v).sum();
    let mut lambda = 1e-6;
    let mut iterations = 0;
    for iteration in 0..40 {
        iterations = iteration + 1;
        let columns = jacobian(evaluator, set, &x, start, &r)?;
        evaluations += k;
        let (jtj, jtr) = normal_equations(&columns, &r);
        let mut accepted = false;
        let mut converged = false;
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
            let Some(r_trial) = evaluator.residuals(&set.expand(&trial, start)) else {
                lambda *= 10.0;
                continue;
            };
            evaluations += 1;
            let cost_trial: f64 = r_trial.iter().map(|v| v * v).sum();
            if cost_trial <= cost {
                let small = (0..k).all(|i| (trial[i] - x[i]).abs() < 1e-7 * members[i].typical_step());
                let flat = (cost - cost_trial) <= 1e-13 * cost;
                x = trial;
                r = r_trial;
                cost = cost_trial;
                lambda = (lambda / 10.0).max(1e-12);
                accepted = true;
                converged = small || flat;
                break;
            }
            lambda *= 10.0;
        }
        let n = r.len().max(1) as f64;
        on_iteration(iterations, (cost / n).sqrt());
        if !accepted || converged {
            break;
        }
    }
    let parameters = set.expand(&x, start);
    let columns = jacobian(evaluator, set, &x, start, &r)?;
    evaluations += k;
    let (jtj, _) = normal_equations(&columns, &r);
    let cov = covariance(&jtj, cost, r.len(), k, evaluator.surface_coefficients());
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
        rms_m: (cost / r.len().max(1) as f64).sqrt(),
        iterations,
        evaluations,
    })
}
