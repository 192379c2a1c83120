//! Levenberg–Marquardt on a site's parameters and line offsets with the
//! seabed surface eliminated at every step, and the covariance of its end
//! point.

use super::second_order::SecondOrder;
use super::site_error;
use crate::config::CalibrationConfig;
use crate::error::CalibrateError;
use crate::params::ParameterSet;
use crate::progress::ProgressEvent;
use crate::refine::{perturbations, steps};
use faer::linalg::solvers::DenseSolveCore;
use faer::{Mat, Side};
use wobble_fitness::seabed::{SiteError, SiteLinearization, SiteSurface};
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

/// A step is lengthened when its cost fell by more than this multiple of
/// the fall its model predicted (1 for an exact model; 2 when the cost
/// does not curve at all along the step).
const LONGER_STEP_RATIO: f64 = 1.25;

/// The longest step tried, in multiples of the model's step.
const MAX_STEP_MULTIPLE: f64 = 16.0;

/// A trial step's end point, the surface there and its cost.
struct Trial {
    params: Vec<f64>,
    nodes: Vec<f64>,
    offsets: Vec<f64>,
    cost: f64,
}

/// The trial at `x + step` (`step` over the unknowns: the parameters, then
/// the line offsets) from the linearisation `lin` about (`x`, `nodes`,
/// `offsets`): with the surface and offsets fitted afresh there if
/// `refit`, otherwise moved by their linear response to the step. Off the
/// grid, or unsolvable, its cost is infinite.
#[allow(clippy::too_many_arguments, reason = "the refinement's state at one step")]
fn trial_step(
    surface: &SiteSurface<'_>,
    set: &ParameterSet,
    start: &ErrorParameters,
    smoothing_m: f64,
    lin: &SiteLinearization,
    x: &[f64],
    nodes: &[f64],
    offsets: &[f64],
    step: &[f64],
    refit: bool,
) -> Result<Trial, CalibrateError> {
    let k = x.len();
    let params: Vec<f64> = (0..k).map(|i| x[i] + step[i]).collect();
    let at = set.expand(&params, start);
    let (nodes, offsets, cost) = if refit {
        match surface
            .surface_equations(&at)
            .and_then(|e| surface.estimate(&e, smoothing_m, false))
        {
            Ok(f) => {
                let cost = f.sum_sq_m2 + surface.penalty_cost(&f.surface, smoothing_m);
                (f.surface, f.offsets_m, Ok(cost))
            }
            Err(e) => (nodes.to_vec(), offsets.to_vec(), Err(e)),
        }
    } else {
        let nodes = lin.surface_after(nodes, step);
        let mut offsets = offsets.to_vec();
        for (o, d) in step[k..].iter().enumerate() {
            offsets[o + 1] += d;
        }
        let cost = surface.cost(&at, &nodes, &offsets, smoothing_m);
        (nodes, offsets, cost)
    };
    let cost = match cost {
        Ok(c) => c,
        Err(SiteError::OffGrid | SiteError::Unsolvable) => f64::INFINITY,
        Err(e) => return Err(site_error(e)),
    };
    Ok(Trial {
        params,
        nodes,
        offsets,
        cost,
    })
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
    // Once a step's cost has fallen by other than its linearisation
    // predicted, the Gauss–Newton model is not to be trusted along the
    // steps: from then on a trial's surface is fitted afresh rather than
    // moved by its linear response (the linearisation of the next step is
    // then made about the surface that belongs to the parameters), the
    // model carries the secant estimate of what it leaves out (`second`,
    // updated from the last step and its right-hand side, `previous`),
    // and a step whose cost falls well beyond the model's is lengthened.
    // A refinement whose model holds (one step from a subsample's minimum)
    // never pays for these.
    let mut mispredicted = false;
    let mut second: Option<SecondOrder> = None;
    let mut previous: Option<(Vec<f64>, Vec<f64>)> = None;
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
        if let Some((step, rhs_before)) = previous.take() {
            if mispredicted {
                second.get_or_insert_with(|| SecondOrder::new(u)).update(
                    &step,
                    &rhs_before,
                    &lin.rhs,
                    &lin.reduced_jtj,
                );
            }
        }
        // A step below a twentieth of every parameter's 1σ (from the noise
        // of this linearisation) changes nothing measurable: the minimum.
        let sigma: Option<Vec<f64>> = covariance_of(&lin.reduced_jtj, u, lin.sum_sq_m2 / n)
            .map(|c| (0..u).map(|i| c[(i, i)].max(0.0).sqrt()).collect());
        let mut accepted = false;
        let mut converged = false;
        for _ in 0..12 {
            let model = match &second {
                Some(s) => s.model(&lin.reduced_jtj),
                None => lin.reduced_jtj.clone(),
            };
            let a = Mat::<f64>::from_fn(u, u, |i, j| {
                let v = model[i * u + j];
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
            let negligible = sigma
                .as_ref()
                .is_some_and(|s| (0..k).all(|i| delta[i].abs() <= 0.05 * s[i]));
            if lambda <= 1e-6 && negligible {
                accepted = true;
                converged = true;
                break;
            }
            // The step `t·δ`, the parameters kept within their bounds.
            let refit = mispredicted;
            let trial = |t: f64| {
                let step: Vec<f64> = (0..u)
                    .map(|i| {
                        if i < k {
                            (x[i] + t * delta[i]).clamp(limits[i].0, limits[i].1) - x[i]
                        } else {
                            t * delta[i]
                        }
                    })
                    .collect();
                trial_step(
                    surface,
                    set,
                    start,
                    smoothing_m,
                    &lin,
                    &x,
                    &nodes,
                    &offsets,
                    &step,
                    refit,
                )
            };
            evaluations += 1;
            let mut best = trial(1.0)?;
            if best.cost <= lin.cost {
                let small = (0..k).all(|i| delta[i].abs() < 1e-7 * members[i].typical_step());
                let flat = lin.cost - best.cost <= 1e-12 * lin.cost || negligible;
                // The model's fall (the surface's own step, then
                // 2·rhsᵀδ − δᵀAδ), against the actual.
                let predicted = lin.shift_reduction
                    + (0..u)
                        .map(|i| {
                            delta[i] * (2.0 * lin.rhs[i] - (0..u).map(|j| model[i * u + j] * delta[j]).sum::<f64>())
                        })
                        .sum::<f64>();
                let actual = lin.cost - best.cost;
                let noise_m2 = lin.sum_sq_m2 / n;
                let held = ending == Ending::ModelHeld
                    && lambda <= 1e-6
                    && model_held(predicted / noise_m2, actual / noise_m2);
                // A fall well beyond the model's: along the step the cost
                // curves less than the model says, and the step stops
                // short of the minimum along it. The cost along the step as
                // a parabola through the model's fall and slope
                // (2·rhsᵀδ, exact) at its start and the fall at δ gives a
                // longer step to try.
                if lambda <= 1e-6 && !(small || flat || held) && actual > LONGER_STEP_RATIO * predicted {
                    let slope = 2.0 * (0..u).map(|i| lin.rhs[i] * delta[i]).sum::<f64>();
                    let curvature = lin.shift_reduction + slope - actual;
                    let t = if curvature > 0.0 {
                        (slope / (2.0 * curvature)).min(MAX_STEP_MULTIPLE)
                    } else {
                        MAX_STEP_MULTIPLE
                    };
                    if t > 1.0 {
                        evaluations += 1;
                        let longer = trial(t)?;
                        if longer.cost < best.cost {
                            best = longer;
                        }
                    }
                }
                if !(0.8 * predicted..=1.25 * predicted).contains(&actual) {
                    mispredicted = true;
                }
                let Trial {
                    params,
                    nodes: trial_nodes,
                    offsets: trial_offsets,
                    cost,
                } = best;
                let taken: Vec<f64> = (0..u)
                    .map(|i| {
                        if i < k {
                            params[i] - x[i]
                        } else {
                            trial_offsets[i - k + 1] - offsets[i - k + 1]
                        }
                    })
                    .collect();
                previous = Some((taken, lin.rhs.clone()));
                x = params;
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
            // A rejected step of the corrected model is tried again with
            // Gauss–Newton's own before it is damped.
            if second.take().is_some() {
                continue;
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
