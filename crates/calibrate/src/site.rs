//! A calibration site: several lines over one seabed, calibrated with one
//! parameter vector and one seabed surface estimated with it (see
//! `wobble_fitness::seabed`). Over relief a plane per line turns the relief
//! into bias; a surface shared by lines run in different directions can
//! follow the relief without following the wobble, because the wobble moves
//! with each line's motion and the seabed does not.
//!
//! The flow: the joint estimate with a plane per line (global search and
//! refinement) is the start; Levenberg–Marquardt on the parameters and the
//! line offsets with the surface eliminated at every step (each step solves
//! the sparse surface system); then the smoothing length is chosen from a
//! ladder by the noise estimate at the estimate (the largest length whose
//! noise estimate is within a tolerance of the smallest length's: on flat
//! ground that is the stiffest surface, over relief the one that follows
//! it), and the refinement is repeated with it if it changed. A large site
//! does the first refinement on a subsample instead and the whole site's
//! once, after the ladder. σ is
//! `σ̂²·(JᵀMJ)⁻¹` with `σ̂² = Σr² / (n − k − offsets − (2·tr S − tr SᵀS))`,
//! S the surface fit's hat matrix.

use crate::calibrate::{Calibration, ProgressEvent, joint_planes, random_runs, warnings};
use crate::config::{CalibrationConfig, GlobalMethod};
use crate::error::{CalibrateError, ConfigError, Insufficient, RefinementError};
use crate::observability::{self, Observability};
use crate::params::ParameterSet;
use crate::refine::{perturbations, steps};
use crate::relief::relief_of;
use crate::warning::{Warning, WarningCode};
use faer::linalg::solvers::DenseSolveCore;
use faer::{Mat, Side};
use wobble_fitness::FitnessEvaluator;
use wobble_fitness::seabed::{HatTraces, SeabedSurfaceConfig, SiteError, SiteSurface};
use wobble_motion::ErrorParameters;
use wobble_survey::Survey;

/// How a site is calibrated.
#[derive(Debug, Clone, PartialEq)]
pub struct SiteOptions {
    /// The grid (cell size, pad, line offsets).
    pub surface: SeabedSurfaceConfig,
    /// Smoothing length, m (`None`: chosen from `ladder_cells`).
    pub smoothing_m: Option<f64>,
    /// Candidate smoothing lengths, in cells.
    pub ladder_cells: Vec<f64>,
    /// A longer smoothing length is taken while the residual sum of squares
    /// it adds over the shortest length's, beyond what its fewer absorbed
    /// degrees of freedom explain, stays within this many standard
    /// deviations of that excess under pure noise (see
    /// [`LadderRung::excess_sigmas`]).
    pub ladder_sigmas: f64,
    /// Every line must share at least this fraction of its area with the
    /// others.
    pub min_overlap: f64,
    /// A site of more soundings than this is first refined on a quarter of
    /// them on cells twice the size, and the whole site from there (the
    /// same minimum in fewer of its costly steps); `usize::MAX`: never.
    pub subsample_above: usize,
}

impl Default for SiteOptions {
    fn default() -> Self {
        Self {
            surface: SeabedSurfaceConfig::default(),
            smoothing_m: None,
            ladder_cells: vec![2.0, 4.0, 8.0, 16.0, 32.0, 64.0],
            ladder_sigmas: 3.0,
            min_overlap: 0.1,
            subsample_above: 400_000,
        }
    }
}

/// One rung of the smoothing-length ladder at the estimate.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LadderRung {
    /// Smoothing length, m.
    pub smoothing_m: f64,
    /// Noise estimate σ̂, m.
    pub noise_m: f64,
    /// The surface's effective number of parameters.
    pub effective_parameters: f64,
    /// The test of this length against the shortest: with `RSS` the
    /// residual sum of squares, `A = 2·tr S − tr SᵀS` what the fit absorbs
    /// and σ̂₀² the shortest length's noise estimate, the excess
    /// `(RSS − RSS₀)/σ̂₀² − (A₀ − A)` has mean 0 and variance about
    /// `2·(A₀ − A)` when the longer length misses nothing but noise; this is
    /// the excess in units of that standard deviation.
    pub excess_sigmas: f64,
}

/// The shared surface a site calibration used.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SiteSurfaceReport {
    /// Cell size, m.
    pub cell_m: f64,
    /// Smoothing length used, m.
    pub smoothing_m: f64,
    /// Active grid nodes.
    pub nodes: usize,
    /// Soundings per m².
    pub density_per_m2: f64,
    /// The ladder at the estimate.
    pub ladder: Vec<LadderRung>,
    /// RMS of the surface about its own best plane over the nodes, m: the
    /// relief found.
    pub relief_m: f64,
    /// The grid's pad around the data, m.
    pub pad_m: f64,
    /// Whether a vertical offset was fitted per line after the first.
    pub line_offsets: bool,
    /// The latency margin the soundings were prepared for, s (a sounding
    /// whose attitude at ± this much is not recorded is left out).
    pub latency_margin_s: f64,
    /// The sounding selection.
    pub selection: wobble_fitness::SelectionConfig,
    /// For each line, the fraction of its area another line covers too.
    pub line_overlap: Vec<f64>,
    /// Vertical offset of each line against the first, m (first is 0).
    pub line_offsets_m: Vec<f64>,
    /// 1σ of the offsets, m (first is 0).
    pub line_offsets_sigma_m: Vec<f64>,
}

/// A site calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct SiteCalibration {
    /// The estimate with the shared surface (rms before/after are about the
    /// shared surface).
    pub calibration: Calibration,
    /// The joint estimate with a plane per line (the start): what a plane
    /// would have said.
    pub planes: Calibration,
    /// The surface.
    pub surface: SiteSurfaceReport,
    /// What the lines determined and what they could not.
    pub observability: Observability,
    /// Gauss–Newton iterations of the whole site over its refinements
    /// (those on a subsample first, [`SiteOptions::subsample_above`], not
    /// counted).
    pub iterations: usize,
}

fn site_error(e: SiteError) -> CalibrateError {
    CalibrateError::Refinement(RefinementError::SeabedSurface(e))
}

/// Calibrates the lines of a site with one shared seabed surface.
pub fn calibrate_site(
    surveys: &[Survey],
    config: &CalibrationConfig,
    options: &SiteOptions,
    progress: &mut dyn FnMut(ProgressEvent),
) -> Result<SiteCalibration, CalibrateError> {
    if options.ladder_cells.is_empty() && options.smoothing_m.is_none() {
        return Err(ConfigError::NoSmoothingLength.into());
    }
    if let Some(l) = options.smoothing_m {
        if !(l.is_finite() && l > 0.0) {
            return Err(ConfigError::SmoothingNotPositive.into());
        }
    }
    if surveys.len() < 2 {
        return Err(Insufficient::OneLineSite.into());
    }
    let requested = config.solve;
    // The planes stage (a plane per line) solves the wobble errors only: a
    // plane per line absorbs a constant tilt of each line, so it sees
    // little of the site errors, which the shared surface then resolves.
    let planes_config = match requested.wobble_part() {
        w if w.is_empty() => CalibrationConfig {
            method: GlobalMethod::None,
            refine: false,
            ..config.clone()
        },
        w => CalibrationConfig {
            solve: w,
            ..config.clone()
        },
    };
    let (lines, planes) = joint_planes(surveys, &planes_config, progress)?;
    // Only the evaluators of all soundings from here on (the subsamples of
    // the global search and the coarse refinement are released).
    let lines: Vec<FitnessEvaluator> = lines.into_iter().map(|l| l.full).collect();
    let evaluators: Vec<&FitnessEvaluator> = lines.iter().collect();
    let surface = SiteSurface::new(evaluators, &planes.parameters, &options.surface).map_err(site_error)?;
    for (l, &fraction) in surface.line_overlap().iter().enumerate() {
        if fraction < options.min_overlap {
            return Err(CalibrateError::NoOverlap {
                line: l + 1,
                fraction,
                needed: options.min_overlap,
            });
        }
    }
    let cell_m = surface.grid().cell_m();
    let first_length = options.smoothing_m.unwrap_or(4.0 * cell_m);
    let start = planes.parameters;
    let coarse = CoarseSite::plan(surveys, &lines, surface.soundings(), cell_m, options, config);
    // What the lines can determine, from the information at the start
    // (only when site errors are asked for: the five alone are solved as
    // they always were).
    let (mut set, mut left_out) = if requested.has_site() {
        match site_information(&surface, &requested, &start, first_length)? {
            Some((matrix, noise)) => {
                // Only what no data constrain is settled here; what is
                // reported is decided at the solution.
                let choice = observability::choose(&requested, &matrix, noise);
                let fixed: Vec<_> = choice.left_out.into_iter().filter(|l| !l.solved_as_nuisance).collect();
                (choice.solve, fixed)
            }
            None => (requested, Vec::new()),
        }
    } else {
        (requested, Vec::new())
    };
    // Solve, then choose again at the solution (its information is the
    // final one): a parameter found unconstrained there is held and the
    // rest solved again.
    let (solution, covariance, report) = loop {
        if set.is_empty() {
            return Err(Insufficient::NothingObservable { left_out }.into());
        }
        let solution = solve_site(
            &surface,
            coarse.as_ref(),
            &set,
            &start,
            first_length,
            options,
            config,
            progress,
        )?;
        let n = solution.refined.count.max(1) as f64;
        let unknowns = set.len() + surface.offsets();
        let dof = (n - solution.hat.absorbed() - unknowns as f64).max(1.0);
        let noise_variance_m2 = solution.refined.sum_sq_m2 / dof;
        let covariance = solution.refined.covariance(noise_variance_m2);
        // The information is the inverse of the parameters' block of the
        // covariance (the offsets marginalised) times the noise variance.
        let choice = match &covariance {
            Some(c) if set.has_site() => {
                let k = set.len();
                let block = Mat::<f64>::from_fn(k, k, |i, j| c[(i, j)] / noise_variance_m2);
                block
                    .llt(Side::Lower)
                    .ok()
                    .map(|llt| observability::choose(&set, &llt.inverse(), noise_variance_m2))
            }
            _ => None,
        };
        match choice {
            Some(choice) if choice.solve != set => {
                left_out.extend(choice.left_out.into_iter().filter(|l| !l.solved_as_nuisance));
                set = choice.solve;
            }
            Some(choice) => {
                left_out.extend(choice.left_out);
                break (solution, covariance, choice.report);
            }
            None => break (solution, covariance, set),
        }
    };
    let (covariance, report, smoothing_warnings) = if requested.has_site() {
        smoothing_check(
            &surface,
            &set,
            &solution,
            covariance,
            report,
            &mut left_out,
            config,
            progress,
        )
    } else {
        (covariance, report, Vec::new())
    };
    let SiteSolution {
        mut refined,
        ladder,
        smoothing_m,
        hat: _,
        iterations,
    } = solution;
    // A parameter solved only as a nuisance is not reported: it keeps its
    // start value in the result.
    let mut values = refined.parameters.to_all_array();
    let start_values = start.to_all_array();
    for p in set.members() {
        if !report.contains(p) {
            values[p.index()] = start_values[p.index()];
        }
    }
    let fitted_parameters = refined.parameters;
    refined.parameters = ErrorParameters::from_all_array(values);
    let before = surface
        .surface_equations(&ErrorParameters::NONE)
        .and_then(|e| surface.estimate(&e, smoothing_m, false))
        .ok();
    let n = refined.count.max(1) as f64;
    let unknowns = set.len() + surface.offsets();
    let k = set.len();
    let mut sigma = [None; wobble_motion::PARAMETER_COUNT];
    let mut correlation = None;
    let mut offsets_sigma = vec![0.0; surface.offsets() + 1];
    let mut weakest = None;
    let mut correlated = Vec::new();
    if let Some(c) = &covariance {
        let s: Vec<f64> = (0..unknowns).map(|i| c[(i, i)].max(0.0).sqrt()).collect();
        let members = set.members();
        // Positions of the reported parameters in the solved set.
        let reported: Vec<usize> = (0..k).filter(|&i| report.contains(members[i])).collect();
        for &i in &reported {
            sigma[members[i].index()] = Some(s[i]);
        }
        offsets_sigma[1..].copy_from_slice(&s[k..k + surface.offsets()]);
        correlation = Some(
            reported
                .iter()
                .map(|&i| {
                    reported
                        .iter()
                        .map(|&j| c[(i, j)] / (s[i] * s[j]).max(f64::MIN_POSITIVE))
                        .collect()
                })
                .collect(),
        );
        let parameters_only = Mat::<f64>::from_fn(k, k, |i, j| c[(i, j)]);
        (weakest, correlated) = observability::describe(&members, &parameters_only);
    }
    let mut warns = warnings(
        &report,
        &fitted_parameters,
        &sigma,
        correlation.as_deref(),
        &config.bounds,
        &planes.motion,
    );
    if covariance.is_none() {
        warns.push(Warning::new(
            WarningCode::NoUncertainty,
            "the parameters are not all determined with this site's seabed surface: no uncertainty",
        ));
    }
    if !refined.converged {
        warns.push(Warning::new(
            WarningCode::NotConverged,
            format!(
                "the site refinement stopped after {} iterations without settling: the least determined combination of the parameters is still moving, and its σ does not cover that",
                refined.iterations
            ),
        ));
    }
    warns.extend(smoothing_warnings);
    warns.extend(left_out.iter().map(|l| {
        let code = match l.reason {
            observability::LeftOutReason::NotObservable { .. } => WarningCode::NotObservable,
            observability::LeftOutReason::TooUncertain { .. } => WarningCode::TooUncertain,
            observability::LeftOutReason::SetBySmoothing { .. } => WarningCode::SetBySmoothing,
        };
        Warning::new(code, l.to_string())
    }));
    let relief_m = relief_of(&surface, &refined.nodes);
    let calibration = Calibration {
        parameters: refined.parameters,
        solved: report,
        sigma,
        correlation,
        rms_before_m: before.map_or(f64::NAN, |b| (b.sum_sq_m2 / b.count.max(1) as f64).sqrt()),
        rms_after_m: (refined.sum_sq_m2 / n).sqrt(),
        soundings_used: refined.count,
        evaluations: planes.evaluations + refined.evaluations,
        global_best: planes.global_best,
        motion: planes.motion,
        warnings: warns,
        relief: None,
        method: planes.method,
    };
    Ok(SiteCalibration {
        calibration,
        planes,
        surface: SiteSurfaceReport {
            cell_m,
            smoothing_m,
            nodes: surface.grid().nodes(),
            density_per_m2: surface.density_per_m2(),
            ladder,
            relief_m,
            pad_m: options.surface.pad_m.max(cell_m),
            line_offsets: surface.offsets() > 0,
            latency_margin_s: lines.iter().map(|l| l.latency_margin_s()).fold(0.0, f64::max),
            selection: config.selection.clone(),
            line_overlap: surface.line_overlap().to_vec(),
            line_offsets_m: refined.offsets.clone(),
            line_offsets_sigma_m: offsets_sigma,
        },
        observability: Observability {
            requested: requested.members(),
            solved: report.members(),
            left_out,
            weakest,
            correlated,
        },
        iterations,
    })
}

/// The information matrix of `set` at `start` (the surface fitted there at
/// `smoothing_m`, the line offsets eliminated) and the noise variance
/// `Σr²/n` there; `None` when the offsets alone are undetermined.
fn site_information(
    surface: &SiteSurface<'_>,
    set: &ParameterSet,
    start: &ErrorParameters,
    smoothing_m: f64,
) -> Result<Option<(Mat<f64>, f64)>, CalibrateError> {
    let x = set.project(start);
    let fitted = surface
        .surface_equations(start)
        .and_then(|e| surface.estimate(&e, smoothing_m, false))
        .map_err(site_error)?;
    let h = steps(set);
    let perturbed = perturbations(set, &x, start, &h);
    let lin = surface
        .linearize(start, &perturbed, &h, &fitted.surface, &fitted.offsets_m, smoothing_m)
        .map_err(site_error)?;
    let noise = lin.sum_sq_m2 / lin.count.max(1) as f64;
    Ok(observability::parameter_information(&lin.reduced_jtj, lin.unknowns, x.len()).map(|m| (m, noise)))
}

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
fn smoothing_check(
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
    let Ok(flexible) = refine_site(surface, set, fitted, flexible_m, None, config, progress) else {
        return (Some(c), report, Vec::new());
    };
    let (x, y) = (set.project(fitted), set.project(&flexible.parameters));
    let members = set.members();
    let mut warns = Vec::new();
    for (i, &p) in members.iter().enumerate() {
        let sigma = c[(i, i)].max(0.0).sqrt();
        let shift = (y[i] - x[i]).abs();
        if !(shift > SMOOTHING_SHIFT_SIGMAS * sigma) {
            continue;
        }
        let widened = sigma.hypot(shift);
        let factor = widened / sigma.max(f64::MIN_POSITIVE);
        for j in 0..c.nrows() {
            c[(i, j)] *= factor;
            c[(j, i)] *= factor;
        }
        if !report.contains(p) {
            continue;
        }
        if p.is_site() && widened > observability::reportable_sigma(p) {
            report = report.without(p);
            left_out.push(observability::LeftOut {
                parameter: p,
                reason: observability::LeftOutReason::SetBySmoothing { shift, sigma },
                advice: observability::advice(p),
                solved_as_nuisance: true,
            });
        } else {
            warns.push(Warning::new(
                WarningCode::SetBySmoothing,
                format!(
                    "{} moves by {:.4} {} ({:.0}σ) when the seabed surface is made twice as flexible: its 1σ is widened from {:.4} to {:.4} {} to cover that",
                    p.cli_name(),
                    p.to_display(shift),
                    p.display_unit(),
                    shift / sigma.max(f64::MIN_POSITIVE),
                    p.to_display(sigma),
                    p.to_display(widened),
                    p.display_unit()
                ),
            ));
        }
    }
    (Some(c), report, warns)
}

/// One solution of a site for a set of parameters: the refinement, the
/// smoothing-length ladder and the surface's hat-matrix traces.
struct SiteSolution {
    refined: SiteRefinement,
    ladder: Vec<LadderRung>,
    smoothing_m: f64,
    hat: HatTraces,
    iterations: usize,
}

/// One in this many soundings make the subsample.
const COARSE_FRACTION: usize = 4;

/// A subsample of a large site, on cells twice the size: its refinement
/// converges in the same few steps as the whole site's at a fraction of
/// their cost (positions, derivatives and sparse sums of a quarter of the
/// soundings; a factorisation of a quarter of the nodes), so that the
/// whole site starts within about its σ of its minimum and needs only the
/// last steps. The subsample's evaluators and surface are made when used
/// and dropped before the whole site's refinement, so they add nothing to
/// its peak memory.
struct CoarseSite<'a> {
    surveys: &'a [Survey],
    lines: &'a [FitnessEvaluator],
    /// Each line's subsample.
    subsets: Vec<Vec<wobble_fitness::SoundingIndex>>,
    surface: SeabedSurfaceConfig,
}

impl<'a> CoarseSite<'a> {
    /// The subsample plan for a site of `soundings` on `cell_m` cells, or
    /// `None` for a site small enough to refine whole.
    fn plan(
        surveys: &'a [Survey],
        lines: &'a [FitnessEvaluator],
        soundings: usize,
        cell_m: f64,
        options: &SiteOptions,
        config: &CalibrationConfig,
    ) -> Option<Self> {
        if soundings <= options.subsample_above {
            return None;
        }
        let subsets = lines
            .iter()
            .enumerate()
            .map(|(l, line)| random_runs(line, line.len() / COARSE_FRACTION, 8, config.seed ^ (l as u64 + 1)))
            .collect::<Option<Vec<_>>>()?;
        Some(Self {
            surveys,
            lines,
            subsets,
            surface: SeabedSurfaceConfig {
                cell_m: Some(2.0 * cell_m),
                ..options.surface
            },
        })
    }

    /// `set` refined on the subsample from `start` at `smoothing_m`, or
    /// `None` when the subsample cannot be refined (the whole site then
    /// starts from `start`).
    fn refine(
        &self,
        set: &ParameterSet,
        start: &ErrorParameters,
        smoothing_m: f64,
        config: &CalibrationConfig,
        progress: &mut dyn FnMut(ProgressEvent),
    ) -> Option<ErrorParameters> {
        let evaluators = self
            .lines
            .iter()
            .zip(self.surveys)
            .zip(&self.subsets)
            .map(|((line, survey), subset)| line.subset(survey, subset).ok())
            .collect::<Option<Vec<_>>>()?;
        let surface = SiteSurface::new(evaluators.iter().collect(), start, &self.surface).ok()?;
        refine_site(&surface, set, start, smoothing_m, None, config, progress)
            .ok()
            .map(|r| r.parameters)
    }
}

/// Refines `set` from `start` at `first_length`, walks the smoothing
/// ladder there (unless the options fix the length) and refines again at
/// the length chosen. With `coarse`, the subsample's refinement takes the
/// place of the first one: the ladder is walked at its minimum and the
/// whole site refined once, at the length chosen.
#[allow(clippy::too_many_arguments, reason = "the stages' inputs, each used once")]
fn solve_site(
    surface: &SiteSurface<'_>,
    coarse: Option<&CoarseSite<'_>>,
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
    let (mut refined, at) = match coarse.and_then(|c| c.refine(set, start, first_length, config, progress)) {
        Some(near) => (None, near),
        None => {
            let r = refine_site(surface, set, start, first_length, None, config, progress)?;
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
    let refined = match refined.take() {
        Some(r) if smoothing_m == first_length => r,
        _ => {
            let r = refine_site(surface, set, &at, smoothing_m, initial, config, progress)?;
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

/// The refinement's end point and its reduced normal matrix.
struct SiteRefinement {
    parameters: ErrorParameters,
    /// `JᵀMJ` over the parameters and offsets at the end point.
    reduced_jtj: Vec<f64>,
    unknowns: usize,
    iterations: usize,
    evaluations: usize,
    /// The surface and the line offsets at the end point.
    nodes: Vec<f64>,
    offsets: Vec<f64>,
    /// Σr² there, m², and the soundings.
    sum_sq_m2: f64,
    count: usize,
    /// Whether the iteration settled (no further step changed anything
    /// measurable) rather than stopping at its limit.
    converged: bool,
}

impl SiteRefinement {
    /// `σ̂²·(JᵀMJ)⁻¹`, scaled to unit diagonal for the inversion; `None` if
    /// singular.
    fn covariance(&self, noise_variance_m2: f64) -> Option<Mat<f64>> {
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

/// Levenberg–Marquardt on the solved parameters and the line offsets with
/// the surface eliminated, from `start`, at one smoothing length.
fn refine_site(
    surface: &SiteSurface<'_>,
    set: &ParameterSet,
    start: &ErrorParameters,
    smoothing_m: f64,
    initial: Option<(Vec<f64>, Vec<f64>)>,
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
                x = trial_x;
                sum_sq_at_x = cost - surface.penalty_cost(&trial_nodes, smoothing_m);
                nodes = trial_nodes;
                offsets = trial_offsets;
                lambda = (lambda / 10.0).max(1e-12);
                accepted = true;
                converged = small || flat;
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
