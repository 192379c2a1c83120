//! Building a [`ReportInput`] from a survey and keyed soundings.

use crate::{ReportError, ReportInput};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use wobble_survey::Survey;

/// A georeferenced sounding with its ping and beam numbers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KeyedSounding {
    /// Ping number.
    pub ping: u64,
    /// Beam number.
    pub beam: u32,
    /// North, m.
    pub north_m: f64,
    /// East, m.
    pub east_m: f64,
    /// Depth, m, positive down.
    pub depth_m: f64,
}

/// Half-width of the central difference of the roll rate, s.
pub const ROLL_RATE_HALF_WINDOW_S: f64 = 0.05;

/// Roll rate of the recorded attitude at `time_s`, °/s: a central
/// difference over ±[`ROLL_RATE_HALF_WINDOW_S`] (shortened at the ends of
/// the record); NaN outside it.
pub fn roll_rate_deg_s(survey: &Survey, time_s: f64) -> f64 {
    let att = survey.attitude();
    let (a, b) = att.span_s();
    let t0 = (time_s - ROLL_RATE_HALF_WINDOW_S).max(a);
    let t1 = (time_s + ROLL_RATE_HALF_WINDOW_S).min(b);
    if !(t1 > t0) {
        return f64::NAN;
    }
    match (att.sample_at(t0), att.sample_at(t1)) {
        (Ok(s0), Ok(s1)) => (s1.roll_rad - s0.roll_rad).to_degrees() / (t1 - t0),
        _ => f64::NAN,
    }
}

/// Mean line direction, rad from north: the bearing from the reference
/// point's position at the first ping to that at the last (the mean
/// recorded heading if they are less than 1 m apart).
pub fn line_heading_rad(survey: &Survey) -> f64 {
    let pings = survey.pings();
    let time = |p: usize| pings.get(p).and_then(|p| p.beams.first().map(|b| p.tx_time_s(b)));
    let nav = survey.navigation();
    if let (Some(t0), Some(t1)) = (time(0), time(pings.len().saturating_sub(1))) {
        if let (Some(a), Some(b)) = (nav.position_at(t0), nav.position_at(t1)) {
            let (dn, de) = (b.0 - a.0, b.1 - a.1);
            if dn.hypot(de) >= 1.0 {
                return de.atan2(dn);
            }
        }
    }
    let h = survey.attitude().heading_rad();
    let (s, c) = h.iter().fold((0.0, 0.0), |(s, c), v| (s + v.sin(), c + v.cos()));
    s.atan2(c)
}

impl ReportInput {
    /// The per-sounding part of a report from a survey: pairs `before` and
    /// `after` by (ping, beam) (soundings missing from either are left out,
    /// `before`'s order kept), and takes each sounding's beam angle (rx
    /// steering) and roll rate at transmit from the survey, the line
    /// direction from its navigation, and the anchor of its local frame.
    /// `truth_depth_m`, when given, holds the true depth of every beam of
    /// the survey in ping and beam order (as
    /// `wobble_sim::Simulation::true_soundings`). The parameter table, RMS,
    /// warnings and command line are left empty (see
    /// [`ReportInput::set_calibration`]).
    pub fn from_survey(
        survey: &Survey,
        before: &[KeyedSounding],
        after: &[KeyedSounding],
        truth_depth_m: Option<&[f64]>,
    ) -> Result<Self, ReportError> {
        let mut beams = HashMap::new();
        let mut flat = 0usize;
        for p in survey.pings() {
            for b in &p.beams {
                beams.insert((p.ping, b.beam), (flat, p.record(b)));
                flat += 1;
            }
        }
        if let Some(t) = truth_depth_m {
            if t.len() != flat {
                return Err(ReportError::Input(format!(
                    "{} true depths for a survey of {flat} beams",
                    t.len()
                )));
            }
        }
        let after_by_key: HashMap<(u64, u32), &KeyedSounding> = after.iter().map(|s| ((s.ping, s.beam), s)).collect();
        let mut input = ReportInput {
            heading_rad: line_heading_rad(survey),
            origin_deg: survey.origin().map(|f| {
                let (lat, lon) = f.origin_deg();
                [lat, lon]
            }),
            rms_before_m: f64::NAN,
            rms_after_m: f64::NAN,
            ..ReportInput::default()
        };
        let mut truth = Vec::new();
        let mut rate_cache: HashMap<u64, f64> = HashMap::new();
        for b in before {
            let (Some(a), Some((index, beam))) = (after_by_key.get(&(b.ping, b.beam)), beams.get(&(b.ping, b.beam)))
            else {
                continue;
            };
            input.before.push([b.north_m, b.east_m, b.depth_m]);
            input.after.push([a.north_m, a.east_m, a.depth_m]);
            input.ping.push(b.ping);
            input.beam_angle_deg.push(beam.rx_steer_rad.to_degrees());
            let key = beam.tx_time_s.to_bits();
            let rate = *rate_cache
                .entry(key)
                .or_insert_with(|| roll_rate_deg_s(survey, beam.tx_time_s));
            input.roll_rate_deg_s.push(rate);
            if let Some(t) = truth_depth_m {
                truth.push(t[*index]);
            }
        }
        if truth_depth_m.is_some() {
            input.truth_depth_m = Some(truth);
        }
        Ok(input)
    }
}
