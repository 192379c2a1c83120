//! The forward geometry of §4 for one ping: the arrays' poses at transmit
//! and receive time, each beam's straight or profile ray to the seabed, and
//! the beams the arrays can form.

use crate::SimError;
use crate::intersect::intersect_straight;
use crate::seabed::SeabedDepth;
use crate::sonar::SonarModel;
use glam::DVec3;
use wobble_beam::{SoundSpeedProfile, acoustic_centre_m, trace_constant_gradient};
use wobble_motion::AttitudeSeries;
use wobble_survey::interchange::representable_radians;
use wobble_survey::{BeamRecord, Installation, Navigation, Ping};

/// One array as the poses need it: its lever arm, and its steering axis and
/// face normal in the vessel frame. They are fixed for the line, so they are
/// worked out once instead of rotating through the mount in every pose
/// (the same vectors, so every pose keeps its bits). The array's true mount
/// is the boresight rotation times the written one (interchange §3b).
#[derive(Debug, Clone, Copy)]
pub(super) struct ArrayFrame {
    pub(super) lever_arm_m: DVec3,
    axis_vessel: DVec3,
    normal_vessel: DVec3,
}

impl ArrayFrame {
    pub(super) fn new(installation: &Installation, tx: bool, boresight: glam::DMat3) -> Self {
        let (lever_arm_m, mount, axis) = if tx {
            (installation.lever_arm_tx_m, installation.mount_tx, DVec3::X)
        } else {
            (installation.lever_arm_rx_m, installation.mount_rx, DVec3::Y)
        };
        let r_mount = mount.r_vessel_from_array();
        Self {
            lever_arm_m,
            axis_vessel: boresight * r_mount.apply(axis),
            normal_vessel: boresight * r_mount.apply(DVec3::Z),
        }
    }
}

/// The pose of one array at a time: its acoustic centre and axis.
#[derive(Debug, Clone, Copy)]
struct Pose {
    centre: DVec3,
    axis: DVec3,
    /// The array face's outward normal (the array frame's z, down for a
    /// flat array): beams are formed only in front of it.
    normal: DVec3,
}

/// What a beam's solution records: the true sounding, the two-way travel
/// time and the sines of the transmit and receive steering.
type Solved = (DVec3, f64, f64, f64);

/// What the forward geometry of every beam of a line reads: fixed for the
/// line and shared by the threads that work on its pings. A ping's result
/// depends only on this, its index and its draws, so the survey does not
/// depend on how many threads there are.
pub(super) struct LineGeometry<'a> {
    pub(super) attitude: &'a AttitudeSeries,
    pub(super) navigation: &'a Navigation,
    pub(super) ref_below_waterline_m: f64,
    /// The transmit array as each sector leaves it (its own phase centre).
    pub(super) tx_arrays: Vec<ArrayFrame>,
    pub(super) rx_array: ArrayFrame,
    pub(super) seabed: SeabedDepth<'a>,
    pub(super) profile: Option<&'a SoundSpeedProfile>,
    pub(super) sonar: &'a SonarModel,
    /// Each beam's direction in the frame turned by the heading: roll- and
    /// pitch-stabilised, across track, with its sector's along-track tilt.
    /// It depends only on the beam's number.
    pub(super) beam_local: Vec<DVec3>,
    pub(super) depth_m: f64,
    /// The true sound speed at the arrays, m/s.
    pub(super) c: f64,
    /// The recorded steering sine over the true one, `c_rec / c`: the sonar
    /// steered with the recorded speed `c_rec = c + Δc` (§3b).
    pub(super) recorded_sine_scale: f64,
    pub(super) max_sin_steer: f64,
    pub(super) t0: f64,
}

impl LineGeometry<'_> {
    /// The pose of `array` at `t`, and the vessel's heading then.
    fn pose_at(&self, t: f64, array: &ArrayFrame) -> Result<(Pose, f64), SimError> {
        let s = self.attitude.sample_at(t)?;
        let (north, east) = self
            .navigation
            .position_at(t)
            .ok_or_else(|| SimError::Config(format!("time {t} outside the navigation")))?;
        let r = s.attitude().r_level_from_vessel();
        let centre = acoustic_centre_m(
            north,
            east,
            self.ref_below_waterline_m,
            s.heave_m,
            &r,
            array.lever_arm_m,
        );
        let normal = r.apply(array.normal_vessel);
        let axis = r.apply(array.axis_vessel);
        Ok((Pose { centre, axis, normal }, s.heading_rad))
    }

    /// Ping `ping_index` and its true soundings; `draws` holds each beam's
    /// depth noise, `None` for a dropped beam.
    pub(super) fn ping(&self, ping_index: usize, draws: &[Option<f64>]) -> Result<(Ping, Vec<[f64; 3]>), SimError> {
        let sonar = self.sonar;
        let ping_time = self.t0 + ping_index as f64 * sonar.ping_interval_s;
        let mut beams = Vec::with_capacity(draws.len());
        let mut soundings = Vec::with_capacity(draws.len());
        // Every beam of a sector has the sector's transmit time, so one pose
        // and one heading serve them all. Each is worked out at its sector's
        // first beam that is not dropped, so that a sector whose beams all
        // drop never asks for it (nor fails on it).
        let mut tx_poses: Vec<Option<(Pose, f64, f64)>> = vec![None; sonar.sectors.max(1)];
        for (beam_index, draw) in draws.iter().enumerate() {
            let Some(epsilon) = *draw else {
                continue;
            };
            let sector = sonar.sector_of(beam_index);
            let tx_time_s = ping_time + sector as f64 * sonar.sector_delay_s;
            let (tx, sh, ch) = match tx_poses.get(sector).copied().flatten() {
                Some(cached) => cached,
                None => {
                    let array = &self.tx_arrays[sector.min(self.tx_arrays.len() - 1)];
                    let (tx, heading_tx) = self.pose_at(tx_time_s, array)?;
                    let (sh, ch) = heading_tx.sin_cos();
                    if let Some(slot) = tx_poses.get_mut(sector) {
                        *slot = Some((tx, sh, ch));
                    }
                    (tx, sh, ch)
                }
            };
            let local = self.beam_local[beam_index];
            let dir = DVec3::new(ch * local.x - sh * local.y, sh * local.x + ch * local.y, local.z);
            let solved = match self.profile {
                None => self.solve_straight(epsilon, &tx, tx_time_s, dir)?,
                Some(prof) => self.solve_profile(epsilon, &tx, tx_time_s, dir, prof)?,
            };
            let Some((point, twtt_s, sin_tx, sin_rx)) = solved else {
                continue;
            };
            let (sin_tx, sin_rx) = (sin_tx * self.recorded_sine_scale, sin_rx * self.recorded_sine_scale);
            if sin_tx.abs() > self.max_sin_steer || sin_rx.abs() > self.max_sin_steer {
                // Beyond what the arrays steer: not formed.
                continue;
            }
            beams.push(BeamRecord {
                beam: beam_index as u32,
                tx_time_s,
                twtt_s,
                // Snapped to values that survive the degree files bit for bit.
                tx_steer_rad: representable_radians(sin_tx.clamp(-1.0, 1.0).asin()),
                rx_steer_rad: representable_radians(sin_rx.clamp(-1.0, 1.0).asin()),
                sector: sector as u16,
            });
            soundings.push(point.to_array());
        }
        Ok((Ping::from_records(ping_index as u64, beams)?, soundings))
    }

    /// A straight-ray beam: the seabed hit, then the receive time iterated
    /// (six times at most) with the receive array's pose at it.
    ///
    /// The iteration reads the two-way time only through the receive time
    /// `tx_time_s + twtt`, an f64 whose step at an epoch of 1.7e9 s is
    /// 2.4e-7 s. Once a new receive time has the bits of the one before, the
    /// pose, and so the next two-way time, repeats itself: the remaining
    /// iterations could change nothing, and stopping there gives the bits
    /// the six iterations give, with fewer poses.
    fn solve_straight(&self, epsilon: f64, tx: &Pose, tx_time_s: f64, dir: DVec3) -> Result<Option<Solved>, SimError> {
        let c = self.c;
        let Some(point) = intersect_straight(&self.seabed, epsilon, tx.centre, dir) else {
            return Ok(None);
        };
        let mut twtt = 2.0 * (point - tx.centre).length() / c;
        let mut rx_time_s = tx_time_s + twtt;
        let mut rx = self.pose_at(rx_time_s, &self.rx_array)?.0;
        for _ in 0..6 {
            twtt = ((point - tx.centre).length() + (point - rx.centre).length()) / c;
            let t = tx_time_s + twtt;
            if t.to_bits() == rx_time_s.to_bits() {
                break;
            }
            rx_time_s = t;
            rx = self.pose_at(t, &self.rx_array)?.0;
        }
        let dt = point - tx.centre;
        let dr = point - rx.centre;
        if dt.dot(tx.normal) <= 0.0 || dr.dot(rx.normal) <= 0.0 {
            // Behind an array's face: no beam is formed there.
            return Ok(None);
        }
        let sin_tx = dt.dot(tx.axis) / dt.length();
        let sin_rx = dr.dot(rx.axis) / dr.length();
        Ok(Some((point, twtt, sin_tx, sin_rx)))
    }

    /// A beam traced through the profile from the arrays' midpoint: the
    /// receive time iterated (five times at most), then once more to check
    /// that it has converged.
    ///
    /// Each step, `hit`, reads the two-way time only through the receive
    /// time `tx_time_s + twtt`, so, as in [`Self::solve_straight`], a
    /// receive time with the bits of the one before is a fixed point: the
    /// iteration stops there and the check reuses that step's result, the
    /// bits the full iteration gives. A step that misses the seabed leaves
    /// the two-way time as it was, so the check would miss it too: the beam
    /// is not formed.
    fn solve_profile(
        &self,
        epsilon: f64,
        tx: &Pose,
        tx_time_s: f64,
        dir: DVec3,
        profile: &SoundSpeedProfile,
    ) -> Result<Option<Solved>, SimError> {
        let c = self.c;
        let hit = |rx_time_s: f64| -> Result<Option<(f64, DVec3, Pose)>, SimError> {
            let rx = self.pose_at(rx_time_s, &self.rx_array)?.0;
            let mid = 0.5 * (tx.centre + rx.centre);
            Ok(intersect_profile(&self.seabed, epsilon, mid, dir, profile, c)?.map(|(tau, point)| (tau, point, rx)))
        };
        let mut twtt = 2.0 * self.depth_m / c;
        let mut last: Option<(u64, (f64, DVec3, Pose))> = None;
        for _ in 0..5 {
            let rx_time_s = tx_time_s + twtt;
            if last.as_ref().is_some_and(|(bits, _)| *bits == rx_time_s.to_bits()) {
                break;
            }
            let Some(step) = hit(rx_time_s)? else {
                return Ok(None);
            };
            twtt = 2.0 * step.0;
            last = Some((rx_time_s.to_bits(), step));
        }
        // Converge the receive time once more for this launch.
        let rx_time_s = tx_time_s + twtt;
        let (tau, point, rx) = match last {
            Some((bits, step)) if bits == rx_time_s.to_bits() => step,
            _ => match hit(rx_time_s)? {
                Some(step) => step,
                None => return Ok(None),
            },
        };
        let twtt_final = 2.0 * tau;
        if (twtt_final - twtt).abs() > 1e-9 {
            // Not converged: skip the beam rather than record an inconsistent one.
            return Ok(None);
        }
        if dir.dot(tx.normal) <= 0.0 || dir.dot(rx.normal) <= 0.0 {
            // Behind an array's face: no beam is formed there.
            return Ok(None);
        }
        Ok(Some((point, twtt_final, dir.dot(tx.axis), dir.dot(rx.axis))))
    }
}

/// Finds the one-way time at which the ray from `start` along `dir` meets the seabed.
fn intersect_profile(
    seabed: &SeabedDepth<'_>,
    offset_m: f64,
    start: DVec3,
    dir: DVec3,
    profile: &SoundSpeedProfile,
    c_arrays: f64,
) -> Result<Option<(f64, DVec3)>, SimError> {
    let horizontal = DVec3::new(dir.x, dir.y, 0.0);
    let sin_v = horizontal.length();
    let hdir = if sin_v > 0.0 { horizontal / sin_v } else { DVec3::ZERO };
    let p = sin_v / c_arrays;
    let point = |tau: f64| -> Result<DVec3, SimError> {
        let end = trace_constant_gradient(profile, start.z, p, tau)?;
        Ok(DVec3::new(
            start.x + end.horizontal_m * hdir.x,
            start.y + end.horizontal_m * hdir.y,
            end.depth_m,
        ))
    };
    let f = |tau: f64| -> Result<f64, SimError> {
        let q = point(tau)?;
        Ok(q.z - seabed.depth_at(q.x, q.y) - offset_m)
    };
    let (mut lo, mut hi) = (0.0, 0.01);
    if f(lo)? >= 0.0 {
        return Ok(None);
    }
    while f(hi)? < 0.0 {
        hi *= 2.0;
        if hi > 100.0 {
            return Ok(None);
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid)? < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-14 * hi {
            break;
        }
    }
    let tau = 0.5 * (lo + hi);
    Ok(Some((tau, point(tau)?)))
}
