//! Why a calibration fails: [`CalibrateError`] and the typed reasons it
//! carries, each with the sentence the user reads as its `Display`.

use crate::observability::LeftOut;
use crate::params::Parameter;
use thiserror::Error;
use wobble_fitness::FitnessError;
use wobble_fitness::seabed::SiteError;

/// Errors of a calibration.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CalibrateError {
    /// The data cannot support a calibration.
    #[error("cannot calibrate: {0}")]
    InsufficientData(Insufficient),
    /// The configuration is invalid.
    #[error("invalid calibration settings: {0}")]
    Config(ConfigError),
    /// One line alone can only determine the wobble errors, and none of
    /// them was asked for.
    #[error("no wobble error to solve on one line")]
    NoWobbleOnOneLine,
    /// The fitness could not be prepared.
    #[error(transparent)]
    Fitness(#[from] FitnessError),
    /// The search engine refused the problem.
    #[error(transparent)]
    Search(#[from] wobble_evolve::EvolveError),
    /// The refinement failed.
    #[error("least-squares refinement failed: {0}")]
    Refinement(RefinementError),
    /// A line of a site does not share enough seabed with the others.
    #[error(
        "line {line} shares only {:.0} % of its area with the other lines (at least {:.0} % is needed): a shared seabed surface needs lines over the same seabed",
        100.0 * fraction,
        100.0 * needed
    )]
    NoOverlap {
        /// The line (1-based).
        line: usize,
        /// Fraction of its area another line covers too.
        fraction: f64,
        /// Fraction needed.
        needed: f64,
    },
}

// Written out rather than `#[from]`: that would also make the reason the
// error's `source`, and a `{:#}` error chain (the CLI's and Python's) would
// then print the reason twice.
impl From<Insufficient> for CalibrateError {
    fn from(e: Insufficient) -> Self {
        Self::InsufficientData(e)
    }
}

impl From<ConfigError> for CalibrateError {
    fn from(e: ConfigError) -> Self {
        Self::Config(e)
    }
}

impl From<RefinementError> for CalibrateError {
    fn from(e: RefinementError) -> Self {
        Self::Refinement(e)
    }
}

/// Why the data cannot support a calibration.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum Insufficient {
    /// Fewer pings than the configuration's minimum.
    #[error("too few pings: {pings} (at least {needed} are needed, covering several roll periods)")]
    TooFewPings {
        /// Pings of the data.
        pings: usize,
        /// Fewest accepted.
        needed: usize,
    },
    /// The pings span less time than the configuration's minimum.
    #[error("the pings span only {duration_s:.1} s (at least {needed_s:.0} s, several roll periods, are needed)")]
    TooShort {
        /// Time the pings span, s.
        duration_s: f64,
        /// Shortest accepted, s.
        needed_s: f64,
    },
    /// Less roll than the configuration's minimum.
    #[error(
        "too little motion: roll standard deviation {roll_std_deg:.2}° (at least {needed_deg:.2}° is needed to see wobble)"
    )]
    TooLittleRoll {
        /// Roll standard deviation, degrees.
        roll_std_deg: f64,
        /// Smallest accepted, degrees.
        needed_deg: f64,
    },
    /// Too few soundings survived the selection.
    #[error("only {selected} soundings selected (at least {needed} are needed){}", flat_area_detail(.flat_area.as_ref()))]
    TooFewSoundings {
        /// Soundings selected.
        selected: usize,
        /// Fewest accepted.
        needed: usize,
        /// What the flat-area selection kept, when it ran.
        flat_area: Option<FlatAreaShortfall>,
    },
    /// One line of several cannot be calibrated.
    #[error("line {line}: {error}")]
    Line {
        /// The line (1-based).
        line: usize,
        /// Why (its whole message follows the line number).
        error: Box<CalibrateError>,
    },
    /// A shared seabed surface was asked for on a single line.
    #[error(
        "a seabed surface needs at least two lines over the same seabed: on one straight line the wobble \
         is itself a smooth field along the track, and a surface free enough to follow relief follows it too"
    )]
    OneLineSite,
    /// The lines of a site determine none of the parameters asked for.
    #[error("these lines determine none of the parameters asked for: {}", join(.left_out, "; "))]
    NothingObservable {
        /// Each parameter left out, and why.
        left_out: Vec<LeftOut>,
    },
    /// The split-half check supports none of the parameters of a line.
    #[error(
        "the line supports none of the parameters: the first and second half of the line, \
         calibrated alone, disagree by more than {limit_sigma} combined σ (or end on a search bound) \
         for {}",
        join(&.dropped.iter().map(|p| p.cli_name()).collect::<Vec<_>>(), ", ")
    )]
    NoneSupported {
        /// The split-half limit, combined σ.
        limit_sigma: f64,
        /// The parameters the halves disagree on, in the order dropped.
        dropped: Vec<Parameter>,
    },
}

/// What the flat-area selection kept when it left too few soundings.
#[derive(Debug, Clone, PartialEq)]
pub struct FlatAreaShortfall {
    /// Soundings it kept.
    pub soundings_kept: usize,
    /// Soundings before it.
    pub soundings_before: usize,
    /// Cells it kept.
    pub cells_kept: usize,
    /// Cells it examined.
    pub cells: usize,
    /// Cell size, m.
    pub cell_size_m: f64,
    /// Largest curvature a kept cell may have, per metre.
    pub max_curvature_per_m: f64,
}

impl std::fmt::Display for FlatAreaShortfall {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the flat-area selection kept {} of {} soundings ({} of {} cells of {:.1} m have a curvature of at most {} per metre); this seabed has too little flat area for it, so calibrate without it on the flattest stretch (--pings A:B) or on a flatter line",
            self.soundings_kept,
            self.soundings_before,
            self.cells_kept,
            self.cells,
            self.cell_size_m,
            self.max_curvature_per_m
        )
    }
}

/// The flat-area sentence after its separator, or nothing.
fn flat_area_detail(flat_area: Option<&FlatAreaShortfall>) -> String {
    flat_area.map_or_else(String::new, |f| format!(": {f}"))
}

/// The items' texts joined by `separator`.
fn join<T: std::fmt::Display>(items: &[T], separator: &str) -> String {
    items.iter().map(T::to_string).collect::<Vec<_>>().join(separator)
}

/// Invalid settings of a calibration.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// The set of parameters to solve is empty.
    #[error("no parameter to solve")]
    NothingToSolve,
    /// A solved parameter's bounds are not a finite interval.
    #[error("bounds of {} are not an interval", .0.cli_name())]
    BoundsNotInterval(Parameter),
    /// No line was given.
    #[error("no line to calibrate")]
    NoLine,
    /// A site calibration was given neither a ladder nor a smoothing length.
    #[error("no smoothing length to try")]
    NoSmoothingLength,
    /// The smoothing length given is not a positive length.
    #[error("the smoothing length must be a positive number of metres")]
    SmoothingNotPositive,
}

/// Why a least-squares refinement failed.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum RefinementError {
    /// The soundings' geometry fails near the candidate.
    #[error("the geometry has no solution near the candidate")]
    NoSolution,
    /// The shared seabed surface could not be built or evaluated.
    #[error("seabed surface: {0}")]
    SeabedSurface(SiteError),
    /// The seabed surface fit gave no hat matrix traces.
    #[error("seabed surface: no hat matrix traces")]
    NoHatTraces,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The CLI's and Python's tests, and scripts, match on these sentences.
    #[test]
    fn messages_keep_their_text() {
        let cases: Vec<(CalibrateError, &str)> = vec![
            (
                Insufficient::TooFewPings { pings: 12, needed: 50 }.into(),
                "cannot calibrate: too few pings: 12 (at least 50 are needed, covering several roll periods)",
            ),
            (
                Insufficient::TooShort {
                    duration_s: 3.04,
                    needed_s: 15.0,
                }
                .into(),
                "cannot calibrate: the pings span only 3.0 s (at least 15 s, several roll periods, are needed)",
            ),
            (
                Insufficient::TooLittleRoll {
                    roll_std_deg: 0.123,
                    needed_deg: 0.5,
                }
                .into(),
                "cannot calibrate: too little motion: roll standard deviation 0.12° (at least 0.50° is needed to see wobble)",
            ),
            (
                Insufficient::TooFewSoundings {
                    selected: 150,
                    needed: 200,
                    flat_area: None,
                }
                .into(),
                "cannot calibrate: only 150 soundings selected (at least 200 are needed)",
            ),
            (
                Insufficient::TooFewSoundings {
                    selected: 150,
                    needed: 200,
                    flat_area: Some(FlatAreaShortfall {
                        soundings_kept: 150,
                        soundings_before: 9000,
                        cells_kept: 1,
                        cells: 40,
                        cell_size_m: 12.5,
                        max_curvature_per_m: 0.002,
                    }),
                }
                .into(),
                "cannot calibrate: only 150 soundings selected (at least 200 are needed): the flat-area selection kept 150 of 9000 soundings (1 of 40 cells of 12.5 m have a curvature of at most 0.002 per metre); this seabed has too little flat area for it, so calibrate without it on the flattest stretch (--pings A:B) or on a flatter line",
            ),
            (
                Insufficient::Line {
                    line: 2,
                    error: Box::new(
                        Insufficient::TooFewSoundings {
                            selected: 3,
                            needed: 200,
                            flat_area: None,
                        }
                        .into(),
                    ),
                }
                .into(),
                "cannot calibrate: line 2: cannot calibrate: only 3 soundings selected (at least 200 are needed)",
            ),
            (
                Insufficient::NoneSupported {
                    limit_sigma: 3.0,
                    dropped: vec![Parameter::Latency, Parameter::RollScale],
                }
                .into(),
                "cannot calibrate: the line supports none of the parameters: the first and second half of the line, calibrated alone, disagree by more than 3 combined σ (or end on a search bound) for latency, roll_scale",
            ),
            (
                ConfigError::BoundsNotInterval(Parameter::LeverArmY).into(),
                "invalid calibration settings: bounds of lever_arm_y are not an interval",
            ),
            (
                ConfigError::NothingToSolve.into(),
                "invalid calibration settings: no parameter to solve",
            ),
            (
                RefinementError::SeabedSurface(SiteError::OffGrid).into(),
                "least-squares refinement failed: seabed surface: a sounding left the seabed grid under the candidate",
            ),
            (
                RefinementError::NoSolution.into(),
                "least-squares refinement failed: the geometry has no solution near the candidate",
            ),
            (
                CalibrateError::NoWobbleOnOneLine,
                "no wobble error to solve on one line",
            ),
        ];
        for (error, text) in cases {
            assert_eq!(error.to_string(), text);
        }
    }
}
