//! Levenberg–Marquardt on a site's parameters and line offsets with the
//! seabed surface eliminated at every step, and the covariance of its end
//! point.

use super::site_error;
use crate::config::CalibrationConfig;
use crate::error::CalibrateError;
use crate::params::ParameterSet;
use crate::progress::ProgressEvent;
use crate::refine::{perturbations, steps};
use faer::linalg::solvers::DenseSolveCore;
use faer::{Mat, Side};
use wobble_fitness::seabed::{SiteError, SiteSurface};
use wobble_motion::ErrorParameters;

/// The refinement's end point and its reduced normal matrix.
pub(super) struct SiteRefinement {
    pub(super) parameters: ErrorParameters,
    /// `JᵀMJ` over the parameters and offsets at the end point.
    pub(super) reduced_jtj: Vec<f64>,
    pub(super) unknowns: usize,
    pub(super) iterations: usize,
    pub(super) evaluations: usize,
    /// The surface and the line offsets at the end point.
    pub(super) nodes: Vec<f64>,
    pub(super) offsets: Vec<f64>,
    /// Σr² there, m², and the soundings.
    pub(super) sum_sq_m2: f64,
    pub(super) count: usize,
    /// Whether the iteration settled (no further step changed anything
    /// measurable) rather than stopping at its limit.
    pub(super) converged: bool,
}

impl SiteRefinement {
    /// `σ̂²·(JᵀMJ)⁻¹`, scaled to unit diagonal for the inversion; `None` if
    /// singular.
    pub(super) fn covariance(&self, noise_variance_m2: f64) -> Option<Mat<f64>> {
        covariance_of(&self.reduced_jtj, self.unknowns, noise_variance_m2)
    }
}

/// `σ̂²·A⁻¹` for the u×u row-major `a`, scaled to unit diagonal for the
/// inversion; `None` if singular.
fn covariance_of(a: &[f64], u: usize, noise_variance_m2: f64) -> Option<Mat<f64>> {
    let d: Vec<f64> = (0..u).map(|i| a[i * u + i].sqrt()).collect();
    if d.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
        return None;
    }
    let scaled = Mat::<f64>::from_fn(u, u, |i, j| a[i * u + j] / (d[i] * d[j]));
    let inv = scaled.llt(Side::Lower).ok()?.inverse();
    Some(Mat::<f64>::from_fn(u, u, |i, j| {
        noise_variance_m2 * inv[(i, j)] / (d[i] * d[j])
    }))
}

/// How a refinement may end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Ending {
    /// When a step is negligible (below a twentieth of every parameter's
    /// σ) at a linearisation, which also gives the covariance.
    Verified,
    /// Also when an accepted step's cost fell by what its linearisation
    /// predicted (see [`model_held`]): for a start near the minimum (a
    /// subsample's), whose one step lands there; the covariance is then the
    /// last linearisation's, a step before the end point.
    ModelHeld,
}

/// Whether the step `delta` from a linearisation, accepted with the cost
/// falling by `actual` where the linearisation predicted `predicted` (both
/// in units of the noise variance), left less than a twentieth of σ to go.
/// The remaining step is `H⁻¹·∇e` at the end point, with `e` the cost less
/// its quadratic model; along the step, an `e` growing as the cube of the
/// step (the first term the Gauss–Newton model leaves out) has
/// `|∇e| ≈ 3·|e|/|δ|`, and in units of σ, where `|δ|² ≈ predicted`, the
/// remaining step is about `3·|actual − predicted| / √predicted`. This
/// sees the model's failure along the step only, hence only for a start
/// already near the minimum.
pub(super) fn model_held(predicted: f64, actual: f64) -> bool {
    predicted > 0.0 && 3.0 * (actual - predicted).abs() <= 0.05 * predicted.sqrt()
}

/// Levenberg–Marquardt on the solved parameters and the line offsets with
/// the surface eliminated, from `start`, at one smoothing length.
#[allow(clippy::too_many_arguments, reason = "the refinement's inputs, each used once")]
pub(super) fn refine_site(
    surface: &SiteSurface<'_>,
    set: &ParameterSet,
    start: &ErrorParameters,
    smoothing_m: f64,
    initial: Option<(Vec<f64>, Vec<f64>)>,
    ending: Ending,
    config: &CalibrationConfig,
    progress: &mut dyn FnMut(ProgressEvent),
) -> Result<SiteRefinement, CalibrateError> {
    let members = set.members();
    let k = members.len();
    let limits = config.bounds.for_set(set);
    let h = steps(set);
    let mut x = set.project(start);
    let (mut nodes, mut offsets) = match initial {
        Some(surface_and_offsets) => surface_and_offsets,
        None => {
            let fitted = surface
                .surface_equations(&set.expand(&x, start))
                .and_then(|e| surface.estimate(&e, smoothing_m, false))
                .map_err(site_error)?;
            (fitted.surface, fitted.offsets_m)
        }
    };
    // Σr² at `x` (from the linearisation there, or from an accepted trial's
    // cost less its penalty).
    let mut sum_sq_at_x = f64::NAN;
    let mut count = 0;
    let n = surface.soundings().max(1) as f64;
    let mut lambda = 1e-6;
    let mut evaluations = 1;
    let mut iterations = 0;
    let mut last = None;
    for iteration in 0..30 {
        iterations = iteration + 1;
        let base = set.expand(&x, start);
        let perturbed = perturbations(set, &x, start, &h);
        // The last linearisation did not stop the iteration: it is not
        // needed past this point, and its surface gains need not sit
        // beside the next one's factorisation.
        drop(last.take());
        let lin = surface
            .linearize(&base, &perturbed, &h, &nodes, &offsets, smoothing_m)
            .map_err(site_error)?;
        evaluations += 1;
        sum_sq_at_x = lin.sum_sq_m2;
        count = lin.count;
        let u = lin.unknowns;
        // A step below a twentieth of every parameter's 1σ (from the noise
        // of this linearisation) changes nothing measurable: the minimum.
        let sigma: Option<Vec<f64>> = covariance_of(&lin.reduced_jtj, u, lin.sum_sq_m2 / n)
            .map(|c| (0..u).map(|i| c[(i, i)].max(0.0).sqrt()).collect());
        let mut accepted = false;
        let mut converged = false;
        for _ in 0..12 {
            let a = Mat::<f64>::from_fn(u, u, |i, j| {
                let v = lin.reduced_jtj[i * u + j];
                if i == j { v * (1.0 + lambda) } else { v }
            });
            let Ok(llt) = a.llt(Side::Lower) else {
                lambda *= 10.0;
                continue;
            };
            let inv = llt.inverse();
            let mut delta: Vec<f64> = (0..u).map(|i| (0..u).map(|j| inv[(i, j)] * lin.rhs[j]).sum()).collect();
            // Keep the parameters within their bounds.
            for i in 0..k {
                delta[i] = (x[i] + delta[i]).clamp(limits[i].0, limits[i].1) - x[i];
            }
            let trial_x: Vec<f64> = (0..k).map(|i| x[i] + delta[i]).collect();
            let negligible = sigma
                .as_ref()
                .is_some_and(|s| (0..k).all(|i| delta[i].abs() <= 0.05 * s[i]));
            if lambda <= 1e-6 && negligible {
                accepted = true;
                converged = true;
                break;
            }
            let trial_nodes = lin.surface_after(&nodes, &delta);
            let mut trial_offsets = offsets.clone();
            for o in 0..u - k {
                trial_offsets[o + 1] += delta[k + o];
            }
            evaluations += 1;
            let cost = match surface.cost(&set.expand(&trial_x, start), &trial_nodes, &trial_offsets, smoothing_m) {
                Ok(c) => c,
                Err(SiteError::OffGrid | SiteError::Unsolvable) => f64::INFINITY,
                Err(e) => return Err(site_error(e)),
            };
            if cost <= lin.cost {
                let small = (0..k).all(|i| delta[i].abs() < 1e-7 * members[i].typical_step());
                let flat = lin.cost - cost <= 1e-12 * lin.cost || negligible;
                // The model's reduction 2·rhsᵀδ − δᵀAδ, against the actual.
                let predicted = (0..u)
                    .map(|i| {
                        delta[i]
                            * (2.0 * lin.rhs[i] - (0..u).map(|j| lin.reduced_jtj[i * u + j] * delta[j]).sum::<f64>())
                    })
                    .sum::<f64>();
                let noise_m2 = lin.sum_sq_m2 / n;
                let held = ending == Ending::ModelHeld
                    && lambda <= 1e-6
                    && model_held(predicted / noise_m2, (lin.cost - cost) / noise_m2);
                x = trial_x;
                sum_sq_at_x = cost - surface.penalty_cost(&trial_nodes, smoothing_m);
                nodes = trial_nodes;
                offsets = trial_offsets;
                lambda = (lambda / 10.0).max(1e-12);
                accepted = true;
                converged = small || flat || held;
                progress(ProgressEvent::Refine {
                    iteration: iterations,
                    rms_m: (cost / n).sqrt(),
                });
                break;
            }
            lambda *= 10.0;
        }
        let stop = !accepted || converged;
        last = Some((lin, stop));
        if stop {
            break;
        }
    }
    let base = set.expand(&x, start);
    // The covariance at the end point: the last linearisation when the
    // iteration stopped there (no step, or a step too small to change the
    // Jacobian measurably), otherwise one more linearisation.
    if let Some((lin, true)) = last {
        return Ok(SiteRefinement {
            parameters: base,
            reduced_jtj: lin.reduced_jtj,
            unknowns: lin.unknowns,
            iterations,
            evaluations,
            nodes,
            offsets,
            sum_sq_m2: sum_sq_at_x,
            count,
            converged: true,
        });
    }
    let perturbed = perturbations(set, &x, start, &h);
    let lin = match surface.linearize(&base, &perturbed, &h, &nodes, &offsets, smoothing_m) {
        Ok(l) => l,
        Err(e) => match last {
            Some((l, _)) => l,
            None => return Err(site_error(e)),
        },
    };
    Ok(SiteRefinement {
        parameters: base,
        sum_sq_m2: lin.sum_sq_m2,
        count: lin.count,
        reduced_jtj: lin.reduced_jtj,
        unknowns: lin.unknowns,
        iterations,
        evaluations: evaluations + 1,
        nodes,
        offsets,
        converged: false,
    })
}

#[cfg(test)]
mod tests {
    use super::model_held;

    #[test]
    fn a_step_ends_the_refinement_only_when_its_cost_fell_as_predicted() {
        // A quadratic cost: the model is exact.
        assert!(model_held(27.0, 27.0));
        // 3·0.03 / √27 ≈ 0.017σ left: under a twentieth.
        assert!(model_held(27.0, 27.03));
        // 3·0.5 / √27 ≈ 0.29σ left.
        assert!(!model_held(27.0, 27.5));
        // Twice the predicted fall (a model wrong along the step).
        assert!(!model_held(256.0, 554.0));
        // No predicted fall: nothing to judge by.
        assert!(!model_held(0.0, 0.0));
        assert!(!model_held(f64::NAN, 1.0));
    }
}
