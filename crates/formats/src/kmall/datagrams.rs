//! The typed `.kmall` datagrams: the [`Header`], one struct per decoded
//! type and the [`Datagram`] enum of them.

use glam::DVec3;
use serde::Serialize;

/// The header of every `.kmall` datagram.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Header {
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

impl Header {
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
    pub header: Header,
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
    pub header: Header,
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
    pub header: Header,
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
    pub header: Header,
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
    pub header: Header,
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
pub enum Datagram {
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
    Other(Header),
}

impl Datagram {
    /// The header.
    pub fn header(&self) -> &Header {
        match self {
            Datagram::Mrz(d) => &d.header,
            Datagram::Skm(d) => &d.header,
            Datagram::Spo(d) => &d.header,
            Datagram::Svp(d) => &d.header,
            Datagram::Iip(d) => &d.header,
            Datagram::Other(h) => h,
        }
    }
}
