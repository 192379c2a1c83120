//! The noise check of a site solution (first-order SIMEX): how far each
//! estimate moves when the soundings' range noise is doubled in variance,
//! and the σ widened to cover that move.
//!
//! With a flexible seabed surface (a short smoothing length, as the ladder
//! chooses over relief) the soundings' range noise biases the least-squares
//! minimum by a term ∝ σ² along the direction the lines determine least
//! (the sound speed with roll scale and boresight roll on a reciprocal
//! pair; `docs/results.md` § Site errors has the measurements). σ, which
//! is ∝ σ, does not cover it once the site has enough soundings. Adding
//! noise of the data's own level once more (variance σ² → 2σ²) moves a bias
//! ∝ σ² by about the bias itself, whatever its mechanism. The noise is
//! added as an antithetic pair (+η and −η, the two moves averaged), so that
//! the part of the move linear in η, the new noise's own scatter of about
//! σ, cancels and only the bias's growth is left. The move is the site
//! refined again from the solution on the noisier soundings, to the noisier
//! data's minimum.

use super::ladder::SiteSolution;
use super::refinement::{Ending, refine_site};
use super::widening::widen_to_cover;
use crate::config::CalibrationConfig;
use crate::observability;
use crate::params::ParameterSet;
use crate::warning::{Warning, WarningCode};
use faer::Mat;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use wobble_fitness::FitnessEvaluator;
use wobble_fitness::seabed::{SeabedSurfaceConfig, SiteSurface};
use wobble_motion::ErrorParameters;
use wobble_survey::Survey;

/// How far (in its σ) an estimate may move when the noise variance is
/// doubled before its σ is widened to cover the move.
const NOISE_SHIFT_SIGMAS: f64 = 2.0;

/// The relative change of every two-way time that measures how far a
/// sounding moves vertically per second of two-way time (its ray's vertical
/// speed): small enough to be linear, large enough above rounding.
const TIME_PROBE: f64 = 1e-4;

/// A sounding's vertical speed along its ray is taken at least this fraction
/// of the line's largest, so that a grazing ray does not take a huge time
/// perturbation.
const MIN_VERTICAL_SPEED_FRACTION: f64 = 0.1;

/// What the noise check reads of the site.
pub(super) struct NoiseCheckSite<'a> {
    /// The lines as the calibration read them.
    pub(super) surveys: &'a [Survey],
    /// Their prepared soundings (all of them).
    pub(super) lines: &'a [FitnessEvaluator],
    /// The grid configuration; the cell size is the solution's.
    pub(super) surface: SeabedSurfaceConfig,
    /// The solution's cell size, m.
    pub(super) cell_m: f64,
    /// Line offsets among the unknowns.
    pub(super) offsets: usize,
}

/// The noise check of a site solution: the site refined again from the
/// solution, twice, with noise of the residuals' level (σ̂, vertical) added
/// to every sounding's two-way time, once with +η and once with −η; the two
/// moves averaged. A parameter whose average moves by more than two of
/// its σ gets a σ that covers the move (`√(σ² + shift²)`, the covariance's
/// correlations kept); a site error whose σ then exceeds its reportable σ is
/// not reported (it stays in the adjustment as a nuisance). Returns the
/// covariance, the parameters to report and the warnings for the widened σ;
/// the covariance and report unchanged when the check cannot be made.
#[allow(clippy::too_many_arguments, reason = "the solution's parts, each used once")]
pub(super) fn noise_check(
    site: &NoiseCheckSite<'_>,
    set: &ParameterSet,
    solution: &SiteSolution,
    covariance: Option<Mat<f64>>,
    mut report: ParameterSet,
    left_out: &mut Vec<observability::LeftOut>,
    config: &CalibrationConfig,
) -> (Option<Mat<f64>>, ParameterSet, Vec<Warning>) {
    let Some(mut c) = covariance else {
        return (None, report, Vec::new());
    };
    let fitted = &solution.refined.parameters;
    let Some(shifts) = doubled_noise_shift(site, set, solution, config) else {
        return (Some(c), report, Vec::new());
    };
    let widened = widen_to_cover(
        &mut c,
        set,
        &shifts,
        NOISE_SHIFT_SIGMAS,
        &mut report,
        left_out,
        |shift, sigma| observability::LeftOutReason::SetByNoise { shift, sigma },
    );
    let estimates = set.project(fitted);
    let warns = widened
        .iter()
        .map(|w| {
            let p = w.parameter;
            let (i, sigma, shift, widened) = (w.index, w.sigma, w.shift.abs(), w.widened);
            let estimate = estimates[i];
            let d = decimals(p.to_display(sigma));
            let unit = match p.display_unit() {
                "" => String::new(),
                u => format!(" {u}"),
            };
            Warning::new(
                WarningCode::SetByNoise,
                format!(
                    "{} moves by {:+.*}{} ({:.0}σ) when the soundings' noise variance is doubled: the estimate {:.*} is biased by about that much by the noise itself, and its 1σ is widened from {:.*} to {:.*}{} to cover it",
                    p.cli_name(),
                    d,
                    p.to_display(shifts[i]),
                    unit,
                    shift / sigma.max(f64::MIN_POSITIVE),
                    d,
                    p.to_display(estimate),
                    d,
                    p.to_display(sigma),
                    d,
                    p.to_display(widened),
                    unit
                ),
            )
        })
        .collect();
    (Some(c), report, warns)
}

/// The average move of the solved parameters (in the solved set's order and
/// units) when noise of the residuals' level is added with either sign;
/// `None` when a perturbed site cannot be prepared or linearised.
fn doubled_noise_shift(
    site: &NoiseCheckSite<'_>,
    set: &ParameterSet,
    solution: &SiteSolution,
    config: &CalibrationConfig,
) -> Option<Vec<f64>> {
    let fitted = &solution.refined.parameters;
    let noise_m = residual_noise_m(set, solution, site.offsets)?;
    // Per line: each sounding's two-way-time perturbation for unit η.
    let unit_times: Vec<Vec<f64>> = site
        .surveys
        .iter()
        .zip(site.lines)
        .enumerate()
        .map(|(l, (survey, line))| {
            let speeds = vertical_speeds(survey, line, fitted)?;
            let seed = config.seed ^ 0x0153_c4ec_u64.wrapping_mul(l as u64 + 1);
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            Some(
                speeds
                    .iter()
                    .map(|v| {
                        let z: f64 = StandardNormal.sample(&mut rng);
                        noise_m * z / v
                    })
                    .collect(),
            )
        })
        .collect::<Option<_>>()?;
    let mut sum = vec![0.0; set.len()];
    for sign in [1.0, -1.0] {
        let noisy: Vec<FitnessEvaluator> = site
            .surveys
            .iter()
            .zip(site.lines)
            .zip(&unit_times)
            .map(|((survey, line), dt)| perturbed_line(survey, line, dt, sign))
            .collect::<Option<_>>()?;
        let evaluators: Vec<&FitnessEvaluator> = noisy.iter().collect();
        let surface_config = SeabedSurfaceConfig {
            cell_m: Some(site.cell_m),
            ..site.surface
        };
        let surface = SiteSurface::new(evaluators, fitted, &surface_config).ok()?;
        let step = minimum_move(&surface, set, fitted, solution.smoothing_m, config)?;
        for (s, d) in sum.iter_mut().zip(step) {
            *s += 0.5 * d;
        }
    }
    Some(sum)
}

/// How far the solved parameters' minimum moves from `params` on
/// `surface`: the site refined there to its minimum. One Gauss–Newton step
/// gives that to first order only, and along the combination a reciprocal
/// pair hardly sees (boresight heading with yaw misalignment) the
/// linearisation's curvature is several times the cost's: on a rough
/// reciprocal pair one step moved yaw by 0.016° where the minimum moved by
/// 0.099°.
fn minimum_move(
    surface: &SiteSurface<'_>,
    set: &ParameterSet,
    params: &ErrorParameters,
    smoothing_m: f64,
    config: &CalibrationConfig,
) -> Option<Vec<f64>> {
    let refined = refine_site(
        surface,
        set,
        params,
        smoothing_m,
        None,
        Ending::Verified,
        config,
        &mut |_| {},
    )
    .ok()?;
    let (from, to) = (set.project(params), set.project(&refined.parameters));
    Some(from.iter().zip(&to).map(|(a, b)| b - a).collect())
}

/// σ̂ of the solution, m: `Σr²` over the residual degrees of freedom (the
/// soundings less the surface's absorbed ones, the parameters and the line
/// offsets), as the covariance takes it.
fn residual_noise_m(set: &ParameterSet, solution: &SiteSolution, offsets: usize) -> Option<f64> {
    let refined = &solution.refined;
    let dof = refined.count as f64 - solution.hat.absorbed() - (set.len() + offsets) as f64;
    let v = (refined.sum_sq_m2 / dof.max(1.0)).sqrt();
    (v.is_finite() && v > 0.0).then_some(v)
}

/// Each sounding's vertical speed along its ray under `params`, m per
/// second of two-way time (in `line`'s order): how far a two-way-time error
/// moves it vertically, found by lengthening every two-way time by
/// [`TIME_PROBE`] of itself. Kept at least
/// [`MIN_VERTICAL_SPEED_FRACTION`] of the line's largest.
fn vertical_speeds(survey: &Survey, line: &FitnessEvaluator, params: &ErrorParameters) -> Option<Vec<f64>> {
    let soundings = line.soundings().to_vec();
    let times: Vec<f64> = soundings
        .iter()
        .map(|s| TIME_PROBE * survey.pings()[s.ping as usize].beams[s.beam as usize].twtt_s)
        .collect();
    let probe = perturbed_line(survey, line, &times, 1.0)?;
    let before = line.positions_all(params)?;
    let after = probe.positions_all(params)?;
    let speeds: Vec<f64> = before
        .iter()
        .zip(&after)
        .zip(&times)
        .map(|((a, b), dt)| ((b.z - a.z) / dt).abs())
        .collect();
    let floor = MIN_VERTICAL_SPEED_FRACTION * speeds.iter().copied().fold(0.0, f64::max);
    (floor > 0.0).then(|| speeds.iter().map(|v| v.max(floor)).collect())
}

/// `line`'s soundings prepared again from `survey` with `sign·dt` added to
/// each one's two-way time (`dt` in `line`'s order, s); `None` if the
/// perturbed survey or its soundings differ in what can be prepared.
fn perturbed_line(survey: &Survey, line: &FitnessEvaluator, dt: &[f64], sign: f64) -> Option<FitnessEvaluator> {
    let soundings = line.soundings().to_vec();
    let (installation, attitude, navigation, mut pings, svp) = survey.clone().into_parts();
    for (s, dt) in soundings.iter().zip(dt) {
        let beam = &mut pings[s.ping as usize].beams[s.beam as usize];
        beam.twtt_s += sign * dt;
    }
    let noisy = Survey::new(installation, attitude, navigation, pings, svp).ok()?;
    let prepared = FitnessEvaluator::from_selection(&noisy, soundings, line.surface(), line.latency_margin_s()).ok()?;
    (prepared.len() == line.len()).then_some(prepared)
}

/// Decimals that show two significant digits of `sigma` (display units).
fn decimals(sigma: f64) -> usize {
    if !(sigma.is_finite() && sigma > 0.0) {
        return 4;
    }
    (1.0 - sigma.log10().floor()).clamp(0.0, 12.0) as usize
}
