//! Can this survey support a calibration? Motion statistics and the checks
//! built on them.

use crate::config::CalibrationConfig;
use crate::error::Insufficient;
use serde::{Deserialize, Serialize};
use wobble_survey::Survey;

/// Motion statistics over the pinged part of a survey.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MotionSummary {
    /// Pings.
    pub pings: usize,
    /// Time from first to last ping, s.
    pub duration_s: f64,
    /// Standard deviation of roll, degrees.
    pub roll_std_deg: f64,
    /// Standard deviation of pitch, degrees.
    pub pitch_std_deg: f64,
    /// RMS roll rate, degrees per second.
    pub roll_rate_rms_deg_s: f64,
}

/// Summarises the recorded motion between the first and last ping.
pub fn summarize_motion(survey: &Survey) -> MotionSummary {
    let pings = survey.pings();
    let times: Vec<f64> = pings
        .iter()
        .filter_map(|p| p.beams.first().map(|b| p.tx_time_s(b)))
        .collect();
    let (t0, t1) = match (times.first(), times.last()) {
        (Some(a), Some(b)) => (*a, *b),
        _ => (0.0, 0.0),
    };
    let att = survey.attitude();
    let t = att.times_s();
    let idx: Vec<usize> = (0..t.len()).filter(|&i| t[i] >= t0 && t[i] <= t1).collect();
    let std = |x: &[f64]| {
        let n = idx.len().max(1) as f64;
        let m = idx.iter().map(|&i| x[i]).sum::<f64>() / n;
        (idx.iter().map(|&i| (x[i] - m).powi(2)).sum::<f64>() / n).sqrt()
    };
    let roll = att.roll_rad();
    let mut rate2 = 0.0;
    let mut n_rate = 0usize;
    for w in idx.windows(2) {
        let (a, b) = (w[0], w[1]);
        let dt = t[b] - t[a];
        if dt > 0.0 {
            rate2 += ((roll[b] - roll[a]) / dt).powi(2);
            n_rate += 1;
        }
    }
    MotionSummary {
        pings: pings.len(),
        duration_s: t1 - t0,
        roll_std_deg: std(roll).to_degrees(),
        pitch_std_deg: std(att.pitch_rad()).to_degrees(),
        roll_rate_rms_deg_s: (rate2 / n_rate.max(1) as f64).sqrt().to_degrees(),
    }
}

/// Refuses motion that cannot show the wobble errors: fewer pings, a
/// shorter span or less roll than `config` accepts.
pub(crate) fn check_motion(motion: &MotionSummary, config: &CalibrationConfig) -> Result<(), Insufficient> {
    if motion.pings < config.min_pings {
        return Err(Insufficient::TooFewPings {
            pings: motion.pings,
            needed: config.min_pings,
        });
    }
    if motion.duration_s < config.min_duration_s {
        return Err(Insufficient::TooShort {
            duration_s: motion.duration_s,
            needed_s: config.min_duration_s,
        });
    }
    if motion.roll_std_deg < config.min_roll_std_deg {
        return Err(Insufficient::TooLittleRoll {
            roll_std_deg: motion.roll_std_deg,
            needed_deg: config.min_roll_std_deg,
        });
    }
    Ok(())
}
