//! What a calibration reports while it runs: the global search's
//! generations, the refinement's iterations and the stages of a site, for
//! progress bars and for measuring where the time goes.

use std::fmt;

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
    /// A stage of a joint or site calibration began (the previous one
    /// ended).
    Stage(Stage),
}

/// The stages of a joint or site calibration, in the order they run (some
/// run only for some sites).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Stage {
    /// Each line's soundings selected and prepared.
    PrepareLines,
    /// The joint estimate with a plane per line (global search and
    /// refinement).
    Planes,
    /// The shared surface's grid, the lines' overlap and the subsample.
    Layout,
    /// Each line calibrated alone, for the per-line checks.
    EachLineAlone,
    /// What the lines can determine, from the information at the start.
    Observability,
    /// The refinement on the subsample of a large site.
    Subsample,
    /// The smoothing-length ladder.
    Ladder,
    /// The refinement of the whole site.
    WholeSite,
    /// The smoothing check of the solution.
    SmoothingCheck,
    /// The noise check of the solution.
    NoiseCheck,
    /// σ, the RMS before correction and the relief found.
    Summary,
}

impl Stage {
    /// What the stage does, for a progress bar.
    pub fn describe(self) -> &'static str {
        match self {
            Stage::PrepareLines => "selecting and preparing each line's soundings",
            Stage::Planes => "a plane per line first",
            Stage::Layout => "laying out the shared seabed surface",
            Stage::EachLineAlone => "each line alone (the per-line checks)",
            Stage::Observability => "what the lines can determine",
            Stage::Subsample => "refining on a subsample of the site",
            Stage::Ladder => "choosing the smoothing length",
            Stage::WholeSite => "refining the whole site",
            Stage::SmoothingCheck => "checking what the smoothing sets",
            Stage::NoiseCheck => "checking what the range noise biases",
            Stage::Summary => "σ, the RMS before and the relief",
        }
    }
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.describe())
    }
}
