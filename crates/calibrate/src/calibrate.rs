//! The calibration: global search, refinement, uncertainty, warnings.

use crate::feasibility::{MotionSummary, summarize_motion};
use crate::params::{Bounds, Parameter, ParameterSet};
use crate::refine::refine;
use rand::SeedableRng;
use rand::seq::index::sample;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use thiserror::Error;
use wobble_evolve::{
    DifferentialEvolution, GenerationReport, GeneticAlgorithm, Observer, Problem, SearchResult, Strategy, Termination,
};
use wobble_fitness::{FitnessError, FitnessEvaluator, SelectionConfig, SurfaceKind, select_soundings};
use wobble_motion::ErrorParameters;
use wobble_survey::{CalibrationDocument, ParameterUncertainties, ParameterValues, Survey};

/// Errors of a calibration.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum CalibrateError {
    /// The data cannot support a calibration.
    #[error("cannot calibrate: {0}")]
    InsufficientData(String),
    /// The configuration is invalid.
    #[error("invalid calibration settings: {0}")]
    Config(String),
    /// The fitness could not be prepared.
    #[error(transparent)]
    Fitness(#[from] FitnessError),
    /// The search engine refused the problem.
    #[error(transparent)]
    Search(#[from] wobble_evolve::EvolveError),
    /// The refinement failed.
    #[error("least-squares refinement failed: {0}")]
    Refinement(String),
}

/// Which global search to run before the refinement.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GlobalMethod {
    /// Differential evolution (default).
    De,
    /// The paper's real-coded GA (crossover 0.5, mutation 0.5, roulette).
    Ga,
    /// No global search: refine from `start` only.
    None,
}

impl std::str::FromStr for GlobalMethod {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "de" => Ok(Self::De),
            "ga" => Ok(Self::Ga),
            "none" | "local" => Ok(Self::None),
            other => Err(format!("unknown method `{other}` (expected de, ga or none)")),
        }
    }
}

/// Settings of a calibration. `Default` is what `wobble calibrate` uses.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationConfig {
    /// Parameters to solve (the others stay at `start`).
    pub solve: ParameterSet,
    /// Search bounds.
    pub bounds: Bounds,
    /// Global method.
    pub method: GlobalMethod,
    /// Seed of the global search and the subsample.
    pub seed: u64,
    /// Surface fitted in the fitness.
    pub surface: SurfaceKind,
    /// Which soundings to use.
    pub selection: SelectionConfig,
    /// Soundings in the global search's random subsample.
    pub global_soundings: usize,
    /// Generations of the global search.
    pub generations: usize,
    /// Population of the global search (`None`: 20 for DE, the paper's 50 for the GA).
    pub population: Option<usize>,
    /// Run the least-squares refinement.
    pub refine: bool,
    /// The refinement first converges on a random subsample of at most this
    /// many soundings, then finishes (and computes uncertainties) on all.
    pub refine_subsample: usize,
    /// Starting / fixed parameter values.
    pub start: ErrorParameters,
    /// Fewest pings accepted.
    pub min_pings: usize,
    /// Shortest pinged duration accepted, s.
    pub min_duration_s: f64,
    /// Smallest roll standard deviation accepted, degrees.
    pub min_roll_std_deg: f64,
}

impl Default for CalibrationConfig {
    fn default() -> Self {
        Self {
            solve: ParameterSet::all(),
            bounds: Bounds::default(),
            method: GlobalMethod::De,
            seed: 1,
            surface: SurfaceKind::Plane,
            selection: SelectionConfig::default(),
            global_soundings: 2000,
            generations: 40,
            population: None,
            refine: true,
            refine_subsample: 30_000,
            start: ErrorParameters::NONE,
            min_pings: 50,
            min_duration_s: 15.0,
            min_roll_std_deg: 0.5,
        }
    }
}

/// Progress of a calibration, for bars and logs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ProgressEvent {
    /// A generation of the global search finished.
    Global {
        /// Generation number (0 is the initial population).
        generation: usize,
        /// Generations planned.
        of: usize,
        /// Best RMS so far on the subsample, m.
        best_rms_m: f64,
    },
    /// An iteration of the refinement finished.
    Refine {
        /// Iteration.
        iteration: usize,
        /// RMS, m.
        rms_m: f64,
    },
}

/// The result of a calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The estimate.
    pub parameters: ErrorParameters,
    /// Which parameters were solved.
    pub solved: ParameterSet,
    /// 1σ per parameter (SI; `None` if not solved or not available).
    pub sigma: [Option<f64>; 5],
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
    pub warnings: Vec<String>,
    /// Method used.
    pub method: GlobalMethod,
}

struct Search<'a> {
    evaluator: &'a FitnessEvaluator,
    set: ParameterSet,
    start: ErrorParameters,
    bounds: Vec<(f64, f64)>,
}

impl Problem for Search<'_> {
    fn bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }
    fn cost(&self, x: &[f64]) -> f64 {
        self.evaluator.rms_m(&self.set.expand(x, &self.start))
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

/// Calibrates `survey`. `progress` receives events as the work goes on.
pub fn calibrate(
    survey: &Survey,
    config: &CalibrationConfig,
    progress: &mut dyn FnMut(ProgressEvent),
) -> Result<Calibration, CalibrateError> {
    if config.solve.is_empty() {
        return Err(CalibrateError::Config("no parameter to solve".into()));
    }
    for p in config.solve.members() {
        let (lo, hi) = config.bounds.of(p);
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(CalibrateError::Config(format!(
                "bounds of {} are not an interval",
                p.cli_name()
            )));
        }
    }
    let motion = summarize_motion(survey);
    if motion.pings < config.min_pings {
        return Err(CalibrateError::InsufficientData(format!(
            "too few pings: {} (at least {} are needed, covering several roll periods)",
            motion.pings, config.min_pings
        )));
    }
    if motion.duration_s < config.min_duration_s {
        return Err(CalibrateError::InsufficientData(format!(
            "the pings span only {:.1} s (at least {:.0} s, several roll periods, are needed)",
            motion.duration_s, config.min_duration_s
        )));
    }
    if motion.roll_std_deg < config.min_roll_std_deg {
        return Err(CalibrateError::InsufficientData(format!(
            "too little motion: roll standard deviation {:.2}° (at least {:.2}° is needed to see wobble)",
            motion.roll_std_deg, config.min_roll_std_deg
        )));
    }
    let latency_bounds = config.bounds.of(Parameter::Latency);
    let margin = if config.solve.contains(Parameter::Latency) {
        latency_bounds.0.abs().max(latency_bounds.1.abs())
    } else {
        config.start.latency_s.abs()
    } + 1e-3;
    let (selected, _) = select_soundings(survey, &config.selection);
    if selected.len() < 200 {
        return Err(CalibrateError::InsufficientData(format!(
            "only {} soundings selected (at least 200 are needed)",
            selected.len()
        )));
    }
    let full = FitnessEvaluator::from_soundings(survey, &selected, config.surface, margin)?;
    let rms_before_m = full.rms_m(&config.start);
    let set = config.solve;
    let mut evaluations = 1;
    let mut global_best = None;
    let mut best = config.start;
    if config.method != GlobalMethod::None {
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        let n = full.len();
        let subsample = if n > config.global_soundings && config.global_soundings > 0 {
            let mut idx = sample(&mut rng, n, config.global_soundings).into_vec();
            idx.sort_unstable();
            idx.into_iter().map(|i| full.soundings()[i]).collect()
        } else {
            full.soundings().to_vec()
        };
        let global = FitnessEvaluator::from_soundings(survey, &subsample, config.surface, margin)?;
        let problem = Search {
            evaluator: &global,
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
                // rest): measured with `examples/budget.rs` from far starts.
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
    let mut sigma = [None; 5];
    let mut correlation = None;
    let mut rms_after_m = if config.refine { f64::NAN } else { full.rms_m(&best) };
    if config.refine {
        let mut sink = |iteration, rms_m| progress(ProgressEvent::Refine { iteration, rms_m });
        if full.len() > 2 * config.refine_subsample && config.refine_subsample > 0 {
            let mut rng = ChaCha8Rng::seed_from_u64(config.seed ^ 0x5eed);
            let mut idx = sample(&mut rng, full.len(), config.refine_subsample).into_vec();
            idx.sort_unstable();
            let subset: Vec<_> = idx.into_iter().map(|i| full.soundings()[i]).collect();
            let coarse = FitnessEvaluator::from_soundings(survey, &subset, config.surface, margin)?;
            if let Some(r) = refine(&coarse, &set, &best, &config.bounds, &mut sink) {
                evaluations += r.evaluations;
                best = r.parameters;
            }
        }
        let refined = refine(&full, &set, &best, &config.bounds, &mut sink)
            .ok_or_else(|| CalibrateError::Refinement("the geometry has no solution near the candidate".into()))?;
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
        soundings_used: full.len(),
        evaluations,
        global_best,
        motion,
        warnings,
        method: config.method,
    })
}

fn warnings(
    set: &ParameterSet,
    best: &ErrorParameters,
    sigma: &[Option<f64>; 5],
    correlation: Option<&[Vec<f64>]>,
    bounds: &Bounds,
    motion: &MotionSummary,
) -> Vec<String> {
    let mut out = Vec::new();
    let values = best.to_array();
    for p in set.members() {
        let (lo, hi) = bounds.of(p);
        let v = values[p.index()];
        let tol = 1e-3 * (hi - lo);
        if v - lo < tol || hi - v < tol {
            out.push(format!(
                "{} ended on its bound ({:.4} {}): widen the bounds or check the data",
                p.cli_name(),
                p.to_display(v),
                p.display_unit()
            ));
        }
        if let Some(s) = sigma[p.index()] {
            if s > 0.05 * (hi - lo) {
                out.push(format!(
                    "{} is poorly determined (1σ = {:.4} {})",
                    p.cli_name(),
                    p.to_display(s),
                    p.display_unit()
                ));
            }
        }
    }
    if motion.pitch_std_deg < 0.3 {
        for p in [Parameter::YawMisalignment, Parameter::LeverArmX] {
            if set.contains(p) {
                out.push(format!(
                    "{} needs pitch to be observable; pitch standard deviation is only {:.2}°",
                    p.cli_name(),
                    motion.pitch_std_deg
                ));
            }
        }
    }
    if motion.roll_std_deg < 1.0 {
        for p in [Parameter::RollScale, Parameter::LeverArmY, Parameter::Latency] {
            if set.contains(p) {
                out.push(format!(
                    "{} needs roll to be observable; roll standard deviation is only {:.2}°",
                    p.cli_name(),
                    motion.roll_std_deg
                ));
            }
        }
    }
    if let Some(c) = correlation {
        let members = set.members();
        for i in 0..members.len() {
            for j in 0..i {
                if c[i][j].abs() > 0.95 {
                    out.push(format!(
                        "{} and {} are strongly correlated ({:+.3}): they trade off against each other with this motion",
                        members[i].cli_name(),
                        members[j].cli_name(),
                        c[i][j]
                    ));
                }
            }
        }
    }
    out
}

impl Calibration {
    /// The `calibration.json` document (interchange §5) with wobble's extra
    /// fields (solved set, correlation, warnings, method, motion).
    pub fn to_document(&self) -> CalibrationDocument {
        let to_file = |p: Parameter, v: Option<f64>| match p {
            Parameter::YawMisalignment => v.map(f64::to_degrees),
            _ => v,
        };
        let s = &self.sigma;
        let mut extra = serde_json::Map::new();
        extra.insert(
            "solved".into(),
            self.solved
                .members()
                .iter()
                .map(|p| p.file_key())
                .collect::<Vec<_>>()
                .into(),
        );
        if let Some(c) = &self.correlation {
            extra.insert("correlation".into(), serde_json::to_value(c).unwrap_or_default());
        }
        extra.insert("warnings".into(), self.warnings.clone().into());
        extra.insert("method".into(), serde_json::to_value(self.method).unwrap_or_default());
        extra.insert("motion".into(), serde_json::to_value(self.motion).unwrap_or_default());
        CalibrationDocument {
            format: "wobble-calibration/1".into(),
            parameters: ParameterValues::from(self.parameters),
            uncertainty_1sigma: ParameterUncertainties {
                latency_s: to_file(Parameter::Latency, s[0]),
                roll_scale: to_file(Parameter::RollScale, s[1]),
                yaw_misalignment_deg: to_file(Parameter::YawMisalignment, s[2]),
                lever_arm_error_x_m: to_file(Parameter::LeverArmX, s[3]),
                lever_arm_error_y_m: to_file(Parameter::LeverArmY, s[4]),
            },
            rms_before_m: self.rms_before_m,
            rms_after_m: self.rms_after_m,
            soundings_used: self.soundings_used,
            evaluations: self.evaluations,
            extra,
        }
    }
}
