//! Comparison of wobble's georeferencing of the raw range and angle beams
//! with the sonar's own soundings (`.all` XYZ 88, `.kmall` `#MRZ` x/y/z),
//! shared by `tests/validation.rs` and `cargo xtask validate-formats` (which
//! prints the tables of `docs/validation.md`).
//!
//! For every ping and beam of the survey that [`read_surveys`] makes of a
//! file, the beam is georeferenced with the file's own attitude,
//! installation and profile — [`Geometry::Wobble`]: through
//! `wobble_fitness::reference::georeference_beam` with no error
//! parameters, on the survey exactly as the reader made it (rays from the
//! bistatic offset origin, `ReadOptions::ray_origin`) — and expressed the
//! way the sonar expresses its soundings:
//!
//! * `.all` XYZ 88: depth relative to the transmit transducer at the ping
//!   time (our `O_tx(t_ping).z`), along/across in the horizontal frame of the
//!   datagram's heading, relative to the point the `P` positions refer to
//!   (the active position antenna `P{n}`: moved with the full attitude when
//!   `P{n}M=0`, with the heading only when the sonar motion-corrected the
//!   positions, `P{n}M=1`);
//! * `.kmall` `#MRZ`: x/y/z relative to the vessel reference point at the
//!   time of the first transmit pulse, in the heading frame of the datagram.
//!
//! The other [`Geometry`] variants are diagnostics: each changes one rule
//! (a reader option, the survey, or the array poses handed to
//! `wobble_beam::sounding_position` with the library's ray model) so that
//! what the rule is worth can be measured.

#![allow(dead_code)]

use std::path::Path;

use glam::DVec3;
use wobble_beam::{ArrayPose, BeamObservation, RayOrigin, acoustic_centre_m, single_apex_direction, sounding_position};
use wobble_fitness::reference::{georeference_record, ray_model};
use wobble_formats::survey::{ArraySoundSpeed, ReadOptions, read_surveys};
use wobble_formats::{all, kmall};
use wobble_frames::Attitude;
use wobble_motion::ErrorParameters;
use wobble_survey::{BeamRecord, Survey};

/// Which georeferencing to compare.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Geometry {
    /// wobble: `georeference_beam(survey, NONE, beam)` on the survey as
    /// read (bistatic offset origin).
    Wobble,
    /// The interchange §4 midpoint origin: the
    /// reader with `ray_origin: RayOrigin::Midpoint`.
    Midpoint,
    /// Diagnostic: exact bistatic straight rays (the survey without its
    /// profile) at the sound speed at the arrays.
    Straight,
    /// Diagnostic: the sound speed at the arrays taken from the profile at
    /// the transmitter's depth instead of the sonar's own value (the reader
    /// with `array_sound_speed: ArraySoundSpeed::Profile`).
    ProfileSpeed,
    /// Diagnostic: the heave frozen at transmit (no heave change between
    /// transmit and receive).
    HeaveAtTransmit,
    /// Diagnostic: attitude corrected for the motion sensor's
    /// roll/pitch/heading offsets (`MSR/MSP/MSG`).
    SensorOffsets,
    /// Diagnostic: only the motion sensor's roll offset (`MSR`) subtracted
    /// from the recorded roll (`.all`).
    RollSensorOffset,
    /// Diagnostic: the receive array posed with the attitude at transmit
    /// (instead of at reception).
    AttitudeAtTransmit,
    /// Diagnostic: every sector's transmit array posed at the ping time
    /// (the first pulse), ignoring the 'N' datagram's per-sector transmit
    /// delays (the receive times are unchanged).
    SectorsAtPingTime,
    /// Diagnostic: the sonar's own sound speed at the transducer spliced
    /// into the profile at the transmitter's depth (the profile's points
    /// above that depth dropped), so that the trace starts at the speed
    /// that steered the beams instead of refracting from it to the
    /// profile's (the reader with `array_sound_speed:
    /// ArraySoundSpeed::SplicedIntoProfile`).
    SplicedProfile,
    /// Diagnostic: every transmit sector from the TX lever arm, the
    /// reader's sector phase centres (`Installation::tx_sector_offsets`:
    /// port sector to port, starboard sector to starboard, in the vessel
    /// frame, on 3-sector pings) left out.
    NoSectorOffsets,
    /// Diagnostic: the reader's sector phase centres in the TX array's own
    /// frame (turned with the array's mount, so a TX mounted at 180° puts
    /// the port sector's phase centre to starboard).
    SectorOffsetsArrayFrame,
    /// Diagnostic: the reader's sector phase centres, plus the centre phase
    /// centre on pings of one or two sectors and the RX array's internal
    /// offset (in the RX array's frame) that `.all` does not record
    /// ([`InternalOffsets`]).
    InternalOffsets,
    /// Sensitivity scan, not a rule: the RX mount roll changed by this many
    /// hundredths of a degree (`--mount-scan`).
    RxRoll(i16),
    /// Sensitivity scan, not a rule: the TX mount pitch changed by this many
    /// hundredths of a degree (`--mount-scan`).
    TxPitch(i16),
    /// Sensitivity scan, not a rule: every beam's transmit time (and so its
    /// receive time) shifted by this many milliseconds against the attitude
    /// and navigation, the sonar's reference position kept at the ping
    /// time (`--mount-scan`).
    TimeShift(i16),
}

impl Geometry {
    /// Every diagnostic variant, in the order `cargo xtask validate-formats` prints them.
    pub const DIAGNOSTICS: [Geometry; 11] = [
        Geometry::Straight,
        Geometry::ProfileSpeed,
        Geometry::SplicedProfile,
        Geometry::HeaveAtTransmit,
        Geometry::SensorOffsets,
        Geometry::RollSensorOffset,
        Geometry::AttitudeAtTransmit,
        Geometry::SectorsAtPingTime,
        Geometry::NoSectorOffsets,
        Geometry::SectorOffsetsArrayFrame,
        Geometry::InternalOffsets,
    ];

    /// A short description for table titles.
    pub fn title(self) -> &'static str {
        match self {
            Geometry::Wobble => "wobble (`georeference_beam`, rays from the bistatic offset origin)",
            Geometry::Midpoint => "interchange §4 midpoint origin (wobble before issue 6)",
            Geometry::Straight => "diagnostic: exact bistatic straight rays, profile ignored",
            Geometry::ProfileSpeed => "diagnostic: sound speed at the arrays from the profile",
            Geometry::HeaveAtTransmit => "diagnostic: heave frozen at transmit",
            Geometry::SensorOffsets => "diagnostic: attitude corrected for the motion sensor offsets",
            Geometry::AttitudeAtTransmit => "diagnostic: receive array posed with the attitude at transmit",
            Geometry::RollSensorOffset => "diagnostic: only the motion sensor's roll offset (MSR) applied",
            Geometry::SectorsAtPingTime => "diagnostic: every sector transmitted at the ping time (no sector delays)",
            Geometry::SplicedProfile => {
                "diagnostic: the sonar's sound speed at the transducer spliced into the profile"
            }
            Geometry::NoSectorOffsets => "diagnostic: every TX sector from the TX lever arm (no sector phase centres)",
            Geometry::SectorOffsetsArrayFrame => "diagnostic: TX sector phase centres in the TX array's frame",
            Geometry::InternalOffsets => "diagnostic: TX sector phase centres and RX internal offsets",
            Geometry::RxRoll(_) => "scan: RX mount roll changed",
            Geometry::TxPitch(_) => "scan: TX mount pitch changed",
            Geometry::TimeShift(_) => "scan: beam times shifted",
        }
    }
}

/// The survey as the geometry wants it.
fn prepare(s: Survey, g: Geometry, ctx: &Context) -> Survey {
    match g {
        Geometry::RollSensorOffset => {
            let (inst, att, nav, pings, svp) = s.into_parts();
            let d = ctx.roll_offset_deg.to_radians();
            let samples = att.samples().map(|a| wobble_motion::AttitudeSample {
                roll_rad: a.roll_rad - d,
                ..a
            });
            let att = wobble_motion::AttitudeSeries::new(samples.collect()).unwrap_or_else(|e| panic!("{e}"));
            Survey::new(inst, att, nav, pings, svp).unwrap_or_else(|e| panic!("{e}"))
        }
        Geometry::Straight => {
            let (inst, att, nav, pings, _) = s.into_parts();
            Survey::new(inst, att, nav, pings, None).unwrap_or_else(|e| panic!("{e}"))
        }
        Geometry::RxRoll(centideg) | Geometry::TxPitch(centideg) => {
            let (mut inst, att, nav, pings, svp) = s.into_parts();
            let d = (f64::from(centideg) / 100.0).to_radians();
            if matches!(g, Geometry::RxRoll(_)) {
                inst.mount_rx.roll_rad += d;
            } else {
                inst.mount_tx.pitch_rad += d;
            }
            Survey::new(inst, att, nav, pings, svp).unwrap_or_else(|e| panic!("{e}"))
        }
        _ => s,
    }
}

/// The conversion options of the comparison: navigation extrapolated 2 s
/// (the cut sample files hold 1–10 position fixes; the navigation only
/// moves the arrays between transmit and receive here).
pub fn options() -> ReadOptions {
    ReadOptions {
        nav_extrapolation_s: 2.0,
        ..ReadOptions::default()
    }
}

fn options_for(g: Geometry) -> ReadOptions {
    ReadOptions {
        apply_motion_sensor_offsets: g == Geometry::SensorOffsets,
        ray_origin: if g == Geometry::Midpoint {
            RayOrigin::Midpoint
        } else {
            RayOrigin::BistaticOffset
        },
        array_sound_speed: match g {
            Geometry::ProfileSpeed => ArraySoundSpeed::Profile,
            Geometry::SplicedProfile => ArraySoundSpeed::SplicedIntoProfile,
            _ => ArraySoundSpeed::Recorded,
        },
        ..options()
    }
}

/// Max |x|, RMS and mean of differences.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Stat {
    /// Largest absolute difference, m.
    pub max: f64,
    /// Root mean square, m.
    pub rms: f64,
    /// Mean, m.
    pub mean: f64,
}

impl Stat {
    fn of(v: &[f64]) -> Self {
        if v.is_empty() {
            return Self::default();
        }
        let n = v.len() as f64;
        Self {
            max: v.iter().fold(0.0f64, |m, x| m.max(x.abs())),
            rms: (v.iter().map(|x| x * x).sum::<f64>() / n).sqrt(),
            mean: v.iter().sum::<f64>() / n,
        }
    }
}

/// One file (and RX head) compared.
#[derive(Debug, Clone)]
pub struct Row {
    /// File name.
    pub file: String,
    /// RX head (1-based).
    pub head: u8,
    /// Pings compared.
    pub pings: usize,
    /// Beams compared (valid in both).
    pub beams: usize,
    /// Depth difference (wobble − sonar), m.
    pub depth: Stat,
    /// Across-track difference, m.
    pub across: Stat,
    /// Along-track difference, m.
    pub along: Stat,
    /// Share of beams with all three differences within max(0.02 m, 0.1 % of depth), percent.
    pub within_pct: f64,
    /// Mean depth below the water line, m.
    pub mean_depth_m: f64,
    /// Largest |wobble's tx depth − XYZ 88's transmit transducer depth|, m (`.all` only).
    pub tx_depth_max: Option<f64>,
    /// Largest |datagram heading − attitude heading| at the ping time, degrees.
    pub heading_diff_max_deg: f64,
    /// Mean recorded pitch at the compared pings' times, degrees.
    pub mean_pitch_deg: f64,
    /// Beams georeferencing failed on.
    pub failures: usize,
    /// Or why the file could not be compared.
    pub skipped: Option<String>,
}

impl Row {
    fn empty(file: &str, head: u8, why: String) -> Self {
        Self {
            file: file.to_string(),
            head,
            pings: 0,
            beams: 0,
            depth: Stat::default(),
            across: Stat::default(),
            along: Stat::default(),
            within_pct: 0.0,
            mean_depth_m: 0.0,
            tx_depth_max: None,
            heading_diff_max_deg: 0.0,
            mean_pitch_deg: 0.0,
            failures: 0,
            skipped: Some(why),
        }
    }
}

/// One beam compared: where the sonar put it and wobble's differences.
#[derive(Debug, Clone, Copy)]
pub struct BeamDiff {
    /// Ping number of the survey.
    pub ping: u64,
    /// Transmit sector.
    pub sector: u16,
    /// The sonar's across-track distance, m (relative to its reference).
    pub across_m: f64,
    /// The sonar's depth below the water line, m.
    pub depth_m: f64,
    /// Depth difference (wobble − sonar), m.
    pub d_depth: f64,
    /// Across-track difference, m.
    pub d_across: f64,
    /// Along-track difference, m.
    pub d_along: f64,
}

#[derive(Default)]
struct Acc {
    d: Vec<f64>,
    a: Vec<f64>,
    x: Vec<f64>,
    depth: Vec<f64>,
    beams: Vec<BeamDiff>,
    heading_diff_max_deg: f64,
    pitch_sum_deg: f64,
    within: usize,
    failures: usize,
    pings: usize,
}

impl Acc {
    /// The datagram's heading (the frame of the sonar's along/across) vs
    /// the attitude's at the same time.
    fn note_pitch(&mut self, attitude_rad: f64) {
        self.pitch_sum_deg += attitude_rad.to_degrees();
    }

    fn note_heading(&mut self, datagram_deg: f64, attitude_rad: f64) {
        let d = (datagram_deg - attitude_rad.to_degrees() + 540.0).rem_euclid(360.0) - 180.0;
        self.heading_diff_max_deg = self.heading_diff_max_deg.max(d.abs());
    }

    fn push(&mut self, b: BeamDiff) {
        let (d, a, x) = (b.d_depth, b.d_across, b.d_along);
        let tol = (0.001 * b.depth_m).max(0.02);
        if d.abs() <= tol && a.abs() <= tol && x.abs() <= tol {
            self.within += 1;
        }
        self.d.push(d);
        self.a.push(a);
        self.x.push(x);
        self.depth.push(b.depth_m);
        self.beams.push(b);
    }

    fn row(self, file: &str, head: u8, tx_depth_max: Option<f64>) -> (Row, Vec<BeamDiff>) {
        let n = self.d.len();
        let row = Row {
            file: file.to_string(),
            head,
            pings: self.pings,
            beams: n,
            depth: Stat::of(&self.d),
            across: Stat::of(&self.a),
            along: Stat::of(&self.x),
            within_pct: if n > 0 {
                100.0 * self.within as f64 / n as f64
            } else {
                0.0
            },
            mean_depth_m: if n > 0 {
                self.depth.iter().sum::<f64>() / n as f64
            } else {
                0.0
            },
            tx_depth_max,
            heading_diff_max_deg: self.heading_diff_max_deg,
            mean_pitch_deg: self.pitch_sum_deg / self.pings.max(1) as f64,
            failures: self.failures,
            skipped: None,
        };
        (row, self.beams)
    }
}

/// Centre, axis and the time's attitude of one array.
fn pose(s: &Survey, t: f64, transmit: bool) -> Option<(DVec3, DVec3)> {
    let i = s.installation();
    let att = s.attitude().sample_at(t).ok()?;
    let (n, e) = s.navigation().position_at(t)?;
    let r = att.attitude().r_level_from_vessel();
    let (lever, mount, axis) = if transmit {
        (i.lever_arm_tx_m, i.mount_tx, DVec3::X)
    } else {
        (i.lever_arm_rx_m, i.mount_rx, DVec3::Y)
    };
    let centre = acoustic_centre_m(n, e, i.ref_below_waterline_m, att.heave_m, &r, lever);
    Some((centre, r.apply(mount.r_vessel_from_array().apply(axis))))
}

/// The two cone intersections of a beam (single apex), any order.
fn both_roots(a: DVec3, b: DVec3, sin_t: f64, sin_r: f64) -> Option<(DVec3, DVec3)> {
    let g = a.dot(b);
    let q = 1.0 - g * g;
    let alpha = (sin_t - g * sin_r) / q;
    let beta = (sin_r - g * sin_t) / q;
    let gamma2 = (1.0 - (alpha * alpha + beta * beta + 2.0 * alpha * beta * g)) / q;
    if !(gamma2 >= 0.0) {
        return None;
    }
    let base = alpha * a + beta * b;
    let n = a.cross(b) * gamma2.sqrt();
    Some((base + n, base - n))
}

/// For every beam of every survey of `dir`: does `single_apex_direction`
/// (interchange §4: the root with the larger `u_z`) pick the root in front
/// of the RX array face (`u·n_face > 0`, `n_face = R_att·R_mount_rx·e_z`),
/// the rule of the Kongsberg notes? Returns (beams checked, beams where the
/// rules disagree).
pub fn root_rule_disagreements(dir: &Path) -> (usize, usize) {
    let (mut checked, mut differ) = (0, 0);
    for sub in ["all", "kmall"] {
        let Ok(rd) = std::fs::read_dir(dir.join(sub)) else {
            continue;
        };
        for e in rd.flatten() {
            let Ok(reads) = read_surveys(e.path(), &options()) else {
                continue;
            };
            for r in reads {
                let s = &r.survey;
                for b in s.pings().iter().flat_map(|p| p.records()) {
                    let (Some((_, a_tx)), Some((_, a_rx)), Ok(att)) = (
                        pose(s, b.tx_time_s, true),
                        pose(s, b.rx_time_s(), false),
                        s.attitude().sample_at(b.rx_time_s()),
                    ) else {
                        continue;
                    };
                    let face = att
                        .attitude()
                        .r_level_from_vessel()
                        .apply(s.installation().mount_rx.r_vessel_from_array().apply(DVec3::Z));
                    let (sin_t, sin_r) = (b.tx_steer_rad.sin(), b.rx_steer_rad.sin());
                    let (Ok(u), Some((u1, u2))) = (
                        single_apex_direction(a_tx, a_rx, sin_t, sin_r),
                        both_roots(a_tx, a_rx, sin_t, sin_r),
                    ) else {
                        continue;
                    };
                    checked += 1;
                    let front = if u1.dot(face) > u2.dot(face) { u1 } else { u2 };
                    if (front - u).length() > 1e-9 {
                        differ += 1;
                    }
                }
            }
        }
    }
    (checked, differ)
}

/// Internal acoustic-centre offsets of one file's arrays, m, that
/// [`Geometry::InternalOffsets`] adds to what the survey holds: the TX
/// centre phase centre on pings of one or two sectors (vessel frame; the
/// reader's sector table covers 3-sector pings), the RX array (its array's
/// frame).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct InternalOffsets {
    /// TX centre phase centre of pings of one or two sectors.
    pub tx_centre_m: DVec3,
    /// RX array.
    pub rx_m: DVec3,
}

impl InternalOffsets {
    /// Kongsberg's values for `.all` systems whose `I` datagram does not
    /// carry them (they are the `#IIP` `ICX…`/`IX…IZ` of the same arrays in
    /// `.kmall`; tabulated with the same numbers by NOAA's Kluster,
    /// `install_parameter_modifier` in `xarray_conversion.py`): EM2040
    /// (model 2040) and EM2040C (`.all` model 2045).
    pub fn for_all_model(model: u16) -> Self {
        let v = DVec3::new;
        match model {
            2040 => Self {
                tx_centre_m: v(0.0, 0.0131, -0.006),
                rx_m: v(0.011, 0.0, -0.006),
            },
            2045 => Self {
                tx_centre_m: v(0.0038, 0.040, -0.006),
                rx_m: v(-0.0455, 0.0, -0.006),
            },
            _ => Self::default(),
        }
    }
}

/// What a diagnostic needs to know of the file beyond the survey.
#[derive(Debug, Clone, Copy, Default)]
struct Context {
    offsets: InternalOffsets,
    /// The motion sensor's roll offset (`.all` `MSR`/`NSR`), degrees.
    roll_offset_deg: f64,
}

/// The array poses of a beam as `wobble_fitness::reference` makes them
/// (no error parameters), changed as the diagnostic `g` says.
/// `ping_time` is the ping's first transmit pulse, `sectors` the number of
/// transmit sectors of the ping.
fn poses(
    s: &Survey,
    b: &BeamRecord,
    g: Geometry,
    ping_time: f64,
    sectors: usize,
    ctx: &Context,
) -> Option<(ArrayPose, ArrayPose)> {
    let shifted;
    let b = if let Geometry::TimeShift(ms) = g {
        shifted = BeamRecord {
            tx_time_s: b.tx_time_s + f64::from(ms) / 1000.0,
            ..*b
        };
        &shifted
    } else {
        b
    };
    let tx_time = if g == Geometry::SectorsAtPingTime {
        ping_time
    } else {
        b.tx_time_s
    };
    let (mut tx_centre, tx_axis) = pose(s, tx_time, true)?;
    let (mut rx_centre, rx_axis) = if g == Geometry::AttitudeAtTransmit {
        let (o, a) = pose(s, b.tx_time_s, false)?;
        // Same attitude as at transmit, but where the ship is at reception.
        let (n0, e0) = s.navigation().position_at(b.tx_time_s)?;
        let (n1, e1) = s.navigation().position_at(b.rx_time_s())?;
        (o + DVec3::new(n1 - n0, e1 - e0, 0.0), a)
    } else {
        pose(s, b.rx_time_s(), false)?
    };
    if g == Geometry::HeaveAtTransmit {
        let h0 = s.attitude().sample_at(b.tx_time_s).ok()?.heave_m;
        let h1 = s.attitude().sample_at(b.rx_time_s()).ok()?.heave_m;
        rx_centre.z += h1 - h0;
    }
    // The survey's own TX sector phase centre (what the library adds to the
    // lever arm), changed as the diagnostic says.
    let level = |t: f64| {
        s.attitude()
            .sample_at(t)
            .ok()
            .map(|a| a.attitude().r_level_from_vessel())
    };
    let sector_offset = s.installation().tx_sector_offsets.offset_m(sectors as u16, b.sector);
    let tx_offset = match g {
        Geometry::NoSectorOffsets => DVec3::ZERO,
        Geometry::SectorOffsetsArrayFrame => s.installation().mount_tx.r_vessel_from_array().apply(sector_offset),
        Geometry::InternalOffsets if sectors != 3 => sector_offset + ctx.offsets.tx_centre_m,
        _ => sector_offset,
    };
    if tx_offset != DVec3::ZERO {
        tx_centre += level(tx_time)?.apply(tx_offset);
    }
    if g == Geometry::InternalOffsets {
        let mount = s.installation().mount_rx.r_vessel_from_array();
        rx_centre += level(b.rx_time_s())?.apply(mount.apply(ctx.offsets.rx_m));
    }
    Some((
        ArrayPose {
            centre_m: tx_centre,
            axis: tx_axis,
        },
        ArrayPose {
            centre_m: rx_centre,
            axis: rx_axis,
        },
    ))
}

/// The georeferenced sounding of `b` under geometry `g`: the library's
/// `georeference_beam`, or, for the diagnostics that change the poses, the
/// library's `sounding_position` with the survey's own ray model on the
/// changed poses.
fn georeference(
    s: &Survey,
    b: &BeamRecord,
    g: Geometry,
    ping_time: f64,
    sectors: usize,
    ctx: &Context,
) -> Option<DVec3> {
    match g {
        Geometry::HeaveAtTransmit
        | Geometry::AttitudeAtTransmit
        | Geometry::SectorsAtPingTime
        | Geometry::NoSectorOffsets
        | Geometry::SectorOffsetsArrayFrame
        | Geometry::InternalOffsets
        | Geometry::TimeShift(_) => {
            let (tx, rx) = poses(s, b, g, ping_time, sectors, ctx)?;
            let obs = BeamObservation {
                tx_steer_rad: b.tx_steer_rad,
                rx_steer_rad: b.rx_steer_rad,
                twtt_s: b.twtt_s,
            };
            sounding_position(&tx, &rx, &obs, &ray_model(s)).ok()
        }
        _ => georeference_record(s, &ErrorParameters::NONE, b, sectors as u16).ok(),
    }
}

/// The ping's first transmit time and number of transmit sectors.
fn ping_timing(ping: &wobble_survey::Ping) -> (f64, usize) {
    let t0 = ping.records().map(|b| b.tx_time_s).fold(f64::INFINITY, f64::min);
    let sectors = ping.beams.iter().map(|b| usize::from(b.sector) + 1).max().unwrap_or(1);
    (t0, sectors)
}

/// Largest distance between `georeference_beam` and the diagnostics' own
/// poses handed to `sounding_position` unchanged, over every beam of the
/// `.all` and `.kmall` files of `dir` (the diagnostics share the library's
/// geometry only if this is at rounding level). Returns (beams, metres).
pub fn pose_path_agreement(dir: &Path) -> (usize, f64) {
    let (mut n, mut worst) = (0usize, 0.0f64);
    for sub in ["all", "kmall"] {
        let Ok(rd) = std::fs::read_dir(dir.join(sub)) else {
            continue;
        };
        for e in rd.flatten() {
            let Ok(reads) = read_surveys(e.path(), &options()) else {
                continue;
            };
            for r in reads {
                let s = &r.survey;
                for (b, sectors) in s
                    .pings()
                    .iter()
                    .flat_map(|p| p.records().map(|b| (b, p.sector_count())))
                {
                    let (Some((tx, rx)), Ok(p)) = (
                        poses(
                            s,
                            &b,
                            Geometry::Wobble,
                            b.tx_time_s,
                            usize::from(sectors),
                            &Context::default(),
                        ),
                        georeference_record(s, &ErrorParameters::NONE, &b, sectors),
                    ) else {
                        continue;
                    };
                    let obs = BeamObservation {
                        tx_steer_rad: b.tx_steer_rad,
                        rx_steer_rad: b.rx_steer_rad,
                        twtt_s: b.twtt_s,
                    };
                    if let Ok(q) = sounding_position(&tx, &rx, &obs, &ray_model(s)) {
                        n += 1;
                        worst = worst.max((p - q).length());
                    }
                }
            }
        }
    }
    (n, worst)
}

/// Horizontal (along, across) of `p` relative to (`n0`, `e0`) in the frame of `heading_rad`.
fn along_across(p: DVec3, n0: f64, e0: f64, heading_rad: f64) -> (f64, f64) {
    let (sh, ch) = heading_rad.sin_cos();
    let (x, y) = (p.x - n0, p.y - e0);
    (x * ch + y * sh, -x * sh + y * ch)
}

fn name(path: &Path) -> String {
    path.file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// A file compared: one row per RX head, with its beams.
pub type Detailed = Vec<(Row, Vec<BeamDiff>)>;

fn skipped(file: &str, why: String) -> Detailed {
    vec![(Row::empty(file, 1, why), Vec::new())]
}

/// Compares every RX head of a `.all` file with its XYZ 88.
pub fn compare_all(path: &Path, g: Geometry) -> Detailed {
    let file_name = name(path);
    let file = match all::File::read(path) {
        Ok(f) => f,
        Err(e) => return skipped(&file_name, e.to_string()),
    };
    let reads = match read_surveys(path, &options_for(g)) {
        Ok(r) => r,
        Err(e) => return skipped(&file_name, e.to_string()),
    };
    let Some(inst) = file.installation_parameters() else {
        return skipped(&file_name, "no installation".into());
    };
    let active: Vec<_> = file
        .positions
        .iter()
        .filter(|p| p.system_descriptor & 0x80 != 0)
        .collect();
    let system = active
        .first()
        .copied()
        .or(file.positions.first())
        .map(|p| (p.system_descriptor & 0x03).max(1))
        .unwrap_or(1);
    let sensor = file
        .active_attitude_descriptor()
        .map(|d| wobble_formats::all::SensorDescriptor(d).sensor_number())
        .unwrap_or(1);
    let ms = inst.motion_sensor(sensor).map(|m| m.position_m).unwrap_or(DVec3::ZERO);
    let antenna = inst.position_sensor(system).unwrap_or(ms) - ms;
    let motion_corrected = inst.get_u32(&format!("P{system}M")) == Some(1);
    let model = file.raw_range_angle.first().map(|n| n.header.model).unwrap_or(0);
    let ctx = Context {
        offsets: InternalOffsets::for_all_model(model),
        roll_offset_deg: inst.motion_sensor(sensor).map_or(0.0, |m| m.roll_deg),
    };
    let mut rows = Vec::new();
    for r in reads {
        let survey = &prepare(r.survey, g, &ctx);
        let serial = r.rx_serial.unwrap_or(0) as u16;
        let i = survey.installation();
        let mut acc = Acc::default();
        let mut tx_depth_max = 0.0f64;
        for ping in survey.pings() {
            let counter = (ping.ping % 65_536) as u16;
            let by_head = |h: &wobble_formats::all::Header| h.counter == counter && h.serial == serial;
            let (Some(n), Some(x)) = (
                file.raw_range_angle.iter().find(|n| by_head(&n.header)),
                file.xyz.iter().find(|x| by_head(&x.header)),
            ) else {
                continue;
            };
            let t0 = n.header.time();
            let (Ok(att), Some((n0, e0))) = (survey.attitude().sample_at(t0), survey.navigation().position_at(t0))
            else {
                continue;
            };
            acc.pings += 1;
            acc.note_heading(x.heading_deg, att.heading_rad);
            acc.note_pitch(att.pitch_rad);
            let sectors = ping_timing(ping).1;
            let r_att = att.attitude().r_level_from_vessel();
            let o_tx = acoustic_centre_m(n0, e0, i.ref_below_waterline_m, att.heave_m, &r_att, i.lever_arm_tx_m);
            tx_depth_max = tx_depth_max.max((o_tx.z - x.tx_transducer_depth_m).abs());
            let heading = x.heading_deg.to_radians();
            // Where the P positions (and so XYZ 88's x/y) refer to.
            let offset = if motion_corrected {
                Attitude::new(0.0, 0.0, att.heading_rad)
                    .r_level_from_vessel()
                    .apply(antenna)
            } else {
                r_att.apply(antenna)
            };
            let (along0, across0) = along_across(DVec3::new(n0 + offset.x, e0 + offset.y, 0.0), n0, e0, heading);
            for b in ping.records() {
                let Some(xb) = x.beams.get(b.beam as usize).filter(|xb| xb.is_valid()) else {
                    continue;
                };
                let Some(p) = georeference(survey, &b, g, t0, sectors, &ctx) else {
                    acc.failures += 1;
                    continue;
                };
                let (along, across) = along_across(p, n0, e0, heading);
                acc.push(BeamDiff {
                    ping: ping.ping,
                    sector: b.sector,
                    across_m: xb.across_m,
                    depth_m: xb.depth_m + x.tx_transducer_depth_m,
                    d_depth: (p.z - o_tx.z) - xb.depth_m,
                    d_across: across - (xb.across_m + across0),
                    d_along: along - (xb.along_m + along0),
                });
            }
        }
        rows.push(acc.row(&file_name, r.rx_head, Some(tx_depth_max)));
    }
    rows
}

/// Compares every RX transducer of a `.kmall` file with its `#MRZ` x/y/z.
pub fn compare_kmall(path: &Path, g: Geometry) -> Detailed {
    let file_name = name(path);
    let file = match kmall::File::read(path) {
        Ok(f) => f,
        Err(e) => return skipped(&file_name, e.to_string()),
    };
    let reads = match read_surveys(path, &options_for(g)) {
        Ok(r) => r,
        Err(e) => {
            let why = e.to_string();
            let why = why.rsplit(": ").next().unwrap_or(&why).to_string();
            return skipped(&file_name, why);
        }
    };
    let ctx = Context {
        offsets: InternalOffsets::default(),
        roll_offset_deg: 0.0,
    };
    let fans = file
        .mrz
        .iter()
        .map(|m| u64::from(m.common.rx_fans_per_ping.max(1)))
        .max()
        .unwrap_or(1);
    let mut rows = Vec::new();
    for r in reads {
        let survey = &prepare(r.survey, g, &ctx);
        let i = survey.installation();
        let mut acc = Acc::default();
        for ping in survey.pings() {
            let cnt = ((ping.ping / fans) % 65_536) as u16;
            let fan = (ping.ping % fans) as u8;
            let Some(m) = file.mrz.iter().find(|m| {
                m.common.ping_cnt == cnt
                    && u64::from(m.common.rx_fan_index) % fans == u64::from(fan)
                    && m.common.rx_transducer_ind + 1 == r.rx_head
            }) else {
                continue;
            };
            let t0 = m.header.time();
            let (Ok(att), Some((n0, e0))) = (survey.attitude().sample_at(t0), survey.navigation().position_at(t0))
            else {
                continue;
            };
            acc.pings += 1;
            acc.note_heading(m.ping_info.heading_vessel_deg, att.heading_rad);
            acc.note_pitch(att.pitch_rad);
            let (ping_time, sectors) = ping_timing(ping);
            // The reference point is the motion sensor, at the vessel reference point in these files.
            let ref_z = i.ref_below_waterline_m - att.heave_m;
            let heading = m.ping_info.heading_vessel_deg.to_radians();
            for b in ping.records() {
                let Some(s) = m.soundings.iter().find(|s| u32::from(s.sounding_index) == b.beam) else {
                    continue;
                };
                let Some(p) = georeference(survey, &b, g, ping_time, sectors, &ctx) else {
                    acc.failures += 1;
                    continue;
                };
                let (along, across) = along_across(p, n0, e0, heading);
                acc.push(BeamDiff {
                    ping: ping.ping,
                    sector: b.sector,
                    across_m: s.y_re_ref_point_m,
                    depth_m: m.depth_below_waterline(s),
                    d_depth: (p.z - ref_z) - s.z_re_ref_point_m,
                    d_across: across - s.y_re_ref_point_m,
                    d_along: along - s.x_re_ref_point_m,
                });
            }
        }
        rows.push(acc.row(&file_name, r.rx_head, None));
    }
    rows
}

/// Every `.all` and `.kmall` file of `dir` (its `all/` and `kmall/` folders), sorted.
pub fn compare_dir(dir: &Path, g: Geometry) -> Vec<Row> {
    compare_dir_detailed(dir, g).into_iter().map(|(r, _)| r).collect()
}

/// [`compare_dir`] with every beam's differences.
pub fn compare_dir_detailed(dir: &Path, g: Geometry) -> Detailed {
    let mut rows = Vec::new();
    for (sub, f) in [
        ("all", compare_all as fn(&Path, Geometry) -> Detailed),
        ("kmall", compare_kmall),
    ] {
        let mut files: Vec<_> = std::fs::read_dir(dir.join(sub))
            .map(|rd| rd.flatten().map(|e| e.path()).filter(|p| p.is_file()).collect())
            .unwrap_or_default();
        files.sort();
        for p in files {
            rows.extend(f(&p, g));
        }
    }
    rows
}

/// A short form of a sample file name, as in `shared/data/README.md`:
/// `em2040_0077_…_Belgica.all`, `em710_g_….all`.
pub fn short_name(file: &str) -> String {
    if file.chars().count() <= 28 {
        return file.to_string();
    }
    let (stem, ext) = file.rsplit_once('.').unwrap_or((file, ""));
    let parts: Vec<&str> = stem.split('_').collect();
    let head = parts.iter().take(2).copied().collect::<Vec<_>>().join("_");
    match parts.last() {
        Some(last) if parts.len() > 3 && last.chars().all(|c| c.is_ascii_alphabetic()) => {
            format!("{head}_…_{last}.{ext}")
        }
        _ => format!("{head}_….{ext}"),
    }
}

/// The rows as a markdown table.
pub fn markdown(rows: &[Row]) -> String {
    let mut out = String::from(
        "| file | head | pings | beams | mean depth | depth max | depth RMS | across max | across RMS | along max | along RMS | within target |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let short = short_name(&r.file);
        if let Some(why) = &r.skipped {
            out.push_str(&format!(
                "| {short} | – | – | – | – | not compared: {why} | | | | | | |\n"
            ));
            continue;
        }
        out.push_str(&format!(
            "| {short} | {} | {} | {} | {:.1} m | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.1} % |\n",
            r.head,
            r.pings,
            r.beams,
            r.mean_depth_m,
            r.depth.max,
            r.depth.rms,
            r.across.max,
            r.across.rms,
            r.along.max,
            r.along.rms,
            r.within_pct
        ));
    }
    out
}

/// Least-squares `y = a + b·x`: (a, b).
fn line_fit(x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    if x.len() < 2 {
        return (y.first().copied().unwrap_or(0.0), 0.0);
    }
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxx: f64 = x.iter().map(|v| (v - mx) * (v - mx)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let b = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    (my - b * mx, b)
}

/// Per file and head: the mean differences per transmit sector, and the
/// depth / across / along differences fitted as `a + b·(across/depth)`
/// (`b` in mrad-like units: a roll error ε moves depth by `−ε·across` and
/// across by `ε·depth`, so the depth slope against `across/depth`·depth is
/// the roll error's signature).
pub fn breakdown(rows: &Detailed) -> String {
    let mut out = String::new();
    for (r, beams) in rows.iter().filter(|(r, _)| r.skipped.is_none()) {
        out.push_str(&format!(
            "{} h{} ({} beams)\n",
            short_name(&r.file),
            r.head,
            beams.len()
        ));
        let mut sectors: Vec<u16> = beams.iter().map(|b| b.sector).collect();
        sectors.sort_unstable();
        sectors.dedup();
        for s in sectors {
            let v: Vec<&BeamDiff> = beams.iter().filter(|b| b.sector == s).collect();
            let n = v.len() as f64;
            let mean = |f: fn(&BeamDiff) -> f64| v.iter().map(|b| f(b)).sum::<f64>() / n;
            out.push_str(&format!(
                "  sector {s}: {} beams, across {:+.1}..{:+.1} m; mean depth {:+.3} across {:+.3} along {:+.3}\n",
                v.len(),
                v.iter().map(|b| b.across_m).fold(f64::INFINITY, f64::min),
                v.iter().map(|b| b.across_m).fold(f64::NEG_INFINITY, f64::max),
                mean(|b| b.d_depth),
                mean(|b| b.d_across),
                mean(|b| b.d_along)
            ));
        }
        let x: Vec<f64> = beams.iter().map(|b| b.across_m).collect();
        let fit = |y: Vec<f64>| line_fit(&x, &y);
        let (da, db) = fit(beams.iter().map(|b| b.d_depth).collect());
        let (aa, ab) = fit(beams.iter().map(|b| b.d_across).collect());
        let (la, lb) = fit(beams.iter().map(|b| b.d_along).collect());
        out.push_str(&format!(
            "  fit vs across y: depth {da:+.3} {:+.2} mrad·y; across {aa:+.3} {:+.2} mrad·y; along {la:+.3} {:+.2} mrad·y\n",
            1e3 * db,
            1e3 * ab,
            1e3 * lb
        ));
        let mut pings: Vec<u64> = beams.iter().map(|b| b.ping).collect();
        pings.dedup();
        let per_ping: Vec<String> = pings
            .iter()
            .map(|p| {
                let v: Vec<&BeamDiff> = beams.iter().filter(|b| b.ping == *p).collect();
                format!("{p}: {:+.3}", v.iter().map(|b| b.d_along).sum::<f64>() / v.len() as f64)
            })
            .collect();
        out.push_str(&format!("  mean along per ping: {}\n", per_ping.join(", ")));
    }
    out
}
