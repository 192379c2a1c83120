//! Preparation: the selected soundings of a survey as a structure of arrays
//! (one entry per sounding, what the hot loop reads), their transmit events
//! (ping and sector, with the navigation at transmit) and the navigation
//! record, all computed once and independent of the candidate.

use super::{FitnessError, FitnessEvaluator};
use crate::attitude_table::AttitudeTable;
use crate::profile_lanes::Layers;
use crate::soundings::{SoundingIndex, SoundingRuns};
use crate::surface::SurfaceKind;
use glam::DVec3;
use rayon::prelude::*;
use wobble_survey::Survey;

/// Owned ray model.
#[derive(Debug, Clone)]
pub(super) enum Rays {
    /// Straight rays; the speed at the arrays.
    Straight(f64),
    /// The profile's layers, the speed at the arrays, the ray origin.
    Profile(Box<Layers>, f64, wobble_beam::RayOrigin),
}

/// The interval `i` (≤ len − 2) with `times[i] ≤ t < times[i + 1]`, as
/// `partition_point(|x| x <= t) − 1` clamped, found by walking from `hint`
/// (updated). `times` has at least two entries and `t` lies in its span.
#[inline]
fn walk_interval(times: &[f64], t: f64, hint: &mut usize) -> usize {
    let last = times.len() - 2;
    let mut i = (*hint).min(last);
    while i < last && times[i + 1] <= t {
        i += 1;
    }
    while i > 0 && times[i] > t {
        i -= 1;
    }
    *hint = i;
    i
}

/// A transmit event (ping and sector) and what is needed of the navigation
/// at and after it.
#[derive(Debug, Clone, Copy)]
pub(super) struct Event {
    pub(super) time_s: f64,
    /// Reference point at transmit, m.
    pub(super) north_m: f64,
    pub(super) east_m: f64,
    /// Velocity of the navigation interval holding the transmit time, and
    /// that interval's end: a receive time inside it is at
    /// `north + v·elapsed` without a walk.
    pub(super) v_north_ms: f64,
    pub(super) v_east_ms: f64,
    pub(super) nav_end_s: f64,
    /// Navigation and attitude intervals holding the transmit time.
    pub(super) nav_index: u32,
    pub(super) attitude_index: u32,
    /// Which of [`FitnessEvaluator::tx_lever_offsets_m`] this event's
    /// sector leaves from.
    pub(super) tx_lever: u32,
}

impl Event {
    /// Where the walk to a sounding's receive-time attitude interval
    /// starts: this event's interval plus the sounding's stored step.
    #[inline(always)]
    pub(super) fn rx_attitude_hint(&self, step: u16) -> u32 {
        self.attitude_index + u32::from(step)
    }
}

impl FitnessEvaluator {
    /// Prepares `soundings` of `survey` (see
    /// [`FitnessEvaluator::from_soundings`]) with a given attitude table,
    /// then conditions them.
    pub(super) fn build(
        survey: &Survey,
        soundings: Vec<SoundingIndex>,
        surface: SurfaceKind,
        latency_margin_s: f64,
        attitude: std::sync::Arc<AttitudeTable>,
    ) -> Result<Self, FitnessError> {
        let n = soundings.len();
        let selection: SoundingRuns = soundings.into_iter().collect();
        let att = survey.attitude();
        let inst = survey.installation();
        let (a0, a1) = att.span_s();
        let margin = latency_margin_s.abs();
        let nav = survey.navigation();
        let mut me = Self {
            attitude,
            lever_tx: inst.lever_arm_tx_m,
            tx_lever_offsets_m: vec![DVec3::ZERO],
            events_by_lever: Vec::new(),
            lever_rx: inst.lever_arm_rx_m,
            tx_axis_vessel: inst.mount_tx.r_vessel_from_array().apply(DVec3::X),
            rx_axis_vessel: inst.mount_rx.r_vessel_from_array().apply(DVec3::Y),
            ref_below_waterline_m: inst.ref_below_waterline_m,
            rays: match survey.svp() {
                Some(p) => Rays::Profile(Box::new(Layers::new(p)), inst.sound_speed_ms, inst.ray_origin),
                None => Rays::Straight(inst.sound_speed_ms),
            },
            events: Vec::new(),
            nav_time: nav.samples().iter().map(|s| s.time_s).collect(),
            nav_north: nav.samples().iter().map(|s| s.north_m).collect(),
            nav_east: nav.samples().iter().map(|s| s.east_m).collect(),
            s_event: Vec::new(),
            s_rx_step: Vec::new(),
            s_sin_tx: Vec::new(),
            s_sin_rx: Vec::new(),
            s_twtt: Vec::new(),
            soundings: SoundingRuns::new(),
            surface,
            centre_n: 0.0,
            centre_e: 0.0,
            inv_scale: 1.0,
            reference_coefficients: [0.0; 6],
            latency_margin_s: margin,
            rms_uncorrected_m: f64::INFINITY,
            unsolvable: None,
        };
        for v in [&mut me.s_sin_tx, &mut me.s_sin_rx, &mut me.s_twtt] {
            v.reserve_exact(n);
        }
        me.s_event.reserve_exact(n);
        me.s_rx_step.reserve_exact(n);
        let mut last_event: Option<(u32, u64, u32)> = None; // (ping, tx time bits, lever)
        let sector_offsets = &inst.tx_sector_offsets;
        let mut sectors_of: Option<(u32, u16)> = None; // (ping, its sector count)
        let (n0, n1) = nav.span_s();
        let att_times = att.times_s();
        let (mut att_hint_tx, mut att_hint_rx, mut nav_hint) = (0, 0, 0);
        for s in selection.iter() {
            let Some(ping) = survey.pings().get(s.ping as usize) else {
                continue;
            };
            let Some(beam) = ping.beams.get(s.beam as usize) else {
                continue;
            };
            let (t_tx, t_rx) = (ping.tx_time_s(beam), ping.rx_time_s(beam));
            if !(t_tx - margin >= a0 && t_rx + margin <= a1) {
                continue;
            }
            // The same spans and intervals as `Navigation::position_at` and
            // `AttitudeSeries::locate`, found by walking from the previous
            // sounding's (soundings come in time order) instead of a binary
            // search per sounding.
            if !(t_tx >= n0 && t_tx <= n1 && t_rx >= n0 && t_rx <= n1) {
                continue;
            }
            let ti = walk_interval(att_times, t_tx, &mut att_hint_tx);
            let ri = walk_interval(att_times, t_rx, &mut att_hint_rx);
            let tx_lever = if sector_offsets.is_zero() {
                0
            } else {
                let sectors = match sectors_of {
                    Some((p, n)) if p == s.ping => n,
                    _ => {
                        let n = ping.sector_count();
                        sectors_of = Some((s.ping, n));
                        n
                    }
                };
                let offset = sector_offsets.offset_m(sectors, beam.sector);
                let found = me.tx_lever_offsets_m.iter().position(|o| *o == offset);
                found.unwrap_or_else(|| {
                    me.tx_lever_offsets_m.push(offset);
                    me.tx_lever_offsets_m.len() - 1
                }) as u32
            };
            let key = (s.ping, t_tx.to_bits(), tx_lever);
            if last_event != Some(key) {
                // A new transmit event (pings are contiguous in survey order).
                let ni = walk_interval(&me.nav_time, t_tx, &mut nav_hint);
                let (tn, te) = me.navigation_at(t_tx, ni as u32);
                let dt = me.nav_time[ni + 1] - me.nav_time[ni];
                me.events.push(Event {
                    time_s: t_tx,
                    north_m: tn,
                    east_m: te,
                    v_north_ms: (me.nav_north[ni + 1] - me.nav_north[ni]) / dt,
                    v_east_ms: (me.nav_east[ni + 1] - me.nav_east[ni]) / dt,
                    nav_end_s: me.nav_time[ni + 1],
                    nav_index: ni as u32,
                    attitude_index: ti as u32,
                    tx_lever,
                });
                last_event = Some(key);
            }
            me.s_event.push((me.events.len() - 1) as u32);
            let tx_index = me.events[me.events.len() - 1].attitude_index as usize;
            me.s_rx_step
                .push(u16::try_from(ri.saturating_sub(tx_index)).unwrap_or(u16::MAX));
            // (Radians for now; their sines are taken in parallel below.)
            me.s_sin_tx.push(beam.tx_steer_rad);
            me.s_sin_rx.push(beam.rx_steer_rad);
            me.s_twtt.push(beam.twtt_s);
            me.soundings.push(s);
        }
        drop(selection);
        if me.tx_lever_offsets_m.len() > 1 {
            me.events_by_lever = vec![Vec::new(); me.tx_lever_offsets_m.len()];
            for (e, event) in me.events.iter().enumerate() {
                me.events_by_lever[event.tx_lever as usize].push(e as u32);
            }
        }
        let needed = surface.terms() + 10;
        if me.soundings.len() < needed {
            return Err(FitnessError::TooFewSoundings {
                found: me.soundings.len(),
                needed,
            });
        }
        me.shrink_to_fit();
        me.s_sin_tx.par_iter_mut().for_each(|v| *v = v.sin());
        me.s_sin_rx.par_iter_mut().for_each(|v| *v = v.sin());
        me.condition(needed)?;
        Ok(me)
    }

    /// Removes the soundings at `sorted` (increasing positions).
    pub(super) fn remove_soundings(&mut self, sorted: &[usize]) {
        // Whether position `i` stays, asked for i = 0, 1, 2, … in turn.
        let survivors = || {
            let mut gone = sorted.iter().peekable();
            move |i: usize| {
                let removed = gone.peek() == Some(&&i);
                if removed {
                    gone.next();
                }
                !removed
            }
        };
        fn retain<T>(v: &mut Vec<T>, mut keep: impl FnMut(usize) -> bool) {
            let mut i = 0;
            v.retain(|_| {
                i += 1;
                keep(i - 1)
            });
            v.shrink_to_fit();
        }
        retain(&mut self.s_event, survivors());
        retain(&mut self.s_rx_step, survivors());
        retain(&mut self.s_sin_tx, survivors());
        retain(&mut self.s_sin_rx, survivors());
        retain(&mut self.s_twtt, survivors());
        let mut keep = survivors();
        self.soundings = std::mem::take(&mut self.soundings)
            .iter()
            .enumerate()
            .filter(|&(i, _)| keep(i))
            .map(|(_, s)| s)
            .collect();
    }

    /// Releases the arrays' spare capacity (they are only ever shortened
    /// from here on).
    fn shrink_to_fit(&mut self) {
        self.events.shrink_to_fit();
        self.s_event.shrink_to_fit();
        self.s_rx_step.shrink_to_fit();
        self.s_sin_tx.shrink_to_fit();
        self.s_sin_rx.shrink_to_fit();
        self.s_twtt.shrink_to_fit();
        self.soundings.shrink_to_fit();
    }

    /// Navigation at `time_s` (≥ the time of sample `hint`), the same
    /// interval and arithmetic as `Navigation::position_at`.
    #[inline(always)]
    pub(super) fn navigation_at(&self, time_s: f64, hint: u32) -> (f64, f64) {
        let t = &self.nav_time;
        let last = t.len() - 2;
        let mut i = (hint as usize).min(last);
        while i < last && t[i + 1] <= time_s {
            i += 1;
        }
        let w = (time_s - t[i]) / (t[i + 1] - t[i]);
        (
            self.nav_north[i] + w * (self.nav_north[i + 1] - self.nav_north[i]),
            self.nav_east[i] + w * (self.nav_east[i + 1] - self.nav_east[i]),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    proptest::proptest! {
        #[test]
        fn walking_finds_the_binary_search_interval(
            steps in proptest::collection::vec(0.001f64..1.0, 2..40),
            queries in proptest::collection::vec(0.0f64..1.0, 1..40),
        ) {
            let mut times = vec![10.0];
            for s in &steps {
                let next = times[times.len() - 1] + s;
                times.push(next);
            }
            let (t0, t1) = (times[0], times[times.len() - 1]);
            let mut hint = 0;
            for q in queries {
                let t = t0 + q * (t1 - t0);
                let expected = times.partition_point(|&x| x <= t).saturating_sub(1).min(times.len() - 2);
                proptest::prop_assert_eq!(walk_interval(&times, t, &mut hint), expected);
            }
        }
    }
}
