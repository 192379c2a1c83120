//! The calibration flow: one line, or several lines jointly, from the
//! survey through the selection, the global search and the refinement to
//! the estimate with its uncertainty and warnings.

use crate::config::{CalibrationConfig, GlobalMethod};
use crate::error::{CalibrateError, ConfigError, FlatAreaShortfall, Insufficient, RefinementError};
use crate::feasibility::{MotionSummary, check_motion, summarize_motion};
use crate::objective::{Joint, Objective};
use crate::params::{Bounds, Parameter, ParameterSet};
use crate::progress::{ProgressEvent, Stage};
use crate::refine::refine;
use crate::relief::{Relief, relief_on_one_line};
use crate::warning::{Warning, WarningCode};
use rand::SeedableRng;
use rand::seq::index::sample;
use rand_chacha::ChaCha8Rng;
use wobble_evolve::{
    DifferentialEvolution, GenerationReport, GeneticAlgorithm, Observer, Problem, SearchResult, Strategy, Termination,
};
use wobble_fitness::{FitnessEvaluator, select_soundings};
use wobble_motion::{ErrorParameters, PARAMETER_COUNT};
use wobble_survey::Survey;

/// Fewest soundings a line's selection must keep.
const MIN_SOUNDINGS: usize = 200;

/// The result of a calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The estimate.
    pub parameters: ErrorParameters,
    /// Which parameters were solved.
    pub solved: ParameterSet,
    /// 1σ per parameter (SI; `None` if not solved or not available).
    pub sigma: [Option<f64>; PARAMETER_COUNT],
    /// Correlation matrix of the solved parameters (set order).
    pub correlation: Option<Vec<Vec<f64>>>,
    /// RMS about the surface before correction (at `start`), m.
    pub rms_before_m: f64,
    /// RMS after, m.
    pub rms_after_m: f64,
    /// Soundings in the refinement.
    pub soundings_used: usize,
    /// Fitness evaluations (global search plus refinement).
    pub evaluations: usize,
    /// The global search's best (on the subsample), if one ran.
    pub global_best: Option<ErrorParameters>,
    /// Motion statistics.
    pub motion: MotionSummary,
    /// Warnings for the user.
    pub warnings: Vec<Warning>,
    /// The relief check of a single line (`None` when not made).
    pub relief: Option<Relief>,
    /// Method used.
    pub method: GlobalMethod,
}

struct Search<'a, O: Objective + ?Sized> {
    objective: &'a O,
    set: ParameterSet,
    start: ErrorParameters,
    bounds: Vec<(f64, f64)>,
}

impl<O: Objective + ?Sized> Problem for Search<'_, O> {
    fn bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }
    fn cost(&self, x: &[f64]) -> f64 {
        self.objective.rms_m(&self.set.expand(x, &self.start))
    }
    fn cost_many(&self, xs: &[Vec<f64>]) -> Vec<f64> {
        let params: Vec<ErrorParameters> = xs.iter().map(|x| self.set.expand(x, &self.start)).collect();
        self.objective.rms_many(&params)
    }
    fn batched(&self) -> bool {
        self.objective.batched()
    }
}

struct Forward<'a> {
    of: usize,
    sink: &'a mut dyn FnMut(ProgressEvent),
}

impl Observer for Forward<'_> {
    fn on_generation(&mut self, g: &GenerationReport<'_>) {
        (self.sink)(ProgressEvent::Global {
            generation: g.generation,
            of: self.of,
            best_rms_m: g.best_cost,
        });
    }
}

/// One line prepared for calibration: all selected soundings, and the
/// random subsamples of the global search and of the first refinement.
pub(crate) struct PreparedLine {
    pub(crate) full: FitnessEvaluator,
    global: FitnessEvaluator,
    coarse: Option<FitnessEvaluator>,
}

/// `count` soundings of `full` in random runs of `run` neighbours (adjacent
/// beams of one ping and sector, mostly), so that the vectorised kernel's
/// blocks share a transmit event and attitude rows; `run` = 1 draws single
/// soundings. `None` when `full` has no more than that.
pub(crate) fn random_runs(
    full: &FitnessEvaluator,
    count: usize,
    run: usize,
    seed: u64,
) -> Option<Vec<wobble_fitness::SoundingIndex>> {
    let runs = full.len() / run;
    if count == 0 || runs <= count / run {
        return None;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut starts = sample(&mut rng, runs, count.div_ceil(run)).into_vec();
    starts.sort_unstable();
    Some(
        starts
            .into_iter()
            .flat_map(|r| r * run..(r + 1) * run)
            .filter_map(|i| full.soundings().get(i))
            .collect(),
    )
}

fn prepare_line(survey: &Survey, config: &CalibrationConfig, lines: usize) -> Result<PreparedLine, CalibrateError> {
    let full = select_line(survey, config)?;
    let (global, coarse) = subsamples(survey, &full, config, lines)?;
    Ok(PreparedLine { full, global, coarse })
}

/// The selected soundings of `survey`, prepared.
fn select_line(survey: &Survey, config: &CalibrationConfig) -> Result<FitnessEvaluator, CalibrateError> {
    let latency_bounds = config.bounds.of(Parameter::Latency);
    let margin = if config.solve.contains(Parameter::Latency) {
        latency_bounds.0.abs().max(latency_bounds.1.abs())
    } else {
        config.start.latency_s.abs()
    } + 1e-3;
    let (selected, flat) = select_soundings(survey, &config.selection);
    if selected.len() < MIN_SOUNDINGS {
        let flat_area = flat.as_ref().map(|r| FlatAreaShortfall {
            soundings_kept: r.soundings_kept,
            soundings_before: r.soundings_before,
            cells_kept: r.cells.iter().filter(|c| c.kept).count(),
            cells: r.cells.len(),
            cell_size_m: r.cell_size_m,
            max_curvature_per_m: config
                .selection
                .flat_area
                .as_ref()
                .map_or(0.0, |f| f.max_curvature_per_m),
        });
        return Err(Insufficient::TooFewSoundings {
            selected: selected.len(),
            needed: MIN_SOUNDINGS,
            flat_area,
        }
        .into());
    }
    Ok(FitnessEvaluator::from_selection(
        survey,
        selected,
        config.surface,
        margin,
    )?)
}

/// The random subsamples of `full` (prepared from `survey`) for the global
/// search and the first refinement of one of `lines` lines.
fn subsamples(
    survey: &Survey,
    full: &FitnessEvaluator,
    config: &CalibrationConfig,
    lines: usize,
) -> Result<(FitnessEvaluator, Option<FitnessEvaluator>), CalibrateError> {
    let per_line = |n: usize| n.div_ceil(lines.max(1));
    let global = match random_runs(full, per_line(config.global_soundings), 8, config.seed) {
        Some(s) => full.subset(survey, &s)?,
        None => full.clone(),
    };
    let coarse = if full.len() > 2 * per_line(config.refine_subsample) {
        match random_runs(full, per_line(config.refine_subsample), 1, config.seed ^ 0x5eed) {
            Some(s) => Some(full.subset(survey, &s)?),
            None => None,
        }
    } else {
        None
    };
    Ok((global, coarse))
}

/// Calibrates `survey`. `progress` receives events as the work goes on.
pub fn calibrate(
    survey: &Survey,
    config: &CalibrationConfig,
    progress: &mut dyn FnMut(ProgressEvent),
) -> Result<Calibration, CalibrateError> {
    let (line, motion, warning) = prepare_single(survey, config)?;
    finish_single(&line, motion, warning, config, progress)
}

/// [`calibrate`] of `survey` with its selected soundings already prepared
/// (`full`, as `calibrate` prepares them for `config`): the same result
/// without selecting and preparing them again.
pub(crate) fn calibrate_prepared(
    survey: &Survey,
    full: &FitnessEvaluator,
    config: &CalibrationConfig,
) -> Result<Calibration, CalibrateError> {
    config.check()?;
    let motion = summarize_motion(survey);
    check_motion(&motion, config)?;
    let (global, coarse) = subsamples(survey, full, config, 1)?;
    let warning = unsolvable_warning(survey, full);
    // A site's lines are checked alone before its peak memory, so the
    // relief check may hold the positions.
    finish_line(
        full,
        &global,
        coarse.as_ref(),
        motion,
        warning,
        true,
        config,
        &mut |_| {},
    )
}

/// [`calibrate`] taking the survey by value: it is dropped as soon as the
/// evaluators are prepared, so the search and the refinement run without
/// it (the peak memory of a calibration is then the survey plus its
/// prepared soundings, not those plus the refinement's work space). Same
/// result as [`calibrate`].
pub fn calibrate_owned(
    survey: Survey,
    config: &CalibrationConfig,
    progress: &mut dyn FnMut(ProgressEvent),
) -> Result<Calibration, CalibrateError> {
    let (line, motion, warning) = prepare_single(&survey, config)?;
    drop(survey);
    finish_single(&line, motion, warning, config, progress)
}

/// Everything of a single-line calibration that needs the survey.
fn prepare_single(
    survey: &Survey,
    config: &CalibrationConfig,
) -> Result<(PreparedLine, MotionSummary, Option<String>), CalibrateError> {
    config.check()?;
    let motion = summarize_motion(survey);
    check_motion(&motion, config)?;
    let line = prepare_line(survey, config, 1)?;
    let warning = unsolvable_warning(survey, &line.full);
    Ok((line, motion, warning))
}

fn finish_single(
    line: &PreparedLine,
    motion: MotionSummary,
    warning: Option<String>,
    config: &CalibrationConfig,
    progress: &mut dyn FnMut(ProgressEvent),
) -> Result<Calibration, CalibrateError> {
    finish_line(
        &line.full,
        &line.global,
        line.coarse.as_ref(),
        motion,
        warning,
        false,
        config,
        progress,
    )
}

/// The search and refinement of a prepared line, and its relief check
/// (holding the soundings' positions for it if `hold_positions`, see
/// `relief_on_one_line`).
#[allow(clippy::too_many_arguments, reason = "the prepared line's parts, each used once")]
fn finish_line(
    full: &FitnessEvaluator,
    global: &FitnessEvaluator,
    coarse: Option<&FitnessEvaluator>,
    motion: MotionSummary,
    warning: Option<String>,
    hold_positions: bool,
    config: &CalibrationConfig,
    progress: &mut dyn FnMut(ProgressEvent),
) -> Result<Calibration, CalibrateError> {
    let coarse = coarse.map(|c| c as &dyn Objective);
    let mut cal = solve(full, global, coarse, motion, config, progress)?;
    cal.warnings
        .extend(warning.map(|w| Warning::new(WarningCode::Unsolvable, w)));
    if config.relief_check {
        cal.relief = relief_on_one_line(
            full,
            hold_positions,
            &cal.parameters,
            cal.solved.len(),
            cal.rms_after_m,
            cal.soundings_used,
        );
        if let Some(relief) = cal.relief.filter(|r| r.found()) {
            cal.warnings.push(Warning::new(WarningCode::Relief, relief.warning()));
        }
    }
    Ok(cal)
}

/// The warning for selected soundings the evaluator left out.
fn unsolvable_warning(survey: &Survey, full: &FitnessEvaluator) -> Option<String> {
    let u = full.unsolvable()?;
    let ping = survey.pings().get(u.first.ping as usize)?;
    let beam = ping.beams.get(u.first.beam as usize)?;
    Some(format!(
        "{} selected soundings were left out: their recorded geometry has no solution (the transmit and receive cones do not meet, or the ray turns back); the first is ping {} beam {}",
        u.count, ping.ping, beam.beam
    ))
}

/// Several lines calibrated with one parameter vector, and each alone.
#[derive(Debug, Clone)]
pub struct JointCalibration {
    /// The joint estimate (all lines, one parameter vector, a surface per line).
    pub joint: Calibration,
    /// Each line calibrated alone (an error where a line cannot be).
    pub per_line: PerLine,
    /// Lines whose own estimate disagrees with the joint one: (line index,
    /// parameter, difference in units of the combined 1σ).
    pub inconsistent: Vec<(usize, Parameter, f64)>,
}

/// The joint estimate with a surface per line, and the lines as prepared
/// for it (the start of a site calibration).
pub(crate) fn joint_planes(
    surveys: &[Survey],
    config: &CalibrationConfig,
    progress: &mut dyn FnMut(ProgressEvent),
) -> Result<(Vec<PreparedLine>, Calibration), CalibrateError> {
    let (lines, motion) = prepare_lines(surveys, config, progress)?;
    let joint = planes_of(surveys, &lines, motion, config, progress)?;
    Ok((lines, joint))
}

/// The first part of [`joint_planes`]: the lines' motion checked and
/// their soundings selected and prepared.
pub(crate) fn prepare_lines(
    surveys: &[Survey],
    config: &CalibrationConfig,
    progress: &mut dyn FnMut(ProgressEvent),
) -> Result<(Vec<PreparedLine>, MotionSummary), CalibrateError> {
    config.check()?;
    if surveys.is_empty() {
        return Err(ConfigError::NoLine.into());
    }
    let motions: Vec<MotionSummary> = surveys.iter().map(summarize_motion).collect();
    let total = combine_motion(&motions);
    check_motion(&total, config)?;
    progress(ProgressEvent::Stage(Stage::PrepareLines));
    let mut lines = Vec::new();
    for (i, s) in surveys.iter().enumerate() {
        let line = prepare_line(s, config, surveys.len()).map_err(|e| Insufficient::Line {
            line: i + 1,
            error: Box::new(e),
        })?;
        lines.push(line);
    }
    Ok((lines, total))
}

/// The second part of [`joint_planes`]: the joint estimate of the `lines`
/// prepared from `surveys`, whose combined motion is `motion`.
pub(crate) fn planes_of(
    surveys: &[Survey],
    lines: &[PreparedLine],
    motion: MotionSummary,
    config: &CalibrationConfig,
    progress: &mut dyn FnMut(ProgressEvent),
) -> Result<Calibration, CalibrateError> {
    let full = Joint(lines.iter().map(|l| &l.full).collect());
    let global = Joint(lines.iter().map(|l| &l.global).collect());
    let coarse_parts: Vec<&FitnessEvaluator> = lines.iter().map(|l| l.coarse.as_ref().unwrap_or(&l.full)).collect();
    let any_coarse = lines.iter().any(|l| l.coarse.is_some());
    let coarse = Joint(coarse_parts);
    progress(ProgressEvent::Stage(Stage::Planes));
    let mut joint = solve(
        &full,
        &global,
        if any_coarse {
            Some(&coarse as &dyn Objective)
        } else {
            None
        },
        motion,
        config,
        progress,
    )?;
    for (i, (s, l)) in surveys.iter().zip(lines).enumerate() {
        if let Some(w) = unsolvable_warning(s, &l.full) {
            joint
                .warnings
                .push(Warning::new(WarningCode::Unsolvable, format!("line {}: {w}", i + 1)));
        }
    }
    Ok(joint)
}

/// Calibrates several lines jointly: one parameter vector shared by all
/// (the errors belong to the installation, not to a line), each line with
/// its own fitted surface. Also calibrates each line alone and names the
/// lines whose estimate differs from the joint one by more than 3 combined σ.
pub fn calibrate_joint(
    surveys: &[Survey],
    config: &CalibrationConfig,
    progress: &mut dyn FnMut(ProgressEvent),
) -> Result<JointCalibration, CalibrateError> {
    let (_, joint) = joint_planes(surveys, config, progress)?;
    progress(ProgressEvent::Stage(Stage::EachLineAlone));
    let (per_line, inconsistent) = per_line_checks(surveys, config, &joint);
    Ok(JointCalibration {
        joint,
        per_line,
        inconsistent,
    })
}

/// Each line's own calibration, or why it has none.
pub type PerLine = Vec<Result<Calibration, CalibrateError>>;

/// Each line calibrated alone (with its own plane or quadric), and the lines
/// whose estimate differs from `joint` by more than 3 combined σ: (line
/// index, parameter, difference in combined σ): each line prepared and
/// calibrated alone, then [`inconsistent_lines`].
pub fn per_line_checks(
    surveys: &[Survey],
    config: &CalibrationConfig,
    joint: &Calibration,
) -> (PerLine, Vec<(usize, Parameter, f64)>) {
    let per_line = each_line_alone(surveys, None, config);
    let inconsistent = inconsistent_lines(&per_line, config, joint);
    (per_line, inconsistent)
}

/// Each line calibrated alone (with its own plane or quadric; the wobble
/// errors of `config` only), each with its selected soundings from
/// `prepared` when given (prepared for the same wobble errors, as a site's
/// planes stage prepares them) instead of preparing them again.
pub(crate) fn each_line_alone(
    surveys: &[Survey],
    prepared: Option<&[&FitnessEvaluator]>,
    config: &CalibrationConfig,
) -> PerLine {
    // One line alone determines only the wobble errors.
    let config = &CalibrationConfig {
        solve: config.solve.wobble_part(),
        ..config.clone()
    };
    surveys
        .iter()
        .enumerate()
        .map(|(i, s)| {
            if config.solve.is_empty() {
                return Err(CalibrateError::NoWobbleOnOneLine);
            }
            match prepared.and_then(|p| p.get(i).copied()) {
                Some(full) => calibrate_prepared(s, full, config),
                None => calibrate(s, config, &mut |_| {}),
            }
        })
        .collect()
}

/// The lines of `per_line` whose estimate differs from `joint` by more than
/// 3 combined σ in a wobble error of `config`: (line index, parameter,
/// difference in combined σ).
pub fn inconsistent_lines(
    per_line: &PerLine,
    config: &CalibrationConfig,
    joint: &Calibration,
) -> Vec<(usize, Parameter, f64)> {
    let wobble = config.solve.wobble_part();
    let mut inconsistent = Vec::new();
    let joint_values = joint.parameters.to_all_array();
    for (i, line) in per_line.iter().enumerate() {
        let Ok(line) = line else { continue };
        let values = line.parameters.to_all_array();
        for p in wobble.members() {
            let k = p.index();
            if let (Some(a), Some(b)) = (line.sigma[k], joint.sigma[k]) {
                let z = (values[k] - joint_values[k]) / (a * a + b * b).sqrt();
                if z.abs() > 3.0 {
                    inconsistent.push((i, p, z));
                }
            }
        }
    }
    inconsistent
}

fn combine_motion(m: &[MotionSummary]) -> MotionSummary {
    let pings: usize = m.iter().map(|x| x.pings).sum();
    let w = |f: fn(&MotionSummary) -> f64| {
        (m.iter().map(|x| x.pings as f64 * f(x).powi(2)).sum::<f64>() / pings.max(1) as f64).sqrt()
    };
    MotionSummary {
        pings,
        duration_s: m.iter().map(|x| x.duration_s).sum(),
        roll_std_deg: w(|x| x.roll_std_deg),
        pitch_std_deg: w(|x| x.pitch_std_deg),
        roll_rate_rms_deg_s: w(|x| x.roll_rate_rms_deg_s),
    }
}

fn solve(
    full: &dyn Objective,
    global: &dyn Objective,
    coarse: Option<&dyn Objective>,
    motion: MotionSummary,
    config: &CalibrationConfig,
    progress: &mut dyn FnMut(ProgressEvent),
) -> Result<Calibration, CalibrateError> {
    let rms_before_m = if config.start == ErrorParameters::NONE {
        full.rms_uncorrected_m()
    } else {
        full.rms_m(&config.start)
    };
    let set = config.solve;
    let mut evaluations = 1;
    let mut global_best = None;
    let mut best = config.start;
    if config.method != GlobalMethod::None {
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        let problem = Search {
            objective: global,
            set,
            start: config.start,
            bounds: config.bounds.for_set(&set),
        };
        let termination = Termination::new(config.generations).with_stall(20, 1e-7);
        let mut observer = Forward {
            of: config.generations,
            sink: progress,
        };
        let result: SearchResult = match config.method {
            GlobalMethod::De => {
                // 20 members suffice to find the basin (the refinement does the
                // rest): measured with `cargo xtask measure budget` from far starts.
                let de = DifferentialEvolution::default().with_population_size(config.population.unwrap_or(20));
                de.minimize(&problem, &mut rng, &termination, &mut observer)?
            }
            GlobalMethod::Ga => {
                let ga = match config.population {
                    Some(p) => GeneticAlgorithm::default().with_population_size(p),
                    None => GeneticAlgorithm::default(),
                };
                ga.minimize(&problem, &mut rng, &termination, &mut observer)?
            }
            GlobalMethod::None => unreachable!("handled above"),
        };
        evaluations += result.evaluations;
        best = set.expand(&result.best_x, &config.start);
        global_best = Some(best);
    }
    let mut sigma = [None; PARAMETER_COUNT];
    let mut correlation = None;
    let mut rms_after_m = if config.refine { f64::NAN } else { full.rms_m(&best) };
    if config.refine {
        let mut sink = |iteration, rms_m| progress(ProgressEvent::Refine { iteration, rms_m });
        if let Some(coarse) = coarse {
            if let Some(r) = refine(coarse, &set, &best, &config.bounds, &mut sink) {
                evaluations += r.evaluations;
                best = r.parameters;
            }
        }
        let refined = refine(full, &set, &best, &config.bounds, &mut sink).ok_or(RefinementError::NoSolution)?;
        evaluations += refined.evaluations;
        best = refined.parameters;
        rms_after_m = refined.rms_m;
        if let Some(s) = &refined.sigma {
            for (p, v) in set.members().iter().zip(s) {
                sigma[p.index()] = Some(*v);
            }
        }
        correlation = refined.correlation;
    }
    let warnings = warnings(&set, &best, &sigma, correlation.as_deref(), &config.bounds, &motion);
    Ok(Calibration {
        parameters: best,
        solved: set,
        sigma,
        correlation,
        rms_before_m,
        rms_after_m,
        soundings_used: full.soundings(),
        evaluations,
        global_best,
        motion,
        warnings,
        relief: None,
        method: config.method,
    })
}

pub(crate) fn warnings(
    set: &ParameterSet,
    best: &ErrorParameters,
    sigma: &[Option<f64>; PARAMETER_COUNT],
    correlation: Option<&[Vec<f64>]>,
    bounds: &Bounds,
    motion: &MotionSummary,
) -> Vec<Warning> {
    let mut out = Vec::new();
    let values = best.to_all_array();
    for p in set.members() {
        let (lo, hi) = bounds.of(p);
        let v = values[p.index()];
        if bounds.on_bound(p, v) {
            out.push(Warning::new(
                WarningCode::OnBound,
                format!(
                    "{} ended on its bound ({:.4} {}): widen the bounds or check the data",
                    p.cli_name(),
                    p.to_display(v),
                    p.display_unit()
                ),
            ));
        }
        if let Some(s) = sigma[p.index()] {
            if s > 0.05 * (hi - lo) {
                out.push(Warning::new(
                    WarningCode::PoorlyDetermined,
                    format!(
                        "{} is poorly determined (1σ = {:.4} {})",
                        p.cli_name(),
                        p.to_display(s),
                        p.display_unit()
                    ),
                ));
            }
        }
    }
    if motion.pitch_std_deg < 0.3 {
        for p in [Parameter::YawMisalignment, Parameter::LeverArmX] {
            if set.contains(p) {
                out.push(Warning::new(
                    WarningCode::NeedsPitch,
                    format!(
                        "{} needs pitch to be observable; pitch standard deviation is only {:.2}°",
                        p.cli_name(),
                        motion.pitch_std_deg
                    ),
                ));
            }
        }
    }
    if motion.roll_std_deg < 1.0 {
        for p in [Parameter::RollScale, Parameter::LeverArmY, Parameter::Latency] {
            if set.contains(p) {
                out.push(Warning::new(
                    WarningCode::NeedsRoll,
                    format!(
                        "{} needs roll to be observable; roll standard deviation is only {:.2}°",
                        p.cli_name(),
                        motion.roll_std_deg
                    ),
                ));
            }
        }
    }
    if let Some(c) = correlation {
        let members = set.members();
        for i in 0..members.len() {
            for j in 0..i {
                if c[i][j].abs() > 0.95 {
                    out.push(Warning::new(WarningCode::Correlated, format!(
                        "{} and {} are strongly correlated ({:+.3}): they trade off against each other with this motion",
                        members[i].cli_name(),
                        members[j].cli_name(),
                        c[i][j]
                    )));
                }
            }
        }
    }
    out
}
