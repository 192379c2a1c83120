//! Kongsberg `.kmall` datagrams (KMALL format, Kongsberg document 410224,
//! revisions F–J).
//!
//! Every datagram starts with the 20-byte header `u32 numBytesDgm |
//! "#XXX" | u8 dgmVersion | u8 systemID | u16 echoSounderID | u32 time_sec |
//! u32 time_nanosec` and ends with a repeat of `numBytesDgm`; [`KmallReader`]
//! checks that the two lengths agree, skips damaged datagrams with a
//! [`Warning`] and re-synchronises after damaged framing.
//!
//! `#MRZ` is walked with the byte counts recorded in the datagram
//! (`numBytesCmnPart`, `numBytesInfoData`, `numBytesPerTxSector`,
//! `numBytesRxInfo`, `numBytesPerClass`, `numBytesPerSounding`), never with
//! fixed offsets, so datagram versions 0 (Rev F), 1–2 (Rev G/H) and 3
//! (Rev I/J) all decode; fields a version lacks are `None`.
//!
//! Units as in the file and named by field suffix: degrees, metres,
//! seconds; times are `f64` seconds since 1970-01-01 (header time, leap
//! seconds ignored as Kongsberg does).
//!
//! Decoded: `#MRZ`, `#SKM`, `#IIP`, `#SPO`, `#SVP`. Other types are framed,
//! checked and counted.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufReader, Read, Seek};
use std::path::{Path, PathBuf};

use glam::DVec3;
use serde::Serialize;

use crate::cursor::{Cursor, Endian};
use crate::framing::{FrameReader, Framing, Verdict};
use crate::{FormatError, Warning};

/// Size of the datagram header.
pub const HEADER_LEN: usize = 20;

/// The header of every `.kmall` datagram.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KmallHeader {
    /// Byte offset of the datagram in the file.
    pub offset: u64,
    /// `numBytesDgm`: whole datagram length, both length fields included.
    pub num_bytes: u32,
    /// Type, e.g. `*b"#MRZ"`.
    pub datagram_type: [u8; 4],
    /// `dgmVersion`.
    pub version: u8,
    /// `systemID`.
    pub system_id: u8,
    /// `echoSounderID`, e.g. 2040, 2042, 712.
    pub echo_sounder_id: u16,
    /// `time_sec`.
    pub time_sec: u32,
    /// `time_nanosec`.
    pub time_nanosec: u32,
}

impl KmallHeader {
    /// Datagram time, s since epoch.
    pub fn time(&self) -> f64 {
        f64::from(self.time_sec) + f64::from(self.time_nanosec) * 1e-9
    }

    /// Type as text, e.g. `"#MRZ"`.
    pub fn type_name(&self) -> String {
        String::from_utf8_lossy(&self.datagram_type).into_owned()
    }

    /// Type and version as counted by [`crate::inspect()`], e.g. `"#MRZ(v3)"`.
    pub fn versioned_name(&self) -> String {
        format!("{}(v{})", self.type_name(), self.version)
    }
}

/// `#MRZ` common part (`EMdgmMbody`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MrzCommon {
    /// `numOfDgms` of the partition.
    pub num_of_dgms: u16,
    /// `dgmNum` of the partition.
    pub dgm_num: u16,
    /// `pingCnt`.
    pub ping_cnt: u16,
    /// `rxFansPerPing`.
    pub rx_fans_per_ping: u8,
    /// `rxFanIndex`.
    pub rx_fan_index: u8,
    /// `swathsPerPing`.
    pub swaths_per_ping: u8,
    /// `swathAlongPosition`.
    pub swath_along_position: u8,
    /// `txTransducerInd`.
    pub tx_transducer_ind: u8,
    /// `rxTransducerInd`.
    pub rx_transducer_ind: u8,
    /// `numRxTransducers`.
    pub num_rx_transducers: u8,
    /// `algorithmType`.
    pub algorithm_type: u8,
}

/// `#MRZ` ping info (`EMdgmMRZ_pingInfo`), the fields needed downstream.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MrzPingInfo {
    /// `pingRate_Hz`.
    pub ping_rate_hz: f64,
    /// `beamSpacing`.
    pub beam_spacing: u8,
    /// `depthMode`.
    pub depth_mode: u8,
    /// `detectionMode`.
    pub detection_mode: u8,
    /// `pulseForm`.
    pub pulse_form: u8,
    /// `frequencyMode_Hz`.
    pub frequency_mode_hz: f64,
    /// `absCoeff_dBPerkm`.
    pub abs_coeff_db_per_km: f64,
    /// `modeAndStabilisation`.
    pub mode_and_stabilisation: u8,
    /// `yawAngle_deg`.
    pub yaw_angle_deg: f64,
    /// `numTxSectors`.
    pub num_tx_sectors: u16,
    /// `numBytesPerTxSector`.
    pub num_bytes_per_tx_sector: u16,
    /// `headingVessel_deg`.
    pub heading_vessel_deg: f64,
    /// `soundSpeedAtTxDepth_mPerSec`.
    pub sound_speed_at_tx_depth_m_per_sec: f64,
    /// `txTransducerDepth_m`.
    pub tx_transducer_depth_m: f64,
    /// `z_waterLevelReRefPoint_m`.
    pub z_water_level_re_ref_point_m: f64,
    /// `x_kmallToall_m`.
    pub x_kmall_to_all_m: f64,
    /// `y_kmallToall_m`.
    pub y_kmall_to_all_m: f64,
    /// `latLongInfo`.
    pub lat_long_info: u8,
    /// `posSensorStatus`.
    pub pos_sensor_status: u8,
    /// `attitudeSensorStatus`.
    pub attitude_sensor_status: u8,
    /// `latitude_deg`.
    pub latitude_deg: f64,
    /// `longitude_deg`.
    pub longitude_deg: f64,
    /// `ellipsoidHeightReRefPoint_m`.
    pub ellipsoid_height_re_ref_point_m: f64,
    /// `bsCorrectionOffset_dB` (Rev G and later).
    pub bs_correction_offset_db: Option<f64>,
    /// `lambertsLawApplied` (Rev G and later).
    pub lamberts_law_applied: Option<u8>,
    /// `iceWindow` (Rev G and later).
    pub ice_window: Option<u8>,
    /// `activeModes` (Rev H and later).
    pub active_modes: Option<u16>,
}

/// `#MRZ` transmit sector (`EMdgmMRZ_txSectorInfo`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MrzTxSector {
    /// `txSectorNumb`.
    pub tx_sector_numb: u8,
    /// `txArrNumber`.
    pub tx_arr_number: u8,
    /// `txSubArray`.
    pub tx_sub_array: u8,
    /// `sectorTransmitDelay_sec`: delay of this sector re the first TX pulse.
    pub sector_transmit_delay_sec: f64,
    /// `tiltAngleReTx_deg`: along-ship steering re the TX array.
    pub tilt_angle_re_tx_deg: f64,
    /// `txNominalSourceLevel_dB`.
    pub tx_nominal_source_level_db: f64,
    /// `txFocusRange_m`.
    pub tx_focus_range_m: f64,
    /// `centreFreq_Hz`.
    pub centre_freq_hz: f64,
    /// `signalBandWidth_Hz`.
    pub signal_band_width_hz: f64,
    /// `totalSignalLength_sec`.
    pub total_signal_length_sec: f64,
    /// `pulseShading`.
    pub pulse_shading: u8,
    /// `signalWaveForm`.
    pub signal_wave_form: u8,
    /// `highVoltageLevel_dB` (Rev G and later).
    pub high_voltage_level_db: Option<f64>,
    /// `sectorTrackingCorr_dB` (Rev G and later).
    pub sector_tracking_corr_db: Option<f64>,
    /// `effectiveSignalLength_sec` (Rev G and later).
    pub effective_signal_length_sec: Option<f64>,
}

/// `#MRZ` receiver info (`EMdgmMRZ_rxInfo`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MrzRxInfo {
    /// `numSoundingsMaxMain`.
    pub num_soundings_max_main: u16,
    /// `numSoundingsValidMain`.
    pub num_soundings_valid_main: u16,
    /// `numBytesPerSounding`.
    pub num_bytes_per_sounding: u16,
    /// `WCSampleRate`.
    pub wc_sample_rate: f64,
    /// `seabedImageSampleRate`.
    pub seabed_image_sample_rate: f64,
    /// `BSnormal_dB`.
    pub bs_normal_db: f64,
    /// `BSoblique_dB`.
    pub bs_oblique_db: f64,
    /// `extraDetectionAlarmFlag`.
    pub extra_detection_alarm_flag: u16,
    /// `numExtraDetections`.
    pub num_extra_detections: u16,
    /// `numExtraDetectionClasses`.
    pub num_extra_detection_classes: u16,
    /// `numBytesPerClass`.
    pub num_bytes_per_class: u16,
}

/// `#MRZ` extra detection class (`EMdgmMRZ_extraDetClassInfo`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MrzExtraDetClass {
    /// `numExtraDetInClass`.
    pub num_extra_det_in_class: u16,
    /// `alarmFlag`.
    pub alarm_flag: u8,
}

/// One `#MRZ` sounding (`EMdgmMRZ_sounding`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MrzSounding {
    /// `soundingIndex`.
    pub sounding_index: u16,
    /// `txSectorNumb`: index into [`Mrz::tx_sectors`].
    pub tx_sector_numb: u8,
    /// `detectionType`: 0 normal, 1 extra detection, 2 rejected.
    pub detection_type: u8,
    /// `detectionMethod`: 0 no valid detection, 1 amplitude, 2 phase.
    pub detection_method: u8,
    /// `rejectionInfo1`.
    pub rejection_info1: u8,
    /// `rejectionInfo2`.
    pub rejection_info2: u8,
    /// `postProcessingInfo`.
    pub post_processing_info: u8,
    /// `detectionClass`.
    pub detection_class: u8,
    /// `detectionConfidenceLevel`.
    pub detection_confidence_level: u8,
    /// `rangeFactor`.
    pub range_factor: f32,
    /// `qualityFactor`.
    pub quality_factor: f32,
    /// `detectionUncertaintyVer_m`.
    pub detection_uncertainty_ver_m: f32,
    /// `detectionUncertaintyHor_m`.
    pub detection_uncertainty_hor_m: f32,
    /// `detectionWindowLength_sec`.
    pub detection_window_length_sec: f32,
    /// `echoLength_sec`.
    pub echo_length_sec: f32,
    /// `WCBeamNumb`.
    pub wc_beam_numb: u16,
    /// `WCrange_samples`.
    pub wc_range_samples: u16,
    /// `WCNomBeamAngleAcross_deg`.
    pub wc_nom_beam_angle_across_deg: f32,
    /// `meanAbsCoeff_dBPerkm`.
    pub mean_abs_coeff_db_per_km: f32,
    /// `reflectivity1_dB`.
    pub reflectivity1_db: f32,
    /// `reflectivity2_dB`.
    pub reflectivity2_db: f32,
    /// `beamAngleReRx_deg`: beam pointing angle re the RX array.
    pub beam_angle_re_rx_deg: f64,
    /// `beamAngleCorrection_deg`.
    pub beam_angle_correction_deg: f64,
    /// `twoWayTravelTime_sec`.
    pub two_way_travel_time_sec: f64,
    /// `twoWayTravelTimeCorrection_sec`.
    pub two_way_travel_time_correction_sec: f64,
    /// `deltaLatitude_deg`.
    pub delta_latitude_deg: f64,
    /// `deltaLongitude_deg`.
    pub delta_longitude_deg: f64,
    /// `z_reRefPoint_m` (positive down).
    pub z_re_ref_point_m: f64,
    /// `y_reRefPoint_m` (positive starboard).
    pub y_re_ref_point_m: f64,
    /// `x_reRefPoint_m` (positive forward).
    pub x_re_ref_point_m: f64,
    /// `beamIncAngleAdj_deg`.
    pub beam_inc_angle_adj_deg: f32,
    /// `realTimeCleanInfo`.
    pub real_time_clean_info: u16,
    /// `SIstartRange_samples`.
    pub si_start_range_samples: u16,
    /// `SIcentreSample`.
    pub si_centre_sample: u16,
    /// `SInumSamples`.
    pub si_num_samples: u16,
}

impl MrzSounding {
    /// A normal (not extra, not rejected) detection with a valid method.
    pub fn is_valid_main(&self) -> bool {
        self.detection_type == 0 && self.detection_method != 0
    }

    /// An extra detection.
    pub fn is_extra(&self) -> bool {
        self.detection_type == 1
    }
}

/// `#MRZ`: multibeam raw range and depth for one RX fan / swath.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mrz {
    /// Datagram header (time = midpoint of first TX pulse).
    pub header: KmallHeader,
    /// Partition and common part.
    pub common: MrzCommon,
    /// Ping info.
    pub ping_info: MrzPingInfo,
    /// Transmit sectors.
    pub tx_sectors: Vec<MrzTxSector>,
    /// Receiver info.
    pub rx_info: MrzRxInfo,
    /// Extra detection classes.
    pub extra_det_classes: Vec<MrzExtraDetClass>,
    /// `numSoundingsMaxMain + numExtraDetections` soundings, main first.
    pub soundings: Vec<MrzSounding>,
}

impl Mrz {
    /// Depth of sounding `s` below the water line: `z_reRefPoint_m − z_waterLevelReRefPoint_m`.
    pub fn depth_below_waterline(&self, s: &MrzSounding) -> f64 {
        s.z_re_ref_point_m - self.ping_info.z_water_level_re_ref_point_m
    }

    /// Transmit time of sector `i` (header time + `sectorTransmitDelay_sec`).
    pub fn sector_transmit_time(&self, i: usize) -> Option<f64> {
        self.tx_sectors
            .get(i)
            .map(|s| self.header.time() + s.sector_transmit_delay_sec)
    }

    /// The `numSoundingsMaxMain` main soundings.
    pub fn main_soundings(&self) -> &[MrzSounding] {
        let n = usize::from(self.rx_info.num_soundings_max_main).min(self.soundings.len());
        self.soundings.get(..n).unwrap_or(&[])
    }

    /// The `numExtraDetections` extra-detection soundings that follow the
    /// main ones (valid ones have `detectionType` 1, rejected ones 2).
    pub fn extra_soundings(&self) -> &[MrzSounding] {
        let n = usize::from(self.rx_info.num_soundings_max_main).min(self.soundings.len());
        self.soundings.get(n..).unwrap_or(&[])
    }

    /// Number of extra-detection soundings in the datagram.
    pub fn num_extra_detections(&self) -> usize {
        self.extra_soundings().len()
    }
}

/// One KM binary attitude sample of `#SKM` (`KMbinary` + `KMdelayedHeave`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SkmSample {
    /// Sample time, s since epoch (KMB `time_sec` + `time_nanosec`).
    pub time: f64,
    /// KMB `status` word.
    pub status: u32,
    /// `latitude_deg`.
    pub latitude_deg: f64,
    /// `longitude_deg`.
    pub longitude_deg: f64,
    /// `ellipsoidHeight_m`.
    pub ellipsoid_height_m: f64,
    /// `roll_deg`.
    pub roll_deg: f64,
    /// `pitch_deg`.
    pub pitch_deg: f64,
    /// `heading_deg`.
    pub heading_deg: f64,
    /// `heave_m` (positive up in KMB).
    pub heave_m: f64,
    /// `rollRate`, deg/s.
    pub roll_rate_deg_s: f64,
    /// `pitchRate`, deg/s.
    pub pitch_rate_deg_s: f64,
    /// `yawRate`, deg/s.
    pub yaw_rate_deg_s: f64,
    /// `velNorth`, `velEast`, `velDown`, m/s.
    pub velocity_ned_m_s: DVec3,
    /// `northAcceleration`, `eastAcceleration`, `downAcceleration`, m/s².
    pub acceleration_ned_m_s2: DVec3,
    /// Delayed heave sample time and value (m), when present.
    pub delayed_heave: Option<(f64, f64)>,
}

/// `#SKM`: a block of KM binary attitude samples from one sensor.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Skm {
    /// Datagram header.
    pub header: KmallHeader,
    /// `sensorSystem` (attitude system number).
    pub sensor_system: u8,
    /// `sensorStatus`.
    pub sensor_status: u8,
    /// `sensorInputFormat`.
    pub sensor_input_format: u16,
    /// `sensorDataContents` mask.
    pub sensor_data_contents: u16,
    /// Samples.
    pub samples: Vec<SkmSample>,
}

/// `#SPO`: position.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Spo {
    /// Datagram header.
    pub header: KmallHeader,
    /// `sensorSystem`.
    pub sensor_system: u16,
    /// `sensorStatus`.
    pub sensor_status: u16,
    /// Time from the position sensor, s since epoch.
    pub time_from_sensor: f64,
    /// `posFixQuality_m`.
    pub pos_fix_quality_m: f64,
    /// `correctedLat_deg`.
    pub corrected_lat_deg: f64,
    /// `correctedLong_deg`.
    pub corrected_long_deg: f64,
    /// `speedOverGround_mPerSec`.
    pub speed_over_ground_m_per_sec: f64,
    /// `courseOverGround_deg`.
    pub course_over_ground_deg: f64,
    /// `ellipsoidHeightReRefPoint_m`.
    pub ellipsoid_height_re_ref_point_m: f64,
    /// Raw sensor text.
    pub pos_data_from_sensor: String,
}

/// One `#SVP` point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SvpPoint {
    /// `depth_m`.
    pub depth_m: f64,
    /// `soundVelocity_mPerSec`.
    pub sound_velocity_m_per_sec: f64,
    /// `temp_C`.
    pub temp_c: f64,
    /// `salinity`.
    pub salinity: f64,
}

/// `#SVP`: sound velocity profile.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Svp {
    /// Datagram header.
    pub header: KmallHeader,
    /// `sensorFormat`, e.g. `"S00"`.
    pub sensor_format: String,
    /// Profile time, s since epoch.
    pub profile_time: f64,
    /// `latitude_deg`.
    pub latitude_deg: f64,
    /// `longitude_deg`.
    pub longitude_deg: f64,
    /// Points.
    pub points: Vec<SvpPoint>,
}

/// One transducer of `#IIP` (`TRAI_TX1`, `TRAI_RX1`, `TRAI_HD1` …).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IipTransducer {
    /// Entry name, e.g. `"TRAI_TX1"`.
    pub name: String,
    /// Serial number `N`.
    pub serial: Option<u32>,
    /// Lever arm `X/Y/Z`, m.
    pub position_m: DVec3,
    /// Mount roll `R`, degrees.
    pub roll_deg: f64,
    /// Mount pitch `P`, degrees.
    pub pitch_deg: f64,
    /// Mount heading `H`, degrees.
    pub heading_deg: f64,
}

/// `#IIP`: installation parameters as text.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Iip {
    /// Datagram header.
    pub header: KmallHeader,
    /// `info`.
    pub info: u16,
    /// `status`.
    pub status: u16,
    /// The raw text.
    pub text: String,
    /// `KEY:value` (or `KEY=value`) entries in file order.
    pub entries: Vec<(String, String)>,
}

impl Iip {
    /// Splits the text into `KEY:value` entries (comma or newline separated).
    pub fn parse_text(text: &str) -> Vec<(String, String)> {
        text.split([',', '\n', '\r'])
            .filter_map(|item| {
                let item = item.trim();
                if item.is_empty() {
                    return None;
                }
                // Key ends at the first ':' or '=' (e.g. `IP=1.2.3.4:mask`).
                let cut = item.find([':', '='])?;
                let (k, v) = (item.get(..cut)?, item.get(cut + 1..)?);
                Some((k.trim().to_string(), v.trim().to_string()))
            })
            .collect()
    }

    /// The value of entry `key`.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.entries.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    /// The `a=b;c=d` fields of entry `key`.
    pub fn fields(&self, key: &str) -> Vec<(String, String)> {
        self.get(key)
            .map(|v| {
                v.split(';')
                    .filter_map(|f| {
                        let (a, b) = f.split_once('=')?;
                        Some((a.trim().to_string(), b.trim().to_string()))
                    })
                    .collect()
            })
            .unwrap_or_default()
    }

    /// Transducer entry `name` (e.g. `"TRAI_TX1"`, `"TRAI_RX1"`, `"TRAI_HD1"`).
    pub fn transducer(&self, name: &str) -> Option<IipTransducer> {
        let f = self.fields(name);
        let g = |k: &str| f.iter().find(|(a, _)| a == k).and_then(|(_, b)| b.parse::<f64>().ok());
        Some(IipTransducer {
            name: name.to_string(),
            serial: f.iter().find(|(a, _)| a == "N").and_then(|(_, b)| b.parse().ok()),
            position_m: DVec3::new(g("X")?, g("Y")?, g("Z")?),
            roll_deg: g("R").unwrap_or(0.0),
            pitch_deg: g("P").unwrap_or(0.0),
            heading_deg: g("H").unwrap_or(0.0),
        })
    }

    /// All `TRAI_*` transducer entries.
    pub fn transducers(&self) -> Vec<IipTransducer> {
        self.entries
            .iter()
            .filter(|(k, _)| k.starts_with("TRAI_"))
            .filter_map(|(k, _)| self.transducer(k))
            .collect()
    }

    /// Water line `EMXI:SWLZ`, m.
    pub fn waterline_m(&self) -> Option<f64> {
        self.fields("EMXI")
            .iter()
            .find(|(a, _)| a == "SWLZ")
            .and_then(|(_, b)| b.parse().ok())
    }

    /// Sonar model text `EMXV`, e.g. `"EM2042"`.
    pub fn model(&self) -> Option<&str> {
        self.get("EMXV")
    }
}

/// A decoded `.kmall` datagram.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub enum KmallDatagram {
    /// `#MRZ`
    Mrz(Box<Mrz>),
    /// `#SKM`
    Skm(Skm),
    /// `#SPO`
    Spo(Spo),
    /// `#SVP`
    Svp(Svp),
    /// `#IIP`
    Iip(Iip),
    /// Any other type: framed and checked, not decoded.
    Other(KmallHeader),
}

impl KmallDatagram {
    /// The header.
    pub fn header(&self) -> &KmallHeader {
        match self {
            KmallDatagram::Mrz(d) => &d.header,
            KmallDatagram::Skm(d) => &d.header,
            KmallDatagram::Spo(d) => &d.header,
            KmallDatagram::Svp(d) => &d.header,
            KmallDatagram::Iip(d) => &d.header,
            KmallDatagram::Other(h) => h,
        }
    }
}

/// `.kmall` framing rules.
#[derive(Debug, Clone, Copy)]
pub(crate) struct KmallFraming;

fn plausible_type(t: &[u8]) -> bool {
    t.len() == 4 && t[0] == b'#' && t[1..].iter().all(|c| c.is_ascii_uppercase() || c.is_ascii_digit())
}

impl Framing for KmallFraming {
    const HEAD: usize = 8;
    const UNIT: &'static str = "datagram";

    fn total_len(&self, head: &[u8]) -> Option<u64> {
        let len = u32::from_le_bytes(*head.first_chunk::<4>()?);
        if !plausible_type(head.get(4..8)?) || (len as usize) < HEADER_LEN + 4 {
            return None;
        }
        Some(u64::from(len))
    }

    fn verify(&self, dgm: &[u8], _offset: u64) -> Verdict {
        let n = dgm.len();
        let lead = dgm.first_chunk::<4>().map(|b| u32::from_le_bytes(*b));
        let trail = dgm
            .get(n.saturating_sub(4)..)
            .and_then(|b| b.first_chunk::<4>())
            .map(|b| u32::from_le_bytes(*b));
        if lead.is_none() || lead != trail {
            return Verdict::Resync(format!(
                "{}: trailing length {:?} differs from leading length {:?}",
                String::from_utf8_lossy(dgm.get(4..8).unwrap_or(&[])),
                trail,
                lead
            ));
        }
        Verdict::Ok
    }
}

fn label(t: &[u8; 4]) -> &'static str {
    match t {
        b"#MRZ" => "#MRZ",
        b"#SKM" => "#SKM",
        b"#SPO" => "#SPO",
        b"#SVP" => "#SVP",
        b"#IIP" => "#IIP",
        _ => ".kmall datagram",
    }
}

/// Decodes one complete, framed datagram (`dgm` from the leading to the
/// trailing length). `offset` is its position in the file, used in errors.
pub fn decode_datagram(dgm: &[u8], offset: u64) -> Result<KmallDatagram, FormatError> {
    let t: [u8; 4] = dgm
        .get(4..8)
        .and_then(|b| b.first_chunk::<4>())
        .copied()
        .unwrap_or(*b"????");
    let mut c = Cursor::new(dgm, offset, Endian::Little, label(&t));
    let num_bytes = c.u32("numBytesDgm")?;
    c.skip(4, "dgmType")?;
    let header = KmallHeader {
        offset,
        num_bytes,
        datagram_type: t,
        version: c.u8("dgmVersion")?,
        system_id: c.u8("systemID")?,
        echo_sounder_id: c.u16("echoSounderID")?,
        time_sec: c.u32("time_sec")?,
        time_nanosec: c.u32("time_nanosec")?,
    };
    let body_len = dgm.len().saturating_sub(HEADER_LEN + 4);
    let mut b = c.sub(body_len, "body")?;
    Ok(match &t {
        b"#MRZ" => KmallDatagram::Mrz(Box::new(decode_mrz(header, &mut b)?)),
        b"#SKM" => KmallDatagram::Skm(decode_skm(header, &mut b)?),
        b"#SPO" => KmallDatagram::Spo(decode_spo(header, &mut b)?),
        b"#SVP" => KmallDatagram::Svp(decode_svp(header, &mut b)?),
        b"#IIP" => KmallDatagram::Iip(decode_iip(header, &mut b)?),
        _ => KmallDatagram::Other(header),
    })
}

/// Reads a `u16` size field at the cursor without consuming it and returns a
/// sub-cursor of that many bytes (the size counts itself).
fn sized_block<'a>(b: &mut Cursor<'a>, field: &'static str, min: usize) -> Result<Cursor<'a>, FormatError> {
    let mut peek = b.clone();
    let n = peek.u16(field)? as usize;
    if n < min {
        return Err(b.invalid(field, format!("{n} bytes is less than the {min} this block needs")));
    }
    b.sub(n, field)
}

fn f(c: &mut Cursor<'_>, field: &'static str) -> Result<f64, FormatError> {
    Ok(f64::from(c.f32(field)?))
}

fn decode_mrz(header: KmallHeader, b: &mut Cursor<'_>) -> Result<Mrz, FormatError> {
    let num_of_dgms = b.u16("numOfDgms")?;
    let dgm_num = b.u16("dgmNum")?;
    let mut cm = sized_block(b, "numBytesCmnPart", 12)?;
    cm.skip(2, "numBytesCmnPart")?;
    let common = MrzCommon {
        num_of_dgms,
        dgm_num,
        ping_cnt: cm.u16("pingCnt")?,
        rx_fans_per_ping: cm.u8("rxFansPerPing")?,
        rx_fan_index: cm.u8("rxFanIndex")?,
        swaths_per_ping: cm.u8("swathsPerPing")?,
        swath_along_position: cm.u8("swathAlongPosition")?,
        tx_transducer_ind: cm.u8("txTransducerInd")?,
        rx_transducer_ind: cm.u8("rxTransducerInd")?,
        num_rx_transducers: cm.u8("numRxTransducers")?,
        algorithm_type: cm.u8("algorithmType")?,
    };

    // Ping info: fields up to ellipsoidHeightReRefPoint_m exist in every revision.
    let mut p = sized_block(b, "numBytesInfoData", 4)?;
    p.skip(4, "numBytesInfoData/padding0")?;
    let ping_rate_hz = f(&mut p, "pingRate_Hz")?;
    let beam_spacing = p.u8("beamSpacing")?;
    let depth_mode = p.u8("depthMode")?;
    p.skip(2, "subDepthMode/distanceBtwSwath")?;
    let detection_mode = p.u8("detectionMode")?;
    let pulse_form = p.u8("pulseForm")?;
    p.skip(2, "padding1")?;
    let frequency_mode_hz = f(&mut p, "frequencyMode_Hz")?;
    p.skip(4 * 5, "freqRangeLowLim_Hz..maxEffTxBandWidth_Hz")?;
    let abs_coeff_db_per_km = f(&mut p, "absCoeff_dBPerkm")?;
    p.skip(4 * 4 + 2 * 2, "portSectorEdge_deg..starbMeanCov_m")?;
    let mode_and_stabilisation = p.u8("modeAndStabilisation")?;
    p.skip(1 + 2 + 4, "runtimeFilter1..pipeTrackingStatus")?;
    p.skip(4 * 3 + 2 + 2, "transmitArraySizeUsed_deg..padding2")?;
    let yaw_angle_deg = f(&mut p, "yawAngle_deg")?;
    let num_tx_sectors = p.u16("numTxSectors")?;
    let num_bytes_per_tx_sector = p.u16("numBytesPerTxSector")?;
    let heading_vessel_deg = f(&mut p, "headingVessel_deg")?;
    let sound_speed_at_tx_depth_m_per_sec = f(&mut p, "soundSpeedAtTxDepth_mPerSec")?;
    let tx_transducer_depth_m = f(&mut p, "txTransducerDepth_m")?;
    let z_water_level_re_ref_point_m = f(&mut p, "z_waterLevelReRefPoint_m")?;
    let x_kmall_to_all_m = f(&mut p, "x_kmallToall_m")?;
    let y_kmall_to_all_m = f(&mut p, "y_kmallToall_m")?;
    let lat_long_info = p.u8("latLongInfo")?;
    let pos_sensor_status = p.u8("posSensorStatus")?;
    let attitude_sensor_status = p.u8("attitudeSensorStatus")?;
    p.skip(1, "padding3")?;
    let latitude_deg = p.f64("latitude_deg")?;
    let longitude_deg = p.f64("longitude_deg")?;
    let ellipsoid_height_re_ref_point_m = f(&mut p, "ellipsoidHeightReRefPoint_m")?;
    let bs_correction_offset_db = p.f32("bsCorrectionOffset_dB").ok().map(f64::from);
    let lamberts_law_applied = p.u8("lambertsLawApplied").ok();
    let ice_window = p.u8("iceWindow").ok();
    let active_modes = p.u16("activeModes").ok();
    let ping_info = MrzPingInfo {
        ping_rate_hz,
        beam_spacing,
        depth_mode,
        detection_mode,
        pulse_form,
        frequency_mode_hz,
        abs_coeff_db_per_km,
        mode_and_stabilisation,
        yaw_angle_deg,
        num_tx_sectors,
        num_bytes_per_tx_sector,
        heading_vessel_deg,
        sound_speed_at_tx_depth_m_per_sec,
        tx_transducer_depth_m,
        z_water_level_re_ref_point_m,
        x_kmall_to_all_m,
        y_kmall_to_all_m,
        lat_long_info,
        pos_sensor_status,
        attitude_sensor_status,
        latitude_deg,
        longitude_deg,
        ellipsoid_height_re_ref_point_m,
        bs_correction_offset_db,
        lamberts_law_applied,
        ice_window,
        active_modes,
    };

    let nsec = usize::from(num_tx_sectors);
    let sec_len = usize::from(num_bytes_per_tx_sector);
    if nsec > 0 && sec_len < 36 {
        return Err(b.invalid(
            "numBytesPerTxSector",
            format!("{sec_len} bytes is less than the 36 a sector needs"),
        ));
    }
    b.check_count(nsec, sec_len, "txSectorInfo")?;
    let mut tx_sectors = Vec::with_capacity(nsec);
    for _ in 0..nsec {
        let mut s = b.sub(sec_len, "txSectorInfo")?;
        let tx_sector_numb = s.u8("txSectorNumb")?;
        let tx_arr_number = s.u8("txArrNumber")?;
        let tx_sub_array = s.u8("txSubArray")?;
        s.skip(1, "padding0")?;
        tx_sectors.push(MrzTxSector {
            tx_sector_numb,
            tx_arr_number,
            tx_sub_array,
            sector_transmit_delay_sec: f(&mut s, "sectorTransmitDelay_sec")?,
            tilt_angle_re_tx_deg: f(&mut s, "tiltAngleReTx_deg")?,
            tx_nominal_source_level_db: f(&mut s, "txNominalSourceLevel_dB")?,
            tx_focus_range_m: f(&mut s, "txFocusRange_m")?,
            centre_freq_hz: f(&mut s, "centreFreq_Hz")?,
            signal_band_width_hz: f(&mut s, "signalBandWidth_Hz")?,
            total_signal_length_sec: f(&mut s, "totalSignalLength_sec")?,
            pulse_shading: s.u8("pulseShading")?,
            signal_wave_form: s.u8("signalWaveForm")?,
            high_voltage_level_db: s
                .skip(2, "padding1")
                .and_then(|_| s.f32("highVoltageLevel_dB"))
                .ok()
                .map(f64::from),
            sector_tracking_corr_db: s.f32("sectorTrackingCorr_dB").ok().map(f64::from),
            effective_signal_length_sec: s.f32("effectiveSignalLength_sec").ok().map(f64::from),
        });
    }

    let mut r = sized_block(b, "numBytesRxInfo", 32)?;
    r.skip(2, "numBytesRxInfo")?;
    let rx_info = MrzRxInfo {
        num_soundings_max_main: r.u16("numSoundingsMaxMain")?,
        num_soundings_valid_main: r.u16("numSoundingsValidMain")?,
        num_bytes_per_sounding: r.u16("numBytesPerSounding")?,
        wc_sample_rate: f(&mut r, "WCSampleRate")?,
        seabed_image_sample_rate: f(&mut r, "seabedImageSampleRate")?,
        bs_normal_db: f(&mut r, "BSnormal_dB")?,
        bs_oblique_db: f(&mut r, "BSoblique_dB")?,
        extra_detection_alarm_flag: r.u16("extraDetectionAlarmFlag")?,
        num_extra_detections: r.u16("numExtraDetections")?,
        num_extra_detection_classes: r.u16("numExtraDetectionClasses")?,
        num_bytes_per_class: r.u16("numBytesPerClass")?,
    };

    let ncls = usize::from(rx_info.num_extra_detection_classes);
    let cls_len = usize::from(rx_info.num_bytes_per_class);
    if ncls > 0 && cls_len < 4 {
        return Err(b.invalid("numBytesPerClass", format!("{cls_len} bytes is less than 4")));
    }
    b.check_count(ncls, cls_len, "extraDetClassInfo")?;
    let mut extra_det_classes = Vec::with_capacity(ncls);
    for _ in 0..ncls {
        let mut s = b.sub(cls_len, "extraDetClassInfo")?;
        let num_extra_det_in_class = s.u16("numExtraDetInClass")?;
        s.skip(1, "padding")?;
        extra_det_classes.push(MrzExtraDetClass {
            num_extra_det_in_class,
            alarm_flag: s.u8("alarmFlag")?,
        });
    }

    let nsnd = usize::from(rx_info.num_soundings_max_main) + usize::from(rx_info.num_extra_detections);
    let snd_len = usize::from(rx_info.num_bytes_per_sounding);
    if nsnd > 0 && snd_len < 120 {
        return Err(b.invalid(
            "numBytesPerSounding",
            format!("{snd_len} bytes is less than the 120 a sounding needs"),
        ));
    }
    b.check_count(nsnd, snd_len, "sounding")?;
    let mut soundings = Vec::with_capacity(nsnd);
    for _ in 0..nsnd {
        let mut s = b.sub(snd_len, "sounding")?;
        soundings.push(decode_sounding(&mut s)?);
    }
    // Seabed image samples follow; not decoded.
    Ok(Mrz {
        header,
        common,
        ping_info,
        tx_sectors,
        rx_info,
        extra_det_classes,
        soundings,
    })
}

fn decode_sounding(s: &mut Cursor<'_>) -> Result<MrzSounding, FormatError> {
    let sounding_index = s.u16("soundingIndex")?;
    let tx_sector_numb = s.u8("txSectorNumb")?;
    let detection_type = s.u8("detectionType")?;
    let detection_method = s.u8("detectionMethod")?;
    let rejection_info1 = s.u8("rejectionInfo1")?;
    let rejection_info2 = s.u8("rejectionInfo2")?;
    let post_processing_info = s.u8("postProcessingInfo")?;
    let detection_class = s.u8("detectionClass")?;
    let detection_confidence_level = s.u8("detectionConfidenceLevel")?;
    s.skip(2, "padding")?;
    let range_factor = s.f32("rangeFactor")?;
    let quality_factor = s.f32("qualityFactor")?;
    let detection_uncertainty_ver_m = s.f32("detectionUncertaintyVer_m")?;
    let detection_uncertainty_hor_m = s.f32("detectionUncertaintyHor_m")?;
    let detection_window_length_sec = s.f32("detectionWindowLength_sec")?;
    let echo_length_sec = s.f32("echoLength_sec")?;
    let wc_beam_numb = s.u16("WCBeamNumb")?;
    let wc_range_samples = s.u16("WCrange_samples")?;
    let wc_nom_beam_angle_across_deg = s.f32("WCNomBeamAngleAcross_deg")?;
    let mean_abs_coeff_db_per_km = s.f32("meanAbsCoeff_dBPerkm")?;
    let reflectivity1_db = s.f32("reflectivity1_dB")?;
    let reflectivity2_db = s.f32("reflectivity2_dB")?;
    s.skip(4 * 4, "receiverSensitivityApplied_dB..TVG_dB")?;
    Ok(MrzSounding {
        sounding_index,
        tx_sector_numb,
        detection_type,
        detection_method,
        rejection_info1,
        rejection_info2,
        post_processing_info,
        detection_class,
        detection_confidence_level,
        range_factor,
        quality_factor,
        detection_uncertainty_ver_m,
        detection_uncertainty_hor_m,
        detection_window_length_sec,
        echo_length_sec,
        wc_beam_numb,
        wc_range_samples,
        wc_nom_beam_angle_across_deg,
        mean_abs_coeff_db_per_km,
        reflectivity1_db,
        reflectivity2_db,
        beam_angle_re_rx_deg: f(s, "beamAngleReRx_deg")?,
        beam_angle_correction_deg: f(s, "beamAngleCorrection_deg")?,
        two_way_travel_time_sec: f(s, "twoWayTravelTime_sec")?,
        two_way_travel_time_correction_sec: f(s, "twoWayTravelTimeCorrection_sec")?,
        delta_latitude_deg: f(s, "deltaLatitude_deg")?,
        delta_longitude_deg: f(s, "deltaLongitude_deg")?,
        z_re_ref_point_m: f(s, "z_reRefPoint_m")?,
        y_re_ref_point_m: f(s, "y_reRefPoint_m")?,
        x_re_ref_point_m: f(s, "x_reRefPoint_m")?,
        beam_inc_angle_adj_deg: s.f32("beamIncAngleAdj_deg")?,
        real_time_clean_info: s.u16("realTimeCleanInfo")?,
        si_start_range_samples: s.u16("SIstartRange_samples")?,
        si_centre_sample: s.u16("SIcentreSample")?,
        si_num_samples: s.u16("SInumSamples")?,
    })
}

/// Size of a `KMbinary` sample without the delayed-heave block.
const KMB_LEN: usize = 120;

fn decode_skm(header: KmallHeader, b: &mut Cursor<'_>) -> Result<Skm, FormatError> {
    let mut info = sized_block(b, "numBytesInfoPart", 12)?;
    info.skip(2, "numBytesInfoPart")?;
    let sensor_system = info.u8("sensorSystem")?;
    let sensor_status = info.u8("sensorStatus")?;
    let sensor_input_format = info.u16("sensorInputFormat")?;
    let n = usize::from(info.u16("numSamplesArray")?);
    let per = usize::from(info.u16("numBytesPerSample")?);
    let sensor_data_contents = info.u16("sensorDataContents")?;
    if n > 0 && per < KMB_LEN {
        return Err(info.invalid(
            "numBytesPerSample",
            format!("{per} bytes is less than the {KMB_LEN} of a KM binary sample"),
        ));
    }
    b.check_count(n, per, "KM binary samples")?;
    let mut samples = Vec::with_capacity(n);
    for _ in 0..n {
        let mut s = b.sub(per, "KM binary sample")?;
        let marker = s.bytes(4, "dgmType")?;
        if marker != b"#KMB" {
            return Err(s.invalid("dgmType", "KM binary sample does not start with #KMB"));
        }
        s.skip(2, "numBytesDgm")?;
        s.skip(2, "dgmVersion")?;
        let time = f64::from(s.u32("time_sec")?) + f64::from(s.u32("time_nanosec")?) * 1e-9;
        let status = s.u32("status")?;
        let latitude_deg = s.f64("latitude_deg")?;
        let longitude_deg = s.f64("longitude_deg")?;
        let ellipsoid_height_m = f(&mut s, "ellipsoidHeight_m")?;
        let roll_deg = f(&mut s, "roll_deg")?;
        let pitch_deg = f(&mut s, "pitch_deg")?;
        let heading_deg = f(&mut s, "heading_deg")?;
        let heave_m = f(&mut s, "heave_m")?;
        let roll_rate_deg_s = f(&mut s, "rollRate")?;
        let pitch_rate_deg_s = f(&mut s, "pitchRate")?;
        let yaw_rate_deg_s = f(&mut s, "yawRate")?;
        let velocity_ned_m_s = DVec3::new(f(&mut s, "velNorth")?, f(&mut s, "velEast")?, f(&mut s, "velDown")?);
        s.skip(4 * 7, "latitudeError_m..heaveError_m")?;
        let acceleration_ned_m_s2 = DVec3::new(
            f(&mut s, "northAcceleration")?,
            f(&mut s, "eastAcceleration")?,
            f(&mut s, "downAcceleration")?,
        );
        // KMdelayedHeave (12 bytes) follows the 120-byte KMbinary part when the
        // sample is long enough for it.
        let delayed_heave = if per >= KMB_LEN + 12 && s.seek(KMB_LEN, "KMdelayedHeave").is_ok() {
            match (s.u32("time_sec"), s.u32("time_nanosec"), s.f32("delayedHeave_m")) {
                (Ok(a), Ok(ns), Ok(h)) => Some((f64::from(a) + f64::from(ns) * 1e-9, f64::from(h))),
                _ => None,
            }
        } else {
            None
        };
        samples.push(SkmSample {
            time,
            status,
            latitude_deg,
            longitude_deg,
            ellipsoid_height_m,
            roll_deg,
            pitch_deg,
            heading_deg,
            heave_m,
            roll_rate_deg_s,
            pitch_rate_deg_s,
            yaw_rate_deg_s,
            velocity_ned_m_s,
            acceleration_ned_m_s2,
            delayed_heave,
        });
    }
    Ok(Skm {
        header,
        sensor_system,
        sensor_status,
        sensor_input_format,
        sensor_data_contents,
        samples,
    })
}

fn decode_spo(header: KmallHeader, b: &mut Cursor<'_>) -> Result<Spo, FormatError> {
    let mut cm = sized_block(b, "numBytesCmnPart", 8)?;
    cm.skip(2, "numBytesCmnPart")?;
    let sensor_system = cm.u16("sensorSystem")?;
    let sensor_status = cm.u16("sensorStatus")?;
    let time_from_sensor = f64::from(b.u32("timeFromSensor_sec")?) + f64::from(b.u32("timeFromSensor_nanosec")?) * 1e-9;
    let pos_fix_quality_m = f(b, "posFixQuality_m")?;
    let corrected_lat_deg = b.f64("correctedLat_deg")?;
    let corrected_long_deg = b.f64("correctedLong_deg")?;
    let speed_over_ground_m_per_sec = f(b, "speedOverGround_mPerSec")?;
    let course_over_ground_deg = f(b, "courseOverGround_deg")?;
    let ellipsoid_height_re_ref_point_m = f(b, "ellipsoidHeightReRefPoint_m")?;
    let raw = b.bytes(b.remaining(), "posDataFromSensor")?;
    Ok(Spo {
        header,
        sensor_system,
        sensor_status,
        time_from_sensor,
        pos_fix_quality_m,
        corrected_lat_deg,
        corrected_long_deg,
        speed_over_ground_m_per_sec,
        course_over_ground_deg,
        ellipsoid_height_re_ref_point_m,
        pos_data_from_sensor: text(raw),
    })
}

fn text(raw: &[u8]) -> String {
    let end = raw.iter().position(|&c| c == 0).unwrap_or(raw.len());
    String::from_utf8_lossy(raw.get(..end).unwrap_or(raw))
        .trim_end()
        .to_string()
}

fn decode_svp(header: KmallHeader, b: &mut Cursor<'_>) -> Result<Svp, FormatError> {
    let mut cm = sized_block(b, "numBytesCmnPart", 28)?;
    cm.skip(2, "numBytesCmnPart")?;
    let n = usize::from(cm.u16("numSamples")?);
    let sensor_format = text(cm.bytes(4, "sensorFormat")?);
    let profile_time = f64::from(cm.u32("time_sec")?);
    let latitude_deg = cm.f64("latitude_deg")?;
    let longitude_deg = cm.f64("longitude_deg")?;
    b.check_count(n, 20, "sensorData")?;
    let mut points = Vec::with_capacity(n);
    for _ in 0..n {
        let depth_m = f(b, "depth_m")?;
        let sound_velocity_m_per_sec = f(b, "soundVelocity_mPerSec")?;
        b.skip(4, "padding")?;
        points.push(SvpPoint {
            depth_m,
            sound_velocity_m_per_sec,
            temp_c: f(b, "temp_C")?,
            salinity: f(b, "salinity")?,
        });
    }
    Ok(Svp {
        header,
        sensor_format,
        profile_time,
        latitude_deg,
        longitude_deg,
        points,
    })
}

fn decode_iip(header: KmallHeader, b: &mut Cursor<'_>) -> Result<Iip, FormatError> {
    let start = b.pos();
    let n = usize::from(b.u16("numBytesCmnPart")?);
    let info = b.u16("info")?;
    let status = b.u16("status")?;
    // numBytesCmnPart counts the three u16 fields and the text.
    let text_len = n.saturating_sub(6).min(b.remaining());
    b.seek(start + 6, "install_txt")?;
    let t = text(b.bytes(text_len, "install_txt")?);
    let entries = Iip::parse_text(&t);
    Ok(Iip {
        header,
        info,
        status,
        text: t,
        entries,
    })
}

/// Streaming `.kmall` reader over any seekable byte source.
#[derive(Debug)]
pub struct KmallReader<R> {
    frames: FrameReader<R, KmallFraming>,
}

impl KmallReader<BufReader<File>> {
    /// Opens a file with a 256 KiB buffered reader.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, FormatError> {
        let path = path.as_ref();
        let f = File::open(path).map_err(|e| FormatError::io(path, 0, e))?;
        KmallReader::new(BufReader::with_capacity(256 * 1024, f), path)
    }
}

impl<R: Read + Seek> KmallReader<R> {
    /// Wraps a seekable source; `name` is used in errors.
    pub fn new(inner: R, name: impl AsRef<Path>) -> Result<Self, FormatError> {
        Ok(KmallReader {
            frames: FrameReader::new(inner, KmallFraming, name.as_ref())?,
        })
    }

    /// The next framed datagram as (offset, bytes), or `None` at the end.
    pub fn next_raw(&mut self) -> Result<Option<(u64, &[u8])>, FormatError> {
        self.frames.next_datagram()
    }

    /// The next decoded datagram, or `None` at the end. A datagram whose body
    /// does not decode is skipped with a warning.
    pub fn next_datagram(&mut self) -> Result<Option<KmallDatagram>, FormatError> {
        loop {
            let res = match self.frames.next_datagram()? {
                None => return Ok(None),
                Some((offset, dgm)) => decode_datagram(dgm, offset),
            };
            match res {
                Ok(d) => return Ok(Some(d)),
                Err(e) => {
                    let e = e.with_file(self.frames.file());
                    let off = e.offset().unwrap_or(0);
                    self.frames.warn(off, format!("{e}; datagram skipped"));
                }
            }
        }
    }

    /// Warnings collected so far.
    pub fn warnings(&self) -> &[Warning] {
        self.frames.warnings()
    }

    /// Moves the collected warnings out.
    pub fn take_warnings(&mut self) -> Vec<Warning> {
        self.frames.take_warnings()
    }

    /// Size of the underlying stream in bytes.
    pub fn stream_len(&self) -> u64 {
        self.frames.len()
    }

    /// Largest buffer capacity used so far, bytes (never more than the stream size).
    pub fn buffer_capacity(&self) -> usize {
        self.frames.buffer_capacity()
    }
}

impl<R: Read + Seek> Iterator for KmallReader<R> {
    type Item = Result<KmallDatagram, FormatError>;

    fn next(&mut self) -> Option<Self::Item> {
        self.next_datagram().transpose()
    }
}

/// Every decoded datagram of a `.kmall` file, grouped by type.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct KmallFile {
    /// File read.
    pub path: PathBuf,
    /// `#MRZ` datagrams.
    pub mrz: Vec<Mrz>,
    /// `#SKM` datagrams.
    pub skm: Vec<Skm>,
    /// `#SPO` datagrams.
    pub spo: Vec<Spo>,
    /// `#SVP` datagrams.
    pub svp: Vec<Svp>,
    /// `#IIP` datagrams.
    pub iip: Vec<Iip>,
    /// Headers of the datagrams not decoded.
    pub other: Vec<KmallHeader>,
    /// Counts by versioned type name, e.g. `"#MRZ(v3)"`.
    pub counts: BTreeMap<String, u64>,
    /// What the reader skipped or recovered from.
    pub warnings: Vec<Warning>,
}

impl KmallFile {
    /// Reads a whole file.
    pub fn read(path: impl AsRef<Path>) -> Result<Self, FormatError> {
        let path = path.as_ref();
        let mut r = KmallReader::open(path)?;
        let mut out = KmallFile {
            path: path.to_path_buf(),
            ..KmallFile::default()
        };
        while let Some(d) = r.next_datagram()? {
            out.push(d);
        }
        out.warnings = r.take_warnings();
        Ok(out)
    }

    /// Adds one datagram.
    pub fn push(&mut self, d: KmallDatagram) {
        *self.counts.entry(d.header().versioned_name()).or_default() += 1;
        match d {
            KmallDatagram::Mrz(x) => self.mrz.push(*x),
            KmallDatagram::Skm(x) => self.skm.push(x),
            KmallDatagram::Spo(x) => self.spo.push(x),
            KmallDatagram::Svp(x) => self.svp.push(x),
            KmallDatagram::Iip(x) => self.iip.push(x),
            KmallDatagram::Other(h) => self.other.push(h),
        }
    }

    /// Time-sorted attitude samples of sensor system `sensor_system`.
    pub fn attitude_stream(&self, sensor_system: u8) -> Vec<SkmSample> {
        let mut v: Vec<SkmSample> = self
            .skm
            .iter()
            .filter(|s| s.sensor_system == sensor_system)
            .flat_map(|s| s.samples.iter().copied())
            .collect();
        v.sort_by(|a, b| a.time.total_cmp(&b.time));
        v
    }
}
