//! Applying a calibration: corrected soundings.

use serde::{Deserialize, Serialize};
use wobble_fitness::{FitnessEvaluator, SelectionConfig, SurfaceKind, select_soundings};
use wobble_motion::ErrorParameters;
use wobble_survey::Survey;

/// One corrected sounding.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CorrectedSounding {
    /// Ping number.
    pub ping: u64,
    /// Beam number.
    pub beam: u32,
    /// North, m.
    pub north_m: f64,
    /// East, m.
    pub east_m: f64,
    /// Depth below the static waterline, m.
    pub depth_m: f64,
}

/// Georeferences every sounding of `survey` with the calibration `params`
/// applied (interchange §3 inverted on the recorded data). Soundings whose
/// geometry has no solution, or whose times lie too near the ends of the
/// attitude record for the latency, are left out; their count is returned.
pub fn apply_calibration(survey: &Survey, params: &ErrorParameters) -> (Vec<CorrectedSounding>, usize) {
    let (all, _) = select_soundings(survey, &SelectionConfig::default());
    let margin = params.latency_s.abs() + 1e-3;
    let selected = all.len();
    let Ok(evaluator) = FitnessEvaluator::from_selection(survey, all, SurfaceKind::Plane, margin) else {
        return (Vec::new(), selected);
    };
    let positions = evaluator.positions(params);
    let mut out = Vec::with_capacity(positions.len());
    for (s, p) in evaluator.soundings().iter().zip(positions) {
        let Some(p) = p else { continue };
        let ping = &survey.pings()[s.ping as usize];
        out.push(CorrectedSounding {
            ping: ping.ping,
            beam: ping.beams[s.beam as usize].beam,
            north_m: p.x,
            east_m: p.y,
            depth_m: p.z,
        });
    }
    let skipped = selected - out.len();
    (out, skipped)
}
