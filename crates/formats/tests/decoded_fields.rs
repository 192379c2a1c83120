//! Field-level checks of the quantities wobble needs, on the real files:
//! per-sector tilt and delay, per-beam pointing angle and travel time,
//! head/serial mapping, lever arms and mount angles, attitude, SVP.

use std::path::PathBuf;

use wobble_formats::all::{self, SensorDescriptor};
use wobble_formats::{gsf, kmall};

fn file(rel: &str) -> Option<PathBuf> {
    wobble_testdata::sample(rel)
}

#[test]
fn all_dual_rx_belgica() {
    let Some(p) = file("all/em2040_0077_20221109_123655_Belgica.all") else {
        return;
    };
    let f = all::File::read(&p).expect("read");
    assert!(f.warnings.is_empty(), "{:?}", f.warnings);
    let inst = f.installation_parameters().expect("I datagram");
    assert_eq!(inst.transducer_configuration(), Some(3));
    assert_eq!(inst.waterline_m(), Some(-4.908));
    let s1 = inst.array(1).expect("S1");
    assert!((s1.heading_deg - 180.52).abs() < 1e-9);
    assert!((s1.position_m.x - 0.377).abs() < 1e-9);
    let s2 = inst.array(2).expect("S2");
    assert!((s2.roll_deg - 35.54).abs() < 1e-9);
    assert!(inst.motion_sensor(1).is_some());
    assert!(inst.position_sensor(1).is_some());
    // Two RX heads, told apart by serial number and mapped to S2/S3.
    assert_eq!(f.rx_serials(), vec![2004, 2031]);
    assert_eq!(inst.rx_array_for_serial(2004), Some(2));
    assert_eq!(inst.rx_array_for_serial(2031), Some(3));
    assert_eq!(inst.tx_array_for_serial(2031), 1);
    // The file ends mid-ping: 10 N but 9 X.
    assert_eq!((f.raw_range_angle.len(), f.xyz.len()), (10, 9));
    for n in &f.raw_range_angle {
        assert_eq!(n.beams.len(), 256);
        assert_eq!(n.tx_sectors.len(), 1);
        let t = n.sector_transmit_time(0).expect("sector 0");
        assert!(t >= n.header.time() && t - n.header.time() < 0.1);
        for b in &n.beams {
            assert!(b.pointing_angle_deg.abs() < 90.0);
            assert!(usize::from(b.sector_index) < n.tx_sectors.len());
            if b.is_valid() {
                assert!(b.two_way_travel_time_s > 0.0 && b.two_way_travel_time_s < 1.0);
            }
        }
        // .all pointing angles are positive to port: the first beam is the port-most.
        let first = n.beams.first().map(|b| b.pointing_angle_deg).unwrap_or(0.0);
        let last = n.beams.last().map(|b| b.pointing_angle_deg).unwrap_or(0.0);
        assert!(first > last, "beam order {first} .. {last}");
    }
    // Two A streams (descriptors 1 and 30); the active one is 1.
    let mut d = f.attitude_descriptors();
    d.sort_unstable();
    assert_eq!(d, vec![1, 30]);
    assert_eq!(f.active_attitude_descriptor(), Some(1));
    assert!(SensorDescriptor(1).roll_active() && !SensorDescriptor(30).roll_active());
    let a = f.active_attitude();
    assert_eq!(a.len(), 404);
    assert!(a.windows(2).all(|w| w[1].time > w[0].time));
    assert!(a.iter().all(|s| s.roll_deg.abs() < 30.0 && s.heading_deg < 360.0));
    // Positions and the sound speed profile.
    assert!(f.positions.iter().all(|p| (p.latitude_deg - 51.37).abs() < 0.1));
    assert!(f.positions[0].input.starts_with("GPGGA"));
    let svp = &f.sound_speed_profiles[0];
    assert_eq!(svp.points.len(), 16);
    assert!(svp.points.iter().all(|p| (1400.0..1700.0).contains(&p.sound_speed_m_s)));
    assert!(svp.points.windows(2).all(|w| w[1].depth_m >= w[0].depth_m));
    assert_eq!(f.runtime.len(), 1);
    assert_eq!(f.runtime[0].max_depth_m, 50.0);
}

#[test]
fn all_sectors_and_delays_em710() {
    let Some(p) = file("all/em710_g_-7041029013895133878.all") else {
        return;
    };
    let f = all::File::read(&p).expect("read");
    for n in &f.raw_range_angle {
        assert_eq!(n.tx_sectors.len(), 3);
        // Sectors fire at different times and with different tilts.
        let delays: Vec<f64> = n.tx_sectors.iter().map(|s| s.transmit_delay_s).collect();
        assert!(delays.iter().all(|d| (0.0..0.1).contains(d)), "{delays:?}");
        assert!(n.tx_sectors.iter().all(|s| s.tilt_angle_deg.abs() < 15.0));
        for s in 0..3u8 {
            assert!(n.beams.iter().any(|b| b.sector_index == s));
        }
    }
}

#[test]
fn kmall_mrz_versions_and_sections() {
    for (rel, version, sectors) in [
        ("kmall/em2040_MRZ_versionF.kmall", 0u8, 3usize),
        ("kmall/em2040_MRZ_versionH.kmall", 2, 2),
        ("kmall/em2042_OS01_-6133896825737735245.kmall", 3, 3),
    ] {
        let Some(p) = file(rel) else {
            return;
        };
        let f = kmall::File::read(&p).expect("read");
        assert!(f.warnings.is_empty(), "{rel}: {:?}", f.warnings);
        for m in &f.mrz {
            assert_eq!(m.header.version, version, "{rel}");
            assert_eq!(m.tx_sectors.len(), sectors, "{rel}");
            assert_eq!(m.rx_info.num_bytes_per_sounding, 120);
            // Rev G+ fields only where the datagram holds them.
            assert_eq!(m.ping_info.bs_correction_offset_db.is_some(), version >= 1, "{rel}");
            assert_eq!(m.tx_sectors[0].high_voltage_level_db.is_some(), version >= 1, "{rel}");
            for i in 0..m.tx_sectors.len() {
                let t = m.sector_transmit_time(i).expect("sector");
                assert!((t - m.header.time()).abs() < 0.1);
                assert!(m.tx_sectors[i].tilt_angle_re_tx_deg.abs() < 15.0);
            }
            for s in m.soundings.iter().filter(|s| s.is_valid_main()) {
                assert!(usize::from(s.tx_sector_numb) < m.tx_sectors.len());
                assert!(s.beam_angle_re_rx_deg.abs() < 90.0);
                assert!(s.two_way_travel_time_sec > 0.0 && s.two_way_travel_time_sec < 1.0);
                assert!(s.z_re_ref_point_m > 0.0);
            }
        }
    }
}

#[test]
fn kmall_extra_detections_skm_iip() {
    let Some(p) = file("kmall/em2040p_eg_-7360358516350552537.kmall") else {
        return;
    };
    let f = kmall::File::read(&p).expect("read");
    for m in &f.mrz {
        let n_extra = usize::from(m.rx_info.num_extra_detections);
        assert_eq!(m.soundings.len(), 512 + n_extra);
        assert_eq!(m.num_extra_detections(), n_extra);
        assert!(m.extra_soundings().iter().all(|s| s.detection_type != 0));
        assert!(m.main_soundings().iter().all(|s| !s.is_extra()));
        assert_eq!(m.extra_det_classes.len(), 8);
        let by_class: usize = m
            .extra_det_classes
            .iter()
            .map(|c| usize::from(c.num_extra_det_in_class))
            .sum();
        assert_eq!(by_class, n_extra);
    }
    let skm = &f.skm[0];
    assert_eq!((skm.sensor_input_format, skm.sensor_data_contents), (2, 14));
    assert_eq!(skm.samples.len(), 102);
    assert!(skm.samples.windows(2).all(|w| w[1].time > w[0].time));
    let iip = &f.iip[0];
    assert_eq!(iip.model(), Some("EM2040P"));
    let hd = iip.transducer("TRAI_HD1").expect("TRAI_HD1");
    assert_eq!(hd.serial, Some(2032));
    assert!(iip.waterline_m().is_some());
    assert_eq!(f.svp[0].points.len(), 26);
    assert!(!f.spo.is_empty() && f.spo[0].corrected_lat_deg.abs() <= 90.0);

    let Some(p) = file("kmall/em2042_OS01_-6133896825737735245.kmall") else {
        return;
    };
    let f = kmall::File::read(&p).expect("read");
    assert_eq!(f.skm[0].sensor_input_format, 1);
    assert_eq!(f.skm[0].sensor_data_contents, 127);
    let att = f.attitude_stream(0);
    assert_eq!(att.len(), 612);
    let tx = f.iip[0].transducer("TRAI_TX1").expect("TRAI_TX1");
    assert!((tx.heading_deg - 177.92).abs() < 1e-9);
    assert!(f.iip[0].transducer("TRAI_RX1").is_some());
}

#[test]
fn gsf_ping_arrays_and_attitude() {
    let Some(p) = file("gsf/em302_GSF3_08_test_file.gsf") else {
        return;
    };
    let f = gsf::File::read(&p).expect("read");
    assert_eq!(f.version.as_deref(), Some("GSF-v03.06"));
    for ping in &f.pings {
        let n = usize::from(ping.number_beams);
        for a in [
            ping.depth(),
            ping.across_track(),
            ping.along_track(),
            ping.travel_time(),
            ping.beam_angle(),
            ping.beam_angle_forward(),
        ] {
            assert_eq!(a.map(<[f64]>::len), Some(n));
        }
        let tt = ping.travel_time().unwrap_or_default();
        let z = ping.depth().unwrap_or_default();
        for i in (0..n).filter(|&i| ping.is_unflagged(i)) {
            // ~4 km depth: roughly 5 s two-way.
            assert!(tt[i] > 4.0 && tt[i] < 8.0, "tt {}", tt[i]);
            assert!(z[i] > 3000.0);
        }
        let ba = ping.beam_angle().unwrap_or_default();
        assert!(ba.iter().all(|a| a.abs() < 90.0));
    }
    let s = f.attitude_samples();
    assert_eq!(s.len(), 10675);
    assert_eq!(s.iter().filter(|x| x.has_null()).count(), 4);
    assert_eq!(f.svp[0].points.len(), 591);
}
