//! `.kmall` bytes to datagrams: the framing rules (leading and trailing
//! length) and the decoders of the datagram bodies.

use std::io::{Read, Seek};
use std::path::Path;

use glam::DVec3;

use super::HEADER_LEN;
use super::datagrams::*;
use crate::FormatError;
use crate::cursor::{Cursor, Endian};
use crate::framing::{self, Verdict};
use crate::reader::{Decode, Start};

/// `.kmall` framing rules.
#[derive(Debug, Clone, Copy)]
pub struct Framing;

fn plausible_type(t: &[u8]) -> bool {
    t.len() == 4 && t[0] == b'#' && t[1..].iter().all(|c| c.is_ascii_uppercase() || c.is_ascii_digit())
}

impl framing::Framing for Framing {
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
pub fn decode_datagram(dgm: &[u8], offset: u64) -> Result<Datagram, FormatError> {
    let t: [u8; 4] = dgm
        .get(4..8)
        .and_then(|b| b.first_chunk::<4>())
        .copied()
        .unwrap_or(*b"????");
    let mut c = Cursor::new(dgm, offset, Endian::Little, label(&t));
    let num_bytes = c.u32("numBytesDgm")?;
    c.skip(4, "dgmType")?;
    let header = Header {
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
        b"#MRZ" => Datagram::Mrz(Box::new(decode_mrz(header, &mut b)?)),
        b"#SKM" => Datagram::Skm(decode_skm(header, &mut b)?),
        b"#SPO" => Datagram::Spo(decode_spo(header, &mut b)?),
        b"#SVP" => Datagram::Svp(decode_svp(header, &mut b)?),
        b"#IIP" => Datagram::Iip(decode_iip(header, &mut b)?),
        _ => Datagram::Other(header),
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

fn decode_mrz(header: Header, b: &mut Cursor<'_>) -> Result<Mrz, FormatError> {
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

fn decode_skm(header: Header, b: &mut Cursor<'_>) -> Result<Skm, FormatError> {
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

fn decode_spo(header: Header, b: &mut Cursor<'_>) -> Result<Spo, FormatError> {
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

fn decode_svp(header: Header, b: &mut Cursor<'_>) -> Result<Svp, FormatError> {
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

fn decode_iip(header: Header, b: &mut Cursor<'_>) -> Result<Iip, FormatError> {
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

/// The `.kmall` decoder of [`super::Reader`] (stateless).
#[derive(Debug, Clone, Copy, Default)]
pub struct Decoder;

impl Decode for Decoder {
    type Datagram = Datagram;
    type Framing = Framing;

    fn start<R: Read + Seek>(_inner: &mut R, _file: &Path) -> Result<Start<Self>, FormatError> {
        Ok(Start::new(Framing, Decoder))
    }

    fn decode(&mut self, dgm: &[u8], offset: u64, _framing: &Framing) -> Result<Datagram, FormatError> {
        decode_datagram(dgm, offset)
    }
}
