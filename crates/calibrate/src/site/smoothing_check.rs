//! The smoothing check of a site solution: how far each estimate moves when
//! the seabed surface is made twice as flexible, and the σ widened to cover
//! that move.

use super::ladder::SiteSolution;
use super::refinement::{Ending, refine_site};
use super::widening::widen_to_cover;
use crate::config::CalibrationConfig;
use crate::observability;
use crate::params::ParameterSet;
use crate::progress::ProgressEvent;
use crate::warning::{Warning, WarningCode};
use faer::Mat;
use wobble_fitness::seabed::SiteSurface;

/// How far (in its σ) an estimate may move when the surface is made twice
/// as flexible before its σ is widened to cover the move.
const SMOOTHING_SHIFT_SIGMAS: f64 = 2.0;

/// The smoothing check of a site solution: the site refined again from the
/// solution with half the smoothing length. σ is the noise's: it does not
/// see how much of the relief the surface leaves to the parameters, which
/// depends on its smoothness. Over relief, a direction the lines barely
/// separate from the seabed (boresight heading with yaw on reciprocal
/// lines, the sound speed with roll scale) moves with the smoothness by
/// many σ. A parameter that moves by more than two of its σ gets a σ that
/// covers the move (`√(σ² + shift²)`, the covariance's correlations kept);
/// a site error whose σ then exceeds its reportable σ is not reported (it
/// stays in the adjustment as a nuisance). Returns the covariance, the
/// parameters to report and the warnings for the widened σ.
#[allow(clippy::too_many_arguments, reason = "the solution's parts, each used once")]
pub(super) fn smoothing_check(
    surface: &SiteSurface<'_>,
    set: &ParameterSet,
    solution: &SiteSolution,
    covariance: Option<Mat<f64>>,
    mut report: ParameterSet,
    left_out: &mut Vec<observability::LeftOut>,
    config: &CalibrationConfig,
    progress: &mut dyn FnMut(ProgressEvent),
) -> (Option<Mat<f64>>, ParameterSet, Vec<Warning>) {
    let Some(mut c) = covariance else {
        return (None, report, Vec::new());
    };
    let fitted = &solution.refined.parameters;
    let flexible_m = 0.5 * solution.smoothing_m;
    let Ok(flexible) = refine_site(
        surface,
        set,
        fitted,
        flexible_m,
        None,
        Ending::Verified,
        config,
        progress,
    ) else {
        return (Some(c), report, Vec::new());
    };
    let (x, y) = (set.project(fitted), set.project(&flexible.parameters));
    let shifts: Vec<f64> = x.iter().zip(&y).map(|(a, b)| b - a).collect();
    let widened = widen_to_cover(
        &mut c,
        set,
        &shifts,
        SMOOTHING_SHIFT_SIGMAS,
        &mut report,
        left_out,
        |shift, sigma| observability::LeftOutReason::SetBySmoothing { shift, sigma },
    );
    let warns = widened
        .iter()
        .map(|w| {
            let p = w.parameter;
            Warning::new(
                WarningCode::SetBySmoothing,
                format!(
                    "{} moves by {:.4} {} ({:.0}σ) when the seabed surface is made twice as flexible: its 1σ is widened from {:.4} to {:.4} {} to cover that",
                    p.cli_name(),
                    p.to_display(w.shift.abs()),
                    p.display_unit(),
                    w.shift.abs() / w.sigma.max(f64::MIN_POSITIVE),
                    p.to_display(w.sigma),
                    p.to_display(w.widened),
                    p.display_unit()
                ),
            )
        })
        .collect();
    (Some(c), report, warns)
}
