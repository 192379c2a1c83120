//! Pieces shared by the three conversions: the local level frame, attitude
//! and navigation series, ping selection, sound-speed profiles.

use glam::DVec3;
use wobble_beam::SoundSpeedProfile;
use wobble_frames::Attitude;
use wobble_motion::{AttitudeSample, AttitudeSeries};
use wobble_survey::{Navigation, NavigationSample, Ping};

use super::ArraySoundSpeed;

pub use wobble_survey::LocalFrame;

/// One attitude sample in file units, already in wobble's sign convention
/// (roll positive starboard down, pitch bow up, heave **up**).
#[derive(Debug, Clone, Copy)]
pub(crate) struct RawAttitude {
    pub time: f64,
    pub roll_deg: f64,
    pub pitch_deg: f64,
    pub heading_deg: f64,
    pub heave_up_m: f64,
}

/// Sorts, drops non-finite and repeated-time samples (with a warning) and
/// validates the series.
pub(crate) fn attitude_series(
    mut samples: Vec<RawAttitude>,
    what: &str,
    warnings: &mut Vec<String>,
) -> Result<AttitudeSeries, String> {
    let total = samples.len();
    samples.retain(|s| {
        s.time.is_finite()
            && s.roll_deg.is_finite()
            && s.pitch_deg.is_finite()
            && s.heading_deg.is_finite()
            && s.heave_up_m.is_finite()
    });
    let non_finite = total - samples.len();
    samples.sort_by(|a, b| a.time.total_cmp(&b.time));
    let before = samples.len();
    samples.dedup_by(|later, earlier| later.time <= earlier.time);
    let repeated = before - samples.len();
    if non_finite > 0 {
        warnings.push(format!("{what}: dropped {non_finite} samples with invalid values"));
    }
    if repeated > 0 {
        warnings.push(format!("{what}: dropped {repeated} samples repeating an earlier time"));
    }
    let converted = samples
        .iter()
        .map(|s| {
            AttitudeSample::new(
                s.time,
                s.roll_deg.to_radians(),
                s.pitch_deg.to_radians(),
                s.heading_deg.to_radians(),
                s.heave_up_m,
            )
        })
        .collect();
    AttitudeSeries::new(converted).map_err(|e| format!("{what}: {e}"))
}

/// The attitude at `time_s`, clamped to the series' span (for moving a
/// position fix just outside the attitude record to the reference point).
pub(crate) fn attitude_clamped(att: &AttitudeSeries, time_s: f64) -> Attitude {
    let (a, b) = att.span_s();
    let t = time_s.clamp(a, b);
    att.sample_at(t)
        .map(|s| s.attitude())
        .unwrap_or_else(|_| Attitude::default())
}

/// One position fix in geographic coordinates.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fix {
    pub time: f64,
    pub lat_deg: f64,
    pub lon_deg: f64,
    /// Speed over ground, m/s.
    pub speed_m_s: Option<f64>,
    /// Course over ground, degrees.
    pub course_deg: Option<f64>,
}

/// Builds the navigation of the reference point from position fixes.
///
/// Each fix is of a point `offset_vessel_m` from the reference point
/// (vessel frame; zero when the fix is already the reference point's):
/// `ref = fix − R_att(t)·offset` in the local level frame, with the attitude
/// at the fix time (clamped to the attitude span); with `heading_only` (the
/// fix was motion-corrected for roll and pitch to the antenna's footprint)
/// only the heading turns the offset: `ref = fix − R_z(h)·offset`. With `extrapolate_s > 0`
/// the series is extended at both ends by dead reckoning: the velocity of
/// the two end fixes, or the speed and course over ground of a single fix.
/// How [`navigation`] extends the fixes and where its frame is.
#[derive(Debug, Clone, Copy)]
pub(crate) struct NavigationOptions {
    /// Dead reckoning at both ends, s.
    pub(crate) extrapolate_s: f64,
    /// The local frame's origin (latitude, longitude), or the first fix.
    pub(crate) origin_deg: Option<(f64, f64)>,
}

pub(crate) fn navigation(
    fixes: &[Fix],
    offset_vessel_m: DVec3,
    attitude: &AttitudeSeries,
    heading_only: bool,
    frame_options: NavigationOptions,
    what: &str,
    warnings: &mut Vec<String>,
) -> Result<(Navigation, LocalFrame), String> {
    let NavigationOptions {
        extrapolate_s,
        origin_deg,
    } = frame_options;
    let mut fixes: Vec<Fix> = fixes
        .iter()
        .copied()
        .filter(|f| f.time.is_finite() && f.lat_deg.is_finite() && f.lon_deg.is_finite())
        .filter(|f| f.lat_deg.abs() <= 90.0 && f.lon_deg.abs() <= 360.0 && !(f.lat_deg == 0.0 && f.lon_deg == 0.0))
        .collect();
    fixes.sort_by(|a, b| a.time.total_cmp(&b.time));
    fixes.dedup_by(|later, earlier| later.time <= earlier.time);
    let Some(first) = fixes.first().copied() else {
        return Err(format!("{what}: no valid position fix"));
    };
    let (lat0_deg, lon0_deg) = origin_deg.unwrap_or((first.lat_deg, first.lon_deg));
    let frame = LocalFrame::new(lat0_deg, lon0_deg);
    let mut samples: Vec<NavigationSample> = fixes
        .iter()
        .map(|f| {
            let (n, e) = frame.to_local(f.lat_deg, f.lon_deg);
            let mut a = attitude_clamped(attitude, f.time);
            if heading_only {
                a = Attitude::new(0.0, 0.0, a.heading_rad);
            }
            let d = a.r_level_from_vessel().apply(offset_vessel_m);
            NavigationSample {
                time_s: f.time,
                north_m: n - d.x,
                east_m: e - d.y,
            }
        })
        .collect();
    if extrapolate_s > 0.0 {
        let over_ground = |f: &Fix| -> Option<(f64, f64)> {
            let (v, c) = (f.speed_m_s?, f.course_deg?.to_radians());
            (v.is_finite() && c.is_finite()).then(|| (v * c.cos(), v * c.sin()))
        };
        let velocity = |a: &NavigationSample, b: &NavigationSample| {
            let dt = b.time_s - a.time_s;
            ((b.north_m - a.north_m) / dt, (b.east_m - a.east_m) / dt)
        };
        let n = samples.len();
        let (v_start, v_end) = if n >= 2 {
            (
                velocity(&samples[0], &samples[1]),
                velocity(&samples[n - 2], &samples[n - 1]),
            )
        } else {
            let v = over_ground(&first).ok_or_else(|| {
                format!("{what}: one position fix without speed and course over ground cannot be extrapolated")
            })?;
            (v, v)
        };
        let (s0, s1) = (samples[0], samples[n - 1]);
        samples.insert(
            0,
            NavigationSample {
                time_s: s0.time_s - extrapolate_s,
                north_m: s0.north_m - v_start.0 * extrapolate_s,
                east_m: s0.east_m - v_start.1 * extrapolate_s,
            },
        );
        samples.push(NavigationSample {
            time_s: s1.time_s + extrapolate_s,
            north_m: s1.north_m + v_end.0 * extrapolate_s,
            east_m: s1.east_m + v_end.1 * extrapolate_s,
        });
        warnings.push(format!(
            "{what}: navigation extrapolated by {extrapolate_s:.2} s at both ends by dead reckoning \
             ({} position fixes)",
            fixes.len()
        ));
    }
    if samples.len() < 2 {
        return Err(format!(
            "{what}: navigation needs at least 2 position fixes, the file holds {} \
             (extrapolating the navigation would allow one)",
            samples.len()
        ));
    }
    let nav = Navigation::new(samples).map_err(|e| format!("{what}: {e}"))?;
    Ok((nav, frame))
}

/// Keeps the pings whose every beam's transmit and receive times lie inside
/// both the attitude and the navigation spans; reports the rest in a warning.
pub(crate) fn keep_covered_pings(
    pings: Vec<Ping>,
    attitude: (f64, f64),
    navigation: (f64, f64),
    warnings: &mut Vec<String>,
) -> Vec<Ping> {
    let total = pings.len();
    let (mut out_att, mut out_nav) = (0usize, 0usize);
    let kept: Vec<Ping> = pings
        .into_iter()
        .filter(|p| {
            let t0 = p.beams.iter().map(|b| p.tx_time_s(b)).fold(f64::INFINITY, f64::min);
            let t1 = p.beams.iter().map(|b| p.rx_time_s(b)).fold(f64::NEG_INFINITY, f64::max);
            let in_att = t0 >= attitude.0 && t1 <= attitude.1;
            let in_nav = t0 >= navigation.0 && t1 <= navigation.1;
            if !in_att {
                out_att += 1;
            } else if !in_nav {
                out_nav += 1;
            }
            in_att && in_nav
        })
        .collect();
    if out_att > 0 || out_nav > 0 {
        warnings.push(format!(
            "skipped {} of {total} pings: {out_att} outside the attitude record ({:.3}–{:.3} s), \
             {out_nav} more outside the navigation ({:.3}–{:.3} s)",
            out_att + out_nav,
            attitude.0,
            attitude.1,
            navigation.0,
            navigation.1
        ));
    }
    kept
}

/// A profile from (depth, speed) points: sorted, repeated depths dropped.
pub(crate) fn sound_speed_profile(
    points: impl Iterator<Item = (f64, f64)>,
    warnings: &mut Vec<String>,
) -> Option<SoundSpeedProfile> {
    let mut p: Vec<(f64, f64)> = points
        .filter(|(d, c)| d.is_finite() && c.is_finite() && *c > 1000.0 && *c < 2000.0)
        .collect();
    p.sort_by(|a, b| a.0.total_cmp(&b.0));
    p.dedup_by(|later, earlier| later.0 <= earlier.0);
    if p.is_empty() {
        return None;
    }
    match SoundSpeedProfile::new(p.iter().map(|x| x.0).collect(), p.iter().map(|x| x.1).collect()) {
        Ok(prof) => Some(prof),
        Err(e) => {
            warnings.push(format!("sound speed profile ignored: {e}"));
            None
        }
    }
}

/// What both Kongsberg conversions do with a file's profile and the
/// sonar's recorded speed at the transducer (`tx_depth_m` below the water
/// line): warn if there is no profile or it disagrees with the recorded
/// speed ([`check_profile_speed`]), then choose under `choice`
/// ([`array_sound_speed`]).
pub(crate) fn profile_and_array_speed(
    choice: ArraySoundSpeed,
    svp: Option<SoundSpeedProfile>,
    tx_depth_m: f64,
    recorded_ms: f64,
    warnings: &mut Vec<String>,
) -> (Option<SoundSpeedProfile>, f64) {
    if svp.is_none() {
        warnings.push("no sound speed profile: straight rays".into());
    }
    check_profile_speed(svp.as_ref(), tx_depth_m, recorded_ms, warnings);
    array_sound_speed(choice, svp, tx_depth_m, recorded_ms, warnings)
}

/// The profile and the speed at the arrays under `choice`
/// ([`ArraySoundSpeed`]), from the file's profile and the sonar's recorded
/// speed at the transducer (`tx_depth_m` below the water line).
pub(crate) fn array_sound_speed(
    choice: ArraySoundSpeed,
    svp: Option<SoundSpeedProfile>,
    tx_depth_m: f64,
    recorded_ms: f64,
    warnings: &mut Vec<String>,
) -> (Option<SoundSpeedProfile>, f64) {
    let Some(profile) = svp else {
        return (None, recorded_ms);
    };
    match choice {
        ArraySoundSpeed::Recorded => (Some(profile), recorded_ms),
        ArraySoundSpeed::Profile => {
            let c = profile.speed_at(tx_depth_m);
            (Some(profile), c)
        }
        ArraySoundSpeed::SplicedIntoProfile => {
            let (mut depths, mut speeds) = (vec![tx_depth_m], vec![recorded_ms]);
            for (&d, &c) in profile.depths_m().iter().zip(profile.speeds_ms()) {
                if d > tx_depth_m {
                    depths.push(d);
                    speeds.push(c);
                }
            }
            match SoundSpeedProfile::new(depths, speeds) {
                Ok(spliced) => (Some(spliced), recorded_ms),
                Err(e) => {
                    warnings.push(format!(
                        "the recorded sound speed could not be spliced into the profile ({e}); profile used as recorded"
                    ));
                    (Some(profile), recorded_ms)
                }
            }
        }
    }
}

/// Warns when the profile's speed at the transmitter's depth differs from
/// the sonar's own sound speed at the transducer by more than 5 m/s (the
/// profile may not be the one the sonar used; see `docs/validation.md`).
pub(crate) fn check_profile_speed(
    svp: Option<&SoundSpeedProfile>,
    tx_depth_m: f64,
    sound_speed_ms: f64,
    warnings: &mut Vec<String>,
) {
    if let Some(p) = svp {
        let c = p.speed_at(tx_depth_m);
        if (c - sound_speed_ms).abs() > 5.0 {
            warnings.push(format!(
                "the profile gives {c:.1} m/s at the transducer depth ({tx_depth_m:.2} m) but the sonar recorded \
                 {sound_speed_ms:.1} m/s there: the profile may not be the one the sonar used \
                 (ReadOptions::array_sound_speed chooses which one the arrays saw)"
            ));
        }
    }
}

/// Unwraps a 16-bit ping counter into an increasing number.
#[derive(Debug, Default)]
pub(crate) struct CounterUnwrap {
    last: Option<u16>,
    offset: u64,
}

impl CounterUnwrap {
    /// The unwrapped value of `counter` (which follows the previous one in time).
    pub(crate) fn next(&mut self, counter: u16) -> u64 {
        if let Some(last) = self.last
            && counter < last
            && last - counter > 0x8000
        {
            self.offset += 0x1_0000;
        }
        self.last = Some(counter);
        self.offset + u64::from(counter)
    }
}

/// Median of finite values.
pub(crate) fn median(values: impl Iterator<Item = f64>) -> Option<f64> {
    let mut v: Vec<f64> = values.filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(v[v.len() / 2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn local_frame_round_trip_and_scale() {
        let f = LocalFrame::new(51.0, 3.0);
        let (n, e) = f.to_local(51.001, 3.001);
        // 0.001° of latitude ≈ 111.2 m; of longitude at 51° ≈ 70.2 m.
        assert!((n - 111.25).abs() < 0.2, "{n}");
        assert!((e - 70.1).abs() < 0.2, "{e}");
        let (lat, lon) = f.to_geographic(n, e);
        assert!((lat - 51.001).abs() < 1e-12 && (lon - 3.001).abs() < 1e-12);
        let g = LocalFrame::new(0.0, 179.9999);
        let (_, e) = g.to_local(0.0, -179.9999);
        assert!((e - 22.26).abs() < 0.1, "{e}");
    }

    #[test]
    fn array_sound_speed_choices() {
        let profile = || SoundSpeedProfile::new(vec![0.0, 2.0, 5.0, 20.0], vec![1500.0, 1499.0, 1495.0, 1490.0]).ok();
        let mut w = Vec::new();
        // Without a profile every choice is the recorded speed.
        for choice in [
            ArraySoundSpeed::Recorded,
            ArraySoundSpeed::SplicedIntoProfile,
            ArraySoundSpeed::Profile,
        ] {
            assert_eq!(array_sound_speed(choice, None, 3.0, 1480.0, &mut w), (None, 1480.0));
        }
        assert_eq!(
            array_sound_speed(ArraySoundSpeed::Recorded, profile(), 3.0, 1480.0, &mut w),
            (profile(), 1480.0)
        );
        let (p, c) = array_sound_speed(ArraySoundSpeed::Profile, profile(), 3.0, 1480.0, &mut w);
        assert_eq!(p, profile());
        assert!((c - (1499.0 - 4.0 / 3.0)).abs() < 1e-9, "{c}");
        let (p, c) = array_sound_speed(ArraySoundSpeed::SplicedIntoProfile, profile(), 3.0, 1480.0, &mut w);
        let p = p.expect("profile");
        assert_eq!(
            (p.depths_m(), p.speeds_ms(), c),
            (&[3.0, 5.0, 20.0][..], &[1480.0, 1495.0, 1490.0][..], 1480.0)
        );
        assert!(w.is_empty());
        // A recorded speed that is no sound speed cannot be spliced: the
        // profile is kept as recorded, with a warning, and nothing panics.
        let (p, _) = array_sound_speed(ArraySoundSpeed::SplicedIntoProfile, profile(), 3.0, 0.0, &mut w);
        assert_eq!(p, profile());
        assert_eq!(w.len(), 1, "{w:?}");
    }

    #[test]
    fn counter_unwraps() {
        let mut u = CounterUnwrap::default();
        let v: Vec<u64> = [65534u16, 65535, 0, 1].iter().map(|&c| u.next(c)).collect();
        assert_eq!(v, vec![65534, 65535, 65536, 65537]);
    }
}
