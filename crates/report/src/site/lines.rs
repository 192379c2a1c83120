//! Each line of the site as the calibration saw it: its evaluator over the
//! calibration's selection and latency margin, and its soundings before and
//! after correction.

use super::{RecordedSettings, SiteLine};
use crate::ReportError;
use wobble_fitness::{FitnessEvaluator, SelectionConfig, SurfaceKind, select_soundings};
use wobble_motion::ErrorParameters;

/// The latency bound of `wobble calibrate`'s defaults, s.
const CALIBRATE_LATENCY_BOUND_S: f64 = 0.05;

pub(super) fn prepare(
    line: &SiteLine<'_>,
    index: usize,
    params: &ErrorParameters,
    recorded: &RecordedSettings,
) -> Result<FitnessEvaluator, ReportError> {
    // The soundings the calibration used: its recorded selection and
    // latency margin, or `wobble calibrate`'s defaults (the default
    // selection, less those whose transmit or receive time within the
    // latency bound, ±50 ms or the calibrated latency if larger, plus 1 ms
    // leaves the attitude record); so the surface is the calibration's.
    let margin = recorded
        .latency_margin_s
        .unwrap_or_else(|| params.latency_s.abs().max(CALIBRATE_LATENCY_BOUND_S) + 1e-3);
    let default_selection = SelectionConfig::default();
    let selection = recorded.selection.as_ref().unwrap_or(&default_selection);
    let (soundings, _) = select_soundings(line.survey, selection);
    FitnessEvaluator::from_selection(line.survey, soundings, SurfaceKind::Plane, margin)
        .map_err(|e| ReportError::Input(format!("line {} ({}): {e}", index + 1, line.name)))
}

/// What a line's own shaded relief shows: its soundings before and after
/// correction (those with a solution under both), with their ping numbers.
pub(super) fn line_soundings(
    line: &SiteLine<'_>,
    evaluator: &FitnessEvaluator,
    params: &ErrorParameters,
) -> (Vec<[f64; 3]>, Vec<[f64; 3]>, Vec<u64>) {
    let before = evaluator.positions(&ErrorParameters::NONE);
    let after = evaluator.positions(params);
    let pings = line.survey.pings();
    let mut out = (Vec::new(), Vec::new(), Vec::new());
    for ((s, b), a) in evaluator.soundings().iter().zip(before).zip(after) {
        if let (Some(b), Some(a), Some(p)) = (b, a, pings.get(s.ping as usize)) {
            out.0.push(b.to_array());
            out.1.push(a.to_array());
            out.2.push(p.ping);
        }
    }
    out
}
