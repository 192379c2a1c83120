//! Comparison of wobble's georeferencing of the raw range and angle beams
//! with the sonar's own soundings (`.all` XYZ 88, `.kmall` `#MRZ` x/y/z),
//! shared by `tests/validation.rs` and `examples/validate.rs` (which prints
//! the table of `docs/validation.md`).
//!
//! For every ping and beam of the survey that [`read_surveys`] makes of a
//! file, the beam is georeferenced with the file's own attitude,
//! installation and profile — [`Geometry::Wobble`]: through
//! `wobble_fitness::reference::georeference_beam` with no error
//! parameters — and expressed the way the sonar expresses its soundings:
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
//! [`Geometry::Proposed`] is a prototype, for this comparison only, of the
//! change to `wobble_beam::sounding_position` described in
//! `docs/validation.md` (ray origin and travel time of the virtual
//! concentric array corrected for the tx–rx separation).

#![allow(dead_code)]

use std::path::Path;

use glam::{DMat3, DVec3};
use wobble_beam::{
    SoundSpeedProfile, acoustic_centre_m, single_apex_direction, trace_constant_gradient, trace_straight,
};
use wobble_fitness::reference::georeference_beam;
use wobble_formats::all::AllFile;
use wobble_formats::kmall::KmallFile;
use wobble_formats::survey::{ReadOptions, read_surveys};
use wobble_frames::Attitude;
use wobble_motion::ErrorParameters;
use wobble_survey::{Beam, Survey};

/// Which georeferencing to compare.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Geometry {
    /// wobble as it is: `georeference_beam(survey, NONE, beam)`.
    Wobble,
    /// The proposed virtual-concentric-array correction (prototype).
    Proposed,
    /// Diagnostic: wobble's exact bistatic straight rays (the survey
    /// without its profile) at the sound speed at the arrays.
    WobbleStraight,
    /// Diagnostic: the proposed geometry with the sound speed at the arrays
    /// taken from the profile at the transmitter's depth instead of the
    /// sonar's own value.
    ProposedProfileSpeed,
    /// Diagnostic: the proposed geometry with the heave frozen at transmit
    /// (no heave change between transmit and receive).
    ProposedHeaveAtTransmit,
    /// Diagnostic: the proposed geometry on attitude corrected for the
    /// motion sensor's roll/pitch/heading offsets (`MSR/MSP/MSG`).
    ProposedSensorOffsets,
    /// Diagnostic: the proposed geometry with the receive array posed with
    /// the attitude at transmit (instead of at reception).
    ProposedAttitudeAtTransmit,
}

impl Geometry {
    /// A short description for table titles.
    pub fn title(self) -> &'static str {
        match self {
            Geometry::Wobble => "wobble as it is (`wobble_fitness::reference::georeference_beam`)",
            Geometry::Proposed => "with the proposed virtual-concentric-array correction (prototype)",
            Geometry::WobbleStraight => "diagnostic: wobble's exact bistatic straight rays, profile ignored",
            Geometry::ProposedProfileSpeed => {
                "diagnostic: proposed geometry, sound speed at the arrays from the profile"
            }
            Geometry::ProposedHeaveAtTransmit => "diagnostic: proposed geometry, heave frozen at transmit",
            Geometry::ProposedSensorOffsets => {
                "diagnostic: proposed geometry, attitude corrected for the motion sensor offsets"
            }
            Geometry::ProposedAttitudeAtTransmit => {
                "diagnostic: proposed geometry, receive array posed with the attitude at transmit"
            }
        }
    }
}

/// The survey as the geometry wants it.
fn prepare(s: Survey, g: Geometry) -> Survey {
    match g {
        Geometry::Wobble
        | Geometry::Proposed
        | Geometry::ProposedHeaveAtTransmit
        | Geometry::ProposedSensorOffsets
        | Geometry::ProposedAttitudeAtTransmit => s,
        Geometry::WobbleStraight => {
            let (inst, att, nav, pings, _) = s.into_parts();
            Survey::new(inst, att, nav, pings, None).unwrap_or_else(|e| panic!("{e}"))
        }
        Geometry::ProposedProfileSpeed => {
            let (mut inst, att, nav, pings, svp) = s.into_parts();
            if let Some(p) = &svp {
                inst.sound_speed_ms = p.speed_at(inst.ref_below_waterline_m + inst.lever_arm_tx_m.z);
            }
            Survey::new(inst, att, nav, pings, svp).unwrap_or_else(|e| panic!("{e}"))
        }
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
        apply_motion_sensor_offsets: g == Geometry::ProposedSensorOffsets,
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
            failures: 0,
            skipped: Some(why),
        }
    }
}

#[derive(Default)]
struct Acc {
    d: Vec<f64>,
    a: Vec<f64>,
    x: Vec<f64>,
    depth: Vec<f64>,
    within: usize,
    failures: usize,
    pings: usize,
}

impl Acc {
    fn push(&mut self, d: f64, a: f64, x: f64, depth_below_waterline: f64) {
        let tol = (0.001 * depth_below_waterline).max(0.02);
        if d.abs() <= tol && a.abs() <= tol && x.abs() <= tol {
            self.within += 1;
        }
        self.d.push(d);
        self.a.push(a);
        self.x.push(x);
        self.depth.push(depth_below_waterline);
    }

    fn row(self, file: &str, head: u8, tx_depth_max: Option<f64>) -> Row {
        let n = self.d.len();
        Row {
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
            failures: self.failures,
            skipped: None,
        }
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
                for b in s.pings().iter().flat_map(|p| &p.beams) {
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

/// The proposed virtual concentric array: the ray is launched along the
/// single-apex direction `u` for `twtt/2` as now, but from
/// `O = M + δ` instead of the midpoint `M` of the centres, where
/// `d = O_tx − O_rx`, `t̂ = a_tx − (a_tx·u)u`, `r̂ = a_rx − (a_rx·u)u`
/// (the axes' components across the beam) and
/// `t̂·δ = ½ d·t̂`, `r̂·δ = −½ d·r̂`, `u·δ = 0`.
/// Then `(O − O_tx)·t̂ = (O − O_rx)·r̂ = 0` and `u·(2O − O_tx − O_rx) = 0`:
/// for straight rays `O + (c·twtt/2)·u` satisfies the three bistatic
/// equations of interchange §4 to first order in `|d|/range`.
fn proposed(s: &Survey, b: &Beam, g: Geometry) -> Option<DVec3> {
    let (o_tx, a_tx) = pose(s, b.tx_time_s, true)?;
    let (mut o_rx, a_rx) = if g == Geometry::ProposedAttitudeAtTransmit {
        let (o, a) = pose(s, b.tx_time_s, false)?;
        // Same attitude as at transmit, but where the ship is at reception.
        let (n0, e0) = s.navigation().position_at(b.tx_time_s)?;
        let (n1, e1) = s.navigation().position_at(b.rx_time_s())?;
        (o + DVec3::new(n1 - n0, e1 - e0, 0.0), a)
    } else {
        pose(s, b.rx_time_s(), false)?
    };
    if g == Geometry::ProposedHeaveAtTransmit {
        let h0 = s.attitude().sample_at(b.tx_time_s).ok()?.heave_m;
        let h1 = s.attitude().sample_at(b.rx_time_s()).ok()?.heave_m;
        o_rx.z += h1 - h0;
    }
    let u = single_apex_direction(a_tx, a_rx, b.tx_steer_rad.sin(), b.rx_steer_rad.sin()).ok()?;
    let d = o_tx - o_rx;
    let (t, r) = (a_tx - a_tx.dot(u) * u, a_rx - a_rx.dot(u) * u);
    let m = DMat3::from_cols(t, r, u).transpose();
    let delta = if m.determinant().abs() > 1e-9 {
        m.inverse() * DVec3::new(0.5 * d.dot(t), -0.5 * d.dot(r), 0.0)
    } else {
        DVec3::ZERO
    };
    let origin = 0.5 * (o_tx + o_rx) + delta;
    let c = s.installation().sound_speed_ms;
    let one_way = 0.5 * b.twtt_s;
    let horizontal = DVec3::new(u.x, u.y, 0.0);
    let sin_v = horizontal.length();
    let end = match s.svp() {
        Some(p) => trace(p, origin.z, sin_v / c, one_way)?,
        None => trace_straight(origin.z, u.z, one_way, c),
    };
    let dir = if sin_v > 0.0 { horizontal / sin_v } else { DVec3::ZERO };
    Some(DVec3::new(
        origin.x + end.horizontal_m * dir.x,
        origin.y + end.horizontal_m * dir.y,
        end.depth_m,
    ))
}

fn trace(p: &SoundSpeedProfile, z: f64, snell: f64, t: f64) -> Option<wobble_beam::RayEnd> {
    trace_constant_gradient(p, z, snell, t).ok()
}

fn georeference(s: &Survey, b: &Beam, g: Geometry) -> Option<DVec3> {
    match g {
        Geometry::Wobble | Geometry::WobbleStraight => georeference_beam(s, &ErrorParameters::NONE, b).ok(),
        _ => proposed(s, b, g),
    }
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

/// Compares every RX head of a `.all` file with its XYZ 88.
pub fn compare_all(path: &Path, g: Geometry) -> Vec<Row> {
    let file_name = name(path);
    let file = match AllFile::read(path) {
        Ok(f) => f,
        Err(e) => return vec![Row::empty(&file_name, 1, e.to_string())],
    };
    let reads = match read_surveys(path, &options_for(g)) {
        Ok(r) => r,
        Err(e) => return vec![Row::empty(&file_name, 1, e.to_string())],
    };
    let Some(inst) = file.installation_parameters() else {
        return vec![Row::empty(&file_name, 1, "no installation".into())];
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
    let mut rows = Vec::new();
    for r in reads {
        let survey = &prepare(r.survey, g);
        let serial = r.rx_serial.unwrap_or(0) as u16;
        let i = survey.installation();
        let mut acc = Acc::default();
        let mut tx_depth_max = 0.0f64;
        for ping in survey.pings() {
            let counter = (ping.ping % 65_536) as u16;
            let by_head = |h: &wobble_formats::all::AllHeader| h.counter == counter && h.serial == serial;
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
            for b in &ping.beams {
                let Some(xb) = x.beams.get(b.beam as usize).filter(|xb| xb.is_valid()) else {
                    continue;
                };
                let Some(p) = georeference(survey, b, g) else {
                    acc.failures += 1;
                    continue;
                };
                let (along, across) = along_across(p, n0, e0, heading);
                acc.push(
                    (p.z - o_tx.z) - xb.depth_m,
                    across - (xb.across_m + across0),
                    along - (xb.along_m + along0),
                    xb.depth_m + x.tx_transducer_depth_m,
                );
            }
        }
        rows.push(acc.row(&file_name, r.rx_head, Some(tx_depth_max)));
    }
    rows
}

/// Compares every RX transducer of a `.kmall` file with its `#MRZ` x/y/z.
pub fn compare_kmall(path: &Path, g: Geometry) -> Vec<Row> {
    let file_name = name(path);
    let file = match KmallFile::read(path) {
        Ok(f) => f,
        Err(e) => return vec![Row::empty(&file_name, 1, e.to_string())],
    };
    let reads = match read_surveys(path, &options_for(g)) {
        Ok(r) => r,
        Err(e) => {
            let why = e.to_string();
            let why = why.rsplit(": ").next().unwrap_or(&why).to_string();
            return vec![Row::empty(&file_name, 1, why)];
        }
    };
    let fans = file
        .mrz
        .iter()
        .map(|m| u64::from(m.common.rx_fans_per_ping.max(1)))
        .max()
        .unwrap_or(1);
    let mut rows = Vec::new();
    for r in reads {
        let survey = &prepare(r.survey, g);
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
            // The reference point is the motion sensor, at the vessel reference point in these files.
            let ref_z = i.ref_below_waterline_m - att.heave_m;
            let heading = m.ping_info.heading_vessel_deg.to_radians();
            for b in &ping.beams {
                let Some(s) = m.soundings.iter().find(|s| u32::from(s.sounding_index) == b.beam) else {
                    continue;
                };
                let Some(p) = georeference(survey, b, g) else {
                    acc.failures += 1;
                    continue;
                };
                let (along, across) = along_across(p, n0, e0, heading);
                acc.push(
                    (p.z - ref_z) - s.z_re_ref_point_m,
                    across - s.y_re_ref_point_m,
                    along - s.x_re_ref_point_m,
                    m.depth_below_waterline(s),
                );
            }
        }
        rows.push(acc.row(&file_name, r.rx_head, None));
    }
    rows
}

/// Every `.all` and `.kmall` file of `dir` (its `all/` and `kmall/` folders), sorted.
pub fn compare_dir(dir: &Path, g: Geometry) -> Vec<Row> {
    let mut rows = Vec::new();
    for (sub, f) in [
        ("all", compare_all as fn(&Path, Geometry) -> Vec<Row>),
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
