//! One solution of a site: the refinement at a first smoothing length (or
//! the subsample's in its place), the smoothing-length ladder walked at its
//! end point, and the refinement again at the length chosen.

use super::coarse::CoarseSite;
use super::refinement::{Ending, SiteRefinement, refine_site};
use super::{LadderRung, SiteOptions, site_error};
use crate::config::CalibrationConfig;
use crate::error::{CalibrateError, RefinementError};
use crate::params::ParameterSet;
use crate::progress::{ProgressEvent, Stage};
use wobble_fitness::seabed::{HatTraces, SiteSurface};
use wobble_motion::ErrorParameters;

/// One solution of a site for a set of parameters: the refinement, the
/// smoothing-length ladder and the surface's hat-matrix traces.
pub(super) struct SiteSolution {
    pub(super) refined: SiteRefinement,
    pub(super) ladder: Vec<LadderRung>,
    pub(super) smoothing_m: f64,
    pub(super) hat: HatTraces,
    pub(super) iterations: usize,
}

/// Refines `set` from `start` at `first_length`, walks the smoothing
/// ladder there (unless the options fix the length) and refines again at
/// the length chosen. With `coarse`, the subsample's refinement takes the
/// place of the first one: the ladder is walked at its minimum and the
/// whole site refined once, at the length chosen; the subsample is dropped
/// after its refinement unless `keep_coarse`.
#[allow(clippy::too_many_arguments, reason = "the stages' inputs, each used once")]
pub(super) fn solve_site(
    surface: &SiteSurface<'_>,
    coarse: &mut Option<CoarseSite>,
    keep_coarse: bool,
    set: &ParameterSet,
    start: &ErrorParameters,
    first_length: f64,
    options: &SiteOptions,
    config: &CalibrationConfig,
    progress: &mut dyn FnMut(ProgressEvent),
) -> Result<SiteSolution, CalibrateError> {
    let cell_m = surface.grid().cell_m();
    let ladder_m: Vec<f64> = options.ladder_cells.iter().map(|c| c * cell_m).collect();
    // The subsample's minimum is within about the whole site's σ of the
    // whole site's: that moves a rung's sum of squares by about one noise
    // variance, far inside the ladder's test of several standard
    // deviations of the excess, so the ladder can be walked there.
    let near = coarse
        .as_ref()
        .and_then(|c| c.refine(set, start, first_length, config, progress));
    if !keep_coarse {
        *coarse = None;
    }
    let (mut refined, at) = match near {
        Some(near) => (None, near),
        None => {
            progress(ProgressEvent::Stage(Stage::WholeSite));
            let r = refine_site(
                surface,
                set,
                start,
                first_length,
                None,
                Ending::Verified,
                config,
                progress,
            )?;
            let at = r.parameters;
            (Some(r), at)
        }
    };
    let mut iterations = refined.as_ref().map_or(0, |r| r.iterations);
    let mut ladder = Vec::new();
    let mut smoothing_m = first_length;
    // The fit the final refinement starts from, when the ladder made one.
    let mut initial = None;
    // The hat matrix's traces at the smoothing length used (they depend on
    // where the soundings fall, which the last refinement steps hardly
    // change).
    let mut hat = None;
    if options.smoothing_m.is_none() {
        progress(ProgressEvent::Stage(Stage::Ladder));
        // Rungs from the shortest length up; the walk stops at the first
        // length whose fit misses more than noise.
        let mut sorted = ladder_m.clone();
        sorted.sort_by(f64::total_cmp);
        let equations = surface.surface_equations(&at).map_err(site_error)?;
        let mut estimates: Vec<wobble_fitness::seabed::SurfaceEstimate> = Vec::new();
        let mut chosen = 0;
        for &length in &sorted {
            let e = surface.estimate(&equations, length, true).map_err(site_error)?;
            let absorbed = e.hat.map_or(f64::NAN, |h| h.absorbed());
            let excess_sigmas = match estimates.first() {
                None => 0.0,
                Some(shortest) => {
                    let noise0 = shortest.noise_variance_m2(set.len()).unwrap_or(f64::NAN);
                    let absorbed0 = shortest.hat.map_or(f64::NAN, |h| h.absorbed());
                    let freed = (absorbed0 - absorbed).max(1.0);
                    ((e.sum_sq_m2 - shortest.sum_sq_m2) / noise0 - freed) / (2.0 * freed).sqrt()
                }
            };
            let rung = LadderRung {
                smoothing_m: e.smoothing_m,
                noise_m: e.noise_variance_m2(set.len()).unwrap_or(f64::NAN).sqrt(),
                effective_parameters: e.hat.map_or(f64::NAN, |h| h.trace),
                excess_sigmas,
            };
            ladder.push(rung);
            estimates.push(e);
            // NaN (no traces) fails the test too.
            if !(excess_sigmas <= options.ladder_sigmas) {
                break;
            }
            chosen = estimates.len() - 1;
        }
        if let Some(e) = estimates.get(chosen) {
            hat = e.hat;
            smoothing_m = e.smoothing_m;
            initial = Some((e.surface.clone(), e.offsets_m.clone()));
        }
    }
    // From the subsample's minimum the whole site's first step lands at its
    // own (within a few σ, where the problem is as good as linear), which
    // the step's cost reduction shows without a second linearisation.
    let ending = if refined.is_none() {
        Ending::ModelHeld
    } else {
        Ending::Verified
    };
    let refined = match refined.take() {
        Some(r) if smoothing_m == first_length => r,
        _ => {
            progress(ProgressEvent::Stage(Stage::WholeSite));
            let r = refine_site(surface, set, &at, smoothing_m, initial, ending, config, progress)?;
            iterations += r.iterations;
            r
        }
    };
    let hat = match hat {
        Some(h) => h,
        None => surface
            .fit_surfaces(&refined.parameters, &[smoothing_m])
            .map_err(site_error)?
            .remove(0)
            .hat
            .ok_or(RefinementError::NoHatTraces)?,
    };
    Ok(SiteSolution {
        refined,
        ladder,
        smoothing_m,
        hat,
        iterations,
    })
}
