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
//!
//! Here the options, the results and the flow; the refinement itself in
//! `refinement`, the ladder in `ladder`, the subsample of a large site in
//! `coarse`, the smoothing check of the solution in `smoothing_check`, the
//! noise check in `noise_check`.

mod coarse;
mod ladder;
mod noise_check;
mod refinement;
mod second_order;
mod smoothing_check;
mod widening;

use crate::calibrate::{Calibration, PerLine, each_line_alone, planes_of, prepare_lines, warnings};
use crate::config::{CalibrationConfig, GlobalMethod};
use crate::error::{CalibrateError, ConfigError, Insufficient, RefinementError};
use crate::observability::{self, Observability};
use crate::params::ParameterSet;
use crate::progress::{ProgressEvent, Stage};
use crate::refine::{perturbations, steps};
use crate::relief::relief_of;
use crate::warning::{Warning, WarningCode};
use coarse::CoarseSite;
use faer::linalg::solvers::DenseSolveCore;
use faer::{Mat, Side};
use ladder::{SiteSolution, solve_site};
use noise_check::{NoiseCheckSite, noise_check};
use smoothing_check::smoothing_check;
use wobble_fitness::FitnessEvaluator;
use wobble_fitness::seabed::{SeabedSurfaceConfig, SiteError, SiteLayout, SiteSurface};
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
    /// With site errors solved, step from the solution again with the
    /// soundings' noise doubled in variance and widen the σ of what moves
    /// (see `noise_check`).
    pub noise_check: bool,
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
            noise_check: true,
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

pub(super) fn site_error(e: SiteError) -> CalibrateError {
    CalibrateError::Refinement(RefinementError::SeabedSurface(e))
}

/// Calibrates the lines of a site with one shared seabed surface.
pub fn calibrate_site(
    surveys: &[Survey],
    config: &CalibrationConfig,
    options: &SiteOptions,
    progress: &mut dyn FnMut(ProgressEvent),
) -> Result<SiteCalibration, CalibrateError> {
    prepare_site(surveys, config, options, progress)?.calibrate(Some(surveys), progress)
}

/// A site with everything that needs its surveys done: the joint estimate
/// with a plane per line, the lines' prepared soundings, the layout of the
/// shared surface (its overlap checked) and the subsample of a large site.
/// [`calibrate_site`] in two steps, so that the caller can release the
/// surveys between them (the surface's factorisation, the largest work
/// space, then does not come on top of them).
pub struct PreparedSite {
    config: CalibrationConfig,
    options: SiteOptions,
    lines: Vec<FitnessEvaluator>,
    planes: Calibration,
    layout: SiteLayout,
    coarse: Option<CoarseSite>,
}

/// The first step of [`calibrate_site`]: what needs the surveys, and the
/// refusals that can be known from the planes (one line, lines that do not
/// overlap).
pub fn prepare_site(
    surveys: &[Survey],
    config: &CalibrationConfig,
    options: &SiteOptions,
    progress: &mut dyn FnMut(ProgressEvent),
) -> Result<PreparedSite, CalibrateError> {
    prepare(surveys, config, options, false, progress).map(|(site, _)| site)
}

/// [`prepare_site`] and each line of the site calibrated alone (with its
/// own plane or quadric, the wobble errors only: [`crate::per_line_checks`]'s
/// calibrations, from the soundings the planes stage prepared). The lines
/// alone are calibrated on the other core while the planes and the layout
/// are worked out, whose serial parts leave it idle; the result does not
/// depend on that.
pub fn prepare_site_and_lines(
    surveys: &[Survey],
    config: &CalibrationConfig,
    options: &SiteOptions,
    progress: &mut dyn FnMut(ProgressEvent),
) -> Result<(PreparedSite, PerLine), CalibrateError> {
    prepare(surveys, config, options, true, progress).map(|(site, per_line)| (site, per_line.unwrap_or_default()))
}

fn prepare(
    surveys: &[Survey],
    config: &CalibrationConfig,
    options: &SiteOptions,
    lines_alone: bool,
    progress: &mut dyn FnMut(ProgressEvent),
) -> Result<(PreparedSite, Option<PerLine>), CalibrateError> {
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
    // The planes stage (a plane per line) solves the wobble errors only: a
    // plane per line absorbs a constant tilt of each line, so it sees
    // little of the site errors, which the shared surface then resolves.
    let planes_config = match config.solve.wobble_part() {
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
    let (prepared, motion) = prepare_lines(surveys, &planes_config, progress)?;
    let evaluators: Vec<&FitnessEvaluator> = prepared.iter().map(|l| &l.full).collect();
    let mut per_line = None;
    let planes_and_layout = rayon::in_place_scope(|scope| {
        if lines_alone {
            // The planes stage prepared the soundings for the wobble
            // errors, as a line alone does, so they are the ones it would
            // prepare.
            let (evaluators, per_line) = (&evaluators, &mut per_line);
            scope.spawn(move |_| {
                let reuse = (!config.solve.wobble_part().is_empty()).then_some(evaluators.as_slice());
                *per_line = Some(each_line_alone(surveys, reuse, config));
            });
        }
        let planes = planes_of(surveys, &prepared, motion, &planes_config, progress)?;
        progress(ProgressEvent::Stage(Stage::Layout));
        let layout = SiteLayout::new(&evaluators, &planes.parameters, &options.surface).map_err(site_error)?;
        for (l, &fraction) in layout.line_overlap().iter().enumerate() {
            if fraction < options.min_overlap {
                return Err(CalibrateError::NoOverlap {
                    line: l + 1,
                    fraction,
                    needed: options.min_overlap,
                });
            }
        }
        let soundings = evaluators.iter().map(|l| l.len()).sum();
        let cell_m = layout.grid().cell_m();
        let mut coarse = CoarseSite::plan(surveys, &evaluators, soundings, cell_m, options, config);
        // Without site errors the set refined is the one asked for, so the
        // subsample's refinement can be made here, beside the lines alone.
        if let (Some(c), false) = (&mut coarse, config.solve.has_site()) {
            c.refine_ahead(
                &config.solve,
                &planes.parameters,
                first_length(options, cell_m),
                config,
                progress,
            );
        }
        Ok((planes, layout, coarse))
    });
    drop(evaluators);
    let (planes, layout, coarse) = planes_and_layout?;
    // Only the evaluators of all soundings from here on (the subsamples of
    // the global search and the coarse refinement are released).
    let lines: Vec<FitnessEvaluator> = prepared.into_iter().map(|l| l.full).collect();
    Ok((
        PreparedSite {
            config: config.clone(),
            options: options.clone(),
            lines,
            planes,
            layout,
            coarse,
        },
        per_line,
    ))
}

/// The smoothing length of the first refinement on `cell_m` cells: the
/// one asked for, or 4 cells.
fn first_length(options: &SiteOptions, cell_m: f64) -> f64 {
    options.smoothing_m.unwrap_or(4.0 * cell_m)
}

/// Whether the noise check is made: asked for, and site errors solved.
fn makes_noise_check(options: &SiteOptions, config: &CalibrationConfig) -> bool {
    options.noise_check && config.solve.has_site()
}

impl PreparedSite {
    /// Whether [`Self::calibrate`] reads the surveys again (for the noise
    /// check); if not, they may be dropped before it.
    pub fn needs_surveys(&self) -> bool {
        makes_noise_check(&self.options, &self.config)
    }

    /// The second step of [`calibrate_site`]: the refinement with the
    /// shared surface, the smoothing ladder, σ and the warnings. `surveys`
    /// are the lines this site was prepared from; the noise check
    /// ([`SiteOptions::noise_check`], made when site errors are solved)
    /// prepares their soundings again with extra range noise, so without
    /// them it is not made.
    pub fn calibrate(
        self,
        surveys: Option<&[Survey]>,
        progress: &mut dyn FnMut(ProgressEvent),
    ) -> Result<SiteCalibration, CalibrateError> {
        let PreparedSite {
            config,
            options,
            lines,
            planes,
            layout,
            mut coarse,
        } = self;
        let evaluators: Vec<&FitnessEvaluator> = lines.iter().collect();
        let surface = SiteSurface::on_layout(evaluators, layout).map_err(site_error)?;
        finish_site(
            &surface,
            &lines,
            surveys,
            planes,
            &mut coarse,
            &config,
            &options,
            progress,
        )
    }
}

/// Everything of a site calibration after its preparation.
#[allow(clippy::too_many_arguments, reason = "the prepared site's parts, each used once")]
fn finish_site(
    surface: &SiteSurface<'_>,
    lines: &[FitnessEvaluator],
    surveys: Option<&[Survey]>,
    planes: Calibration,
    coarse: &mut Option<CoarseSite>,
    config: &CalibrationConfig,
    options: &SiteOptions,
    progress: &mut dyn FnMut(ProgressEvent),
) -> Result<SiteCalibration, CalibrateError> {
    let requested = config.solve;
    let cell_m = surface.grid().cell_m();
    let first_length = first_length(options, cell_m);
    let start = planes.parameters;
    // What the lines can determine, from the information at the start
    // (only when site errors are asked for: a request of the five alone is
    // solved as asked).
    let (mut set, mut left_out) = if requested.has_site() {
        progress(ProgressEvent::Stage(Stage::Observability));
        match site_information(surface, &requested, &start, first_length)? {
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
        // The subsample is used once when only the five are solved (the
        // loop then runs once); with site errors the set may shrink and the
        // site be solved again, from the subsample again.
        let solution = solve_site(
            surface,
            coarse,
            requested.has_site(),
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
        progress(ProgressEvent::Stage(Stage::SmoothingCheck));
        smoothing_check(
            surface,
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
    // Only with site errors: the noise's bias lies along the direction the
    // sound speed opens with roll scale and boresight roll; the five alone
    // showed none beyond their σ at twice the default noise.
    let (covariance, report, noise_warnings) =
        if let (true, Some(surveys)) = (makes_noise_check(options, config), surveys) {
            progress(ProgressEvent::Stage(Stage::NoiseCheck));
            let site = NoiseCheckSite {
                surveys,
                lines,
                surface: options.surface,
                cell_m,
                offsets: surface.offsets(),
            };
            noise_check(&site, &set, &solution, covariance, report, &mut left_out, config)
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
    progress(ProgressEvent::Stage(Stage::Summary));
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
    warns.extend(noise_warnings);
    warns.extend(left_out.iter().map(|l| {
        let code = match l.reason {
            observability::LeftOutReason::NotObservable { .. } => WarningCode::NotObservable,
            observability::LeftOutReason::TooUncertain { .. } => WarningCode::TooUncertain,
            observability::LeftOutReason::SetBySmoothing { .. } => WarningCode::SetBySmoothing,
            observability::LeftOutReason::SetByNoise { .. } => WarningCode::SetByNoise,
        };
        Warning::new(code, l.to_string())
    }));
    let relief_m = relief_of(surface, &refined.nodes);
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
