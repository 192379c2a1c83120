//! Vessel motion: sums of sinusoids for roll, pitch and heave, a slowly
//! varying heading, straight-line navigation.

use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// One sinusoid: `amplitude · sin(2π t / period + phase)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sinusoid {
    /// Amplitude (rad for angles, m for heave).
    pub amplitude: f64,
    /// Period, s.
    pub period_s: f64,
    /// Phase, rad.
    pub phase_rad: f64,
}

impl Sinusoid {
    fn at(&self, t: f64) -> f64 {
        self.amplitude * (TAU * t / self.period_s + self.phase_rad).sin()
    }
}

/// The true motion of the vessel's reference point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VesselMotion {
    /// Roll components (rad).
    pub roll: Vec<Sinusoid>,
    /// Pitch components (rad).
    pub pitch: Vec<Sinusoid>,
    /// Heave components (m, positive up).
    pub heave: Vec<Sinusoid>,
    /// Mean heading (= line direction), rad.
    pub heading_rad: f64,
    /// Slow heading wander (rad).
    pub heading_wander: Sinusoid,
    /// Speed over ground, m/s.
    pub speed_ms: f64,
    /// (north, east) of the reference point at t = 0, m. Left out of the
    /// JSON form at the origin (the default), so that a line that starts
    /// there has the `truth.json` of a motion without a start.
    #[serde(default, skip_serializing_if = "at_origin")]
    pub start_m: (f64, f64),
}

fn at_origin(point: &(f64, f64)) -> bool {
    *point == (0.0, 0.0)
}

impl VesselMotion {
    /// Random motion of the paper's kind: roll 3–4° at 8–10 s plus a second
    /// component (~1° at 12–15 s), pitch 1–2° at 5–7 s, heave 0.2–0.4 m at
    /// 6–8 s, heading wandering ±1–2° over ~100 s.
    pub fn random<R: Rng + ?Sized>(rng: &mut R, heading_rad: f64, speed_ms: f64, motion_scale: f64) -> Self {
        let mut sine = |amp_lo: f64, amp_hi: f64, per_lo: f64, per_hi: f64| Sinusoid {
            amplitude: motion_scale * rng.random_range(amp_lo..amp_hi),
            period_s: rng.random_range(per_lo..per_hi),
            phase_rad: rng.random_range(0.0..TAU),
        };
        let d = |x: f64| x.to_radians();
        let roll = vec![sine(d(3.0), d(4.0), 8.0, 10.0), sine(d(0.7), d(1.2), 12.0, 15.0)];
        let pitch = vec![sine(d(1.0), d(2.0), 5.0, 7.0), sine(d(0.3), d(0.6), 9.0, 11.0)];
        let heave = vec![sine(0.2, 0.4, 6.0, 8.0), sine(0.05, 0.1, 10.0, 12.0)];
        let heading_wander = Sinusoid {
            amplitude: d(rng.random_range(1.0..2.0)),
            period_s: rng.random_range(80.0..120.0),
            phase_rad: rng.random_range(0.0..TAU),
        };
        Self {
            roll,
            pitch,
            heave,
            heading_rad,
            heading_wander,
            speed_ms,
            start_m: (0.0, 0.0),
        }
    }
    /// Roll at `t`, rad.
    pub fn roll_at(&self, t: f64) -> f64 {
        self.roll.iter().map(|s| s.at(t)).sum()
    }
    /// Pitch at `t`, rad.
    pub fn pitch_at(&self, t: f64) -> f64 {
        self.pitch.iter().map(|s| s.at(t)).sum()
    }
    /// Heave at `t`, m, positive up.
    pub fn heave_at(&self, t: f64) -> f64 {
        self.heave.iter().map(|s| s.at(t)).sum()
    }
    /// Heading at `t`, rad.
    pub fn heading_at(&self, t: f64) -> f64 {
        self.heading_rad + self.heading_wander.at(t)
    }
    /// (north, east) of the reference point at `t`, m: a straight line
    /// along the mean heading through `start_m` at t = 0.
    pub fn position_at(&self, t: f64) -> (f64, f64) {
        let s = self.speed_ms * t;
        (
            self.start_m.0 + s * self.heading_rad.cos(),
            self.start_m.1 + s * self.heading_rad.sin(),
        )
    }
}
