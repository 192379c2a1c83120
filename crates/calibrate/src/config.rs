//! The settings of a calibration: [`CalibrationConfig`], the global
//! search it runs ([`GlobalMethod`]), their defaults (what `wobble
//! calibrate` uses) and the check that they make sense.

use crate::error::ConfigError;
use crate::params::{Bounds, ParameterSet};
use serde::{Deserialize, Serialize};
use wobble_fitness::{SelectionConfig, SurfaceKind};
use wobble_motion::ErrorParameters;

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
    /// After a single-line calibration, compare the residuals about the
    /// fitted surface with the noise about a flexible seabed surface, and
    /// warn when the seabed has relief (see [`crate::Relief`]).
    pub relief_check: bool,
}

impl Default for CalibrationConfig {
    fn default() -> Self {
        Self {
            solve: ParameterSet::wobble(),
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
            relief_check: true,
        }
    }
}

impl CalibrationConfig {
    /// Refuses settings no calibration can run with: nothing to solve, or
    /// a solved parameter whose bounds are not a finite interval.
    pub(crate) fn check(&self) -> Result<(), ConfigError> {
        if self.solve.is_empty() {
            return Err(ConfigError::NothingToSolve);
        }
        for p in self.solve.members() {
            let (lo, hi) = self.bounds.of(p);
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(ConfigError::BoundsNotInterval(p));
            }
        }
        Ok(())
    }
}
