//! The subsample a large site is refined on first, so that the whole
//! site's refinement starts near its minimum.

use super::SiteOptions;
use super::refinement::{Ending, refine_site};
use crate::calibrate::random_runs;
use crate::config::CalibrationConfig;
use crate::params::ParameterSet;
use crate::progress::{ProgressEvent, Stage};
use wobble_fitness::FitnessEvaluator;
use wobble_fitness::seabed::{SeabedSurfaceConfig, SiteLayout, SiteSurface};
use wobble_motion::ErrorParameters;
use wobble_survey::Survey;

/// One in this many soundings make the subsample.
const COARSE_FRACTION: usize = 4;

/// A subsample of a large site, on cells twice the size: its refinement
/// converges in the same few steps as the whole site's at a fraction of
/// their cost (positions, derivatives and sparse sums of a quarter of the
/// soundings; a factorisation of a quarter of the nodes), so that the
/// whole site starts within about its σ of its minimum and needs only the
/// last steps. The subsample's evaluators are made with the surveys (a
/// quarter of the lines' memory), its surface when used; the caller drops
/// the subsample before the whole site's work space, so that it adds
/// nothing to the peak memory.
pub(super) struct CoarseSite {
    /// Each line's subsample, prepared (empty once refined ahead).
    lines: Vec<FitnessEvaluator>,
    surface: SeabedSurfaceConfig,
    /// The refinement made ahead ([`Self::refine_ahead`]): its set, start,
    /// smoothing length and minimum.
    ahead: Option<(ParameterSet, ErrorParameters, f64, Option<ErrorParameters>)>,
}

impl CoarseSite {
    /// The subsample plan for a site of `soundings` on `cell_m` cells, or
    /// `None` for a site small enough to refine whole.
    pub(super) fn plan(
        surveys: &[Survey],
        lines: &[&FitnessEvaluator],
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
        let lines = lines
            .iter()
            .zip(surveys)
            .zip(&subsets)
            .map(|((line, survey), subset)| line.subset(survey, subset).ok())
            .collect::<Option<Vec<_>>>()?;
        Some(Self {
            lines,
            surface: SeabedSurfaceConfig {
                cell_m: Some(2.0 * cell_m),
                ..options.surface
            },
            ahead: None,
        })
    }

    /// [`Self::refine`] made now, while the site is still being prepared,
    /// for the one refinement the site will ask of it; the subsample is
    /// then released.
    pub(super) fn refine_ahead(
        &mut self,
        set: &ParameterSet,
        start: &ErrorParameters,
        smoothing_m: f64,
        config: &CalibrationConfig,
        progress: &mut dyn FnMut(ProgressEvent),
    ) {
        let minimum = self.refine(set, start, smoothing_m, config, progress);
        self.lines = Vec::new();
        self.ahead = Some((*set, *start, smoothing_m, minimum));
    }

    /// `set` refined on the subsample from `start` at `smoothing_m`, or
    /// `None` when the subsample cannot be refined (the whole site then
    /// starts from `start`); the refinement made ahead when it was this one.
    pub(super) fn refine(
        &self,
        set: &ParameterSet,
        start: &ErrorParameters,
        smoothing_m: f64,
        config: &CalibrationConfig,
        progress: &mut dyn FnMut(ProgressEvent),
    ) -> Option<ErrorParameters> {
        if let Some((s, from, length, minimum)) = &self.ahead {
            if s == set && from == start && *length == smoothing_m {
                return *minimum;
            }
        }
        if self.lines.is_empty() {
            return None;
        }
        progress(ProgressEvent::Stage(Stage::Subsample));
        // The subsample's positions held while its layout is made: the
        // whole site's peak comes later.
        let lines: Vec<&FitnessEvaluator> = self.lines.iter().collect();
        let layout = SiteLayout::new(&lines, start, &self.surface).ok()?;
        let surface = SiteSurface::on_layout(lines, layout).ok()?;
        refine_site(
            &surface,
            set,
            start,
            smoothing_m,
            None,
            Ending::Verified,
            config,
            progress,
        )
        .ok()
        .map(|r| r.parameters)
    }
}
