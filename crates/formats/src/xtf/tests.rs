//! Unit tests of the XTF reader on hand-built packets.

use std::io::Cursor as Io;

use super::*;
use crate::Warning;

/// A 14-byte packet header followed by `body`, `NumBytesThisRecord`
/// filled in (padded to `pad_to` bytes when given).
pub(crate) fn packet(t: u8, sub: u8, body: &[u8], pad_to: Option<usize>) -> Vec<u8> {
    let mut p = vec![0xCE, 0xFA, t, sub, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0];
    p.extend_from_slice(body);
    if let Some(n) = pad_to {
        p.resize(n, 0);
    }
    let n = p.len() as u32;
    p[10..14].copy_from_slice(&n.to_le_bytes());
    p
}

fn date(y: u16, mo: u8, d: u8, h: u8, mi: u8, s: u8) -> Vec<u8> {
    let mut v = y.to_le_bytes().to_vec();
    v.extend_from_slice(&[mo, d, h, mi, s]);
    v
}

pub(crate) fn attitude_packet(ms: u16, roll: f32) -> Vec<u8> {
    let mut b = vec![0u8; 8];
    b.extend_from_slice(&0u32.to_le_bytes());
    b.extend_from_slice(&0u32.to_le_bytes());
    for v in [-0.7f32, roll, 0.05, 0.0] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b.extend_from_slice(&85_935_908u32.to_le_bytes());
    b.extend_from_slice(&250.88f32.to_le_bytes());
    b.extend(date(2015, 7, 8, 23, 52, 15));
    b.extend_from_slice(&ms.to_le_bytes());
    b.push(0);
    packet(header_type::ATTITUDE, 0, &b, None)
}

pub(crate) fn position_packet() -> Vec<u8> {
    let mut b = date(2015, 7, 8, 23, 52, 15);
    b.extend_from_slice(&9080u16.to_le_bytes());
    for v in [37.756_85f64, -122.377_45, 2.05] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    for v in [0.0f32, 0.0, 0.0, 0.0] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b.push(0);
    packet(header_type::POS_RAW_NAVIGATION, 0, &b, None)
}

pub(crate) fn bathy_packet() -> Vec<u8> {
    let mut ph = date(2015, 7, 8, 23, 52, 15);
    ph.push(92);
    ph.extend_from_slice(&189u16.to_le_bytes());
    ph.extend_from_slice(&0u32.to_le_bytes());
    ph.extend_from_slice(&151_989u32.to_le_bytes());
    ph.extend_from_slice(&757.5f32.to_le_bytes());
    ph.resize(PING_HEADER_LEN - PACKET_HEADER_LEN, 0);
    // Ship gyro and positions at their offsets (relative to the packet start).
    let put = |ph: &mut Vec<u8>, at: usize, b: &[u8]| {
        ph[at - PACKET_HEADER_LEN..at - PACKET_HEADER_LEN + b.len()].copy_from_slice(b)
    };
    put(&mut ph, 124, &250.88f32.to_le_bytes());
    put(&mut ph, 160, &37.75f64.to_le_bytes());
    put(&mut ph, 168, &(-122.37f64).to_le_bytes());
    put(&mut ph, 208, &1.5f32.to_le_bytes());
    ph.extend(bth0::tests::sample(10));
    packet(header_type::QINSY_R2SONIC_BATHY, 0, &ph, Some(64 * 9))
}

pub(crate) fn file_header(channels: u16) -> Vec<u8> {
    let mut h = vec![0u8; FILE_HEADER_LEN];
    h[0] = FILE_FORMAT;
    h[1] = 202;
    h[2..7].copy_from_slice(b"QINSy");
    h[10..13].copy_from_slice(b"223");
    h[34..36].copy_from_slice(&53u16.to_le_bytes());
    h[164..166].copy_from_slice(&3u16.to_le_bytes());
    h[168..170].copy_from_slice(&channels.to_le_bytes());
    h[194..202].copy_from_slice(b"GRS 1980");
    h[236..240].copy_from_slice(&0.25f32.to_le_bytes()); // MRUOffsetX
    // Channel 0: bathymetry with offsets.
    h[256] = 3;
    h[256 + 12..256 + 17].copy_from_slice(b"BATHY");
    for (k, v) in [5.341f32, 1.219, 3.38, 1.19, 2.81, 1.77].iter().enumerate() {
        h[256 + 48 + 4 * k..256 + 52 + 4 * k].copy_from_slice(&v.to_le_bytes());
    }
    h
}

fn file(channels: u16, extra_blocks: usize) -> Vec<u8> {
    let mut f = file_header(channels);
    f.resize(FILE_HEADER_LEN * (1 + extra_blocks), 0);
    f.extend(attitude_packet(908, 0.2));
    f.extend(position_packet());
    f.extend(bathy_packet());
    f.extend(attitude_packet(948, -0.16));
    f
}

fn read_all(data: &[u8]) -> (Vec<Packet>, Vec<Warning>, Option<FileHeader>) {
    let mut r = Reader::new(Io::new(data), "test").expect("in-memory reader");
    let mut out = Vec::new();
    while let Some(p) = r.next_packet().expect("in-memory read") {
        out.push(p);
    }
    let h = r.file_header().cloned();
    (out, r.take_warnings(), h)
}

#[test]
fn decodes_hand_built_packets() {
    let Packet::Attitude(a) = decode_packet(&attitude_packet(908, 0.2), 7).expect("attitude") else {
        panic!("not attitude");
    };
    assert_eq!(a.header.offset, 7);
    assert_eq!(a.header.num_bytes_this_record, 64);
    assert!((a.time - 1_436_399_535.908).abs() < 1e-6, "{}", a.time);
    assert_eq!(a.source_time, None);
    assert!((a.roll_deg - f64::from(0.2f32)).abs() < 1e-12);
    assert!((a.heading_deg - f64::from(250.88f32)).abs() < 1e-12);
    assert_eq!(a.time_tag_ms, 85_935_908);

    let Packet::RawPosition(p) = decode_packet(&position_packet(), 0).expect("position") else {
        panic!("not a position");
    };
    assert!((p.time - 1_436_399_535.908).abs() < 1e-6);
    assert_eq!((p.raw_y, p.raw_x, p.raw_altitude_m), (37.756_85, -122.377_45, 2.05));

    let Packet::Bathy(b) = decode_packet(&bathy_packet(), 1024).expect("bathy") else {
        panic!("not bathy");
    };
    assert_eq!(b.header.num_bytes_this_record, 576);
    assert!((b.ping.time - 1_436_399_535.92).abs() < 1e-6);
    assert_eq!(b.ping.julian_day, 189);
    assert_eq!(b.ping.ping_number, 151_989);
    assert_eq!(b.ping.sound_velocity_mps, 757.5);
    assert!((b.ping.ship_gyro_deg - f64::from(250.88f32)).abs() < 1e-12);
    assert_eq!((b.ping.sensor_y, b.ping.sensor_x), (37.75, -122.37));
    assert_eq!(b.ping.sensor_roll_deg, 1.5);
    assert_eq!(b.bth0.offset, 1024 + 256);
    assert_eq!(b.bth0.points(), 10);
}

#[test]
fn decodes_navigation_and_gyro_as_defined() {
    let mut b = date(2020, 1, 2, 3, 4, 5);
    b.extend_from_slice(&250_000u32.to_le_bytes());
    b.extend_from_slice(&1_577_934_245u32.to_le_bytes());
    b.extend_from_slice(&42u32.to_le_bytes());
    for v in [10.5f64, -20.25, 3.0] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b.push(3);
    let nav = packet(header_type::NAVIGATION, 0, &b, Some(64));
    let Packet::Navigation(n) = decode_packet(&nav, 0).expect("navigation") else {
        panic!("not navigation");
    };
    assert!((n.time - 1_577_934_245.25).abs() < 1e-6, "{}", n.time);
    assert_eq!(n.source_time, Some(1_577_934_245.25));
    assert_eq!(
        (n.raw_y, n.raw_x, n.raw_altitude_m, n.time_flag, n.time_tag_ms),
        (10.5, -20.25, 3.0, 3, 42)
    );

    let mut b = date(2020, 1, 2, 3, 4, 5);
    b.extend_from_slice(&0u32.to_le_bytes());
    b.extend_from_slice(&0u32.to_le_bytes());
    b.extend_from_slice(&7u32.to_le_bytes());
    b.extend_from_slice(&123.5f32.to_le_bytes());
    b.push(0);
    let gy = packet(header_type::SOURCETIME_GYRO, 0, &b, Some(64));
    let Packet::Gyro(g) = decode_packet(&gy, 0).expect("gyro") else {
        panic!("not gyro");
    };
    assert_eq!((g.gyro_deg, g.time_flag, g.source_time), (123.5, 0, None));
}

#[test]
fn bad_fields_are_errors_not_panics() {
    // A month of 13.
    let mut a = attitude_packet(0, 0.0);
    a[56] = 13;
    assert!(decode_packet(&a, 0).is_err());
    // Milliseconds 1000.
    let mut a = attitude_packet(0, 0.0);
    a[61..63].copy_from_slice(&1000u16.to_le_bytes());
    assert!(decode_packet(&a, 0).is_err());
    // Length field past the bytes given, or below the header.
    let mut a = attitude_packet(0, 0.0);
    a[10..14].copy_from_slice(&65u32.to_le_bytes());
    assert!(decode_packet(&a, 0).is_err());
    a[10..14].copy_from_slice(&3u32.to_le_bytes());
    assert!(decode_packet(&a, 0).is_err());
    // Bad magic.
    let mut a = attitude_packet(0, 0.0);
    a[0] = 0;
    assert!(decode_packet(&a, 0).is_err());
    // Every truncation of every packet type.
    for p in [attitude_packet(0, 0.0), position_packet(), bathy_packet()] {
        for cut in 0..p.len() {
            let mut q = p[..cut].to_vec();
            if q.len() >= 14 {
                let n = q.len() as u32;
                q[10..14].copy_from_slice(&n.to_le_bytes());
            }
            let r = decode_packet(&q, 0);
            let padding_only = p[2] == header_type::QINSY_R2SONIC_BATHY && cut >= 256 + bth0::tests::sample(10).len();
            assert!(r.is_err() || padding_only, "cut {cut} of type {} decoded", p[2]);
        }
    }
    // Empty input.
    assert!(decode_packet(&[], 0).is_err());
    assert!(decode_file_header(&[0x7B; 100]).is_err());
}

#[test]
fn reads_a_hand_built_file() {
    let data = file(1, 0);
    let (packets, warnings, h) = read_all(&data);
    assert!(warnings.is_empty(), "{warnings:?}");
    let h = h.expect("file header");
    assert_eq!(h.recording_program_name, "QINSy");
    assert_eq!(h.recording_program_version, "223");
    assert_eq!(h.sonar_type, 53);
    assert_eq!(h.sonar_type_name(), Some("R2Sonic QINSy"));
    assert_eq!(h.nav_units, 3);
    assert_eq!(h.spheroid_type, "GRS 1980");
    assert_eq!(h.mru_offset_x_m, 0.25);
    assert_eq!(h.header_len, 1024);
    assert_eq!(h.channels.len(), 1);
    let ch = h.bathymetry_channel().expect("bathy channel");
    assert_eq!(ch.channel_name, "BATHY");
    assert_eq!(ch.offset_x_m, f64::from(5.341f32));
    assert_eq!(ch.offset_roll_deg, f64::from(1.77f32));
    let types: Vec<u8> = packets.iter().map(|p| p.header().header_type).collect();
    assert_eq!(types, [3, 107, 65, 3]);
    assert_eq!(packets[0].header().offset, 1024);
    assert_eq!(packets[1].header().offset, 1088);
}

#[test]
fn more_than_six_channels_grow_the_header() {
    // 10 channels: one extra block of eight descriptions.
    let mut data = file(10, 1);
    data[FILE_HEADER_LEN] = 3; // channel 6: bathymetry
    let (packets, warnings, h) = read_all(&data);
    assert!(warnings.is_empty(), "{warnings:?}");
    let h = h.expect("header");
    assert_eq!(h.header_len, 2048);
    assert_eq!(h.channels.len(), 10);
    assert_eq!(h.channels[6].type_of_channel, 3);
    assert_eq!(packets.len(), 4);
    assert_eq!(packets[0].header().offset, 2048);
    // A count claiming extra blocks while a packet starts at 1024: the claim loses.
    let data = file(10, 0);
    let (packets, warnings, h) = read_all(&data);
    assert_eq!(packets.len(), 4);
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert_eq!(h.map(|h| h.channels.len()), Some(6));
    // A claim longer than the file.
    let mut data = file_header(u16::MAX);
    data.extend(attitude_packet(0, 0.0));
    let (packets, warnings, _) = read_all(&data);
    assert_eq!((packets.len(), warnings.len()), (1, 1));
}

#[test]
fn damage_is_survived_with_warnings() {
    let clean = file(1, 0);
    // A damaged file header: packets are still found.
    let mut data = clean.clone();
    data[0] = 0;
    let (packets, warnings, h) = read_all(&data);
    assert!(h.is_none());
    assert_eq!((packets.len(), warnings.len()), (4, 1));
    // The file ends inside the file header, or inside a packet.
    for cut in [0, 10, 1000, 1030, 1100, clean.len() - 1] {
        let (packets, warnings, _) = read_all(&clean[..cut]);
        assert!(!warnings.is_empty() || cut == 0, "cut {cut}: no warning");
        assert!(packets.len() <= 3);
    }
    // Garbage between packets: resynchronised.
    let mut data = clean.clone();
    data.splice(1088..1088, [0xCEu8, 0xFA, 3, 0, 1, 2, 3]);
    let (packets, warnings, _) = read_all(&data);
    assert_eq!(packets.len(), 4);
    assert_eq!(warnings.len(), 1);
    // A corrupted attitude length (fixed size 64): resynchronised.
    let mut data = clean.clone();
    data[1024 + 10] = 65;
    let (packets, warnings, _) = read_all(&data);
    assert_eq!(packets.len(), 3);
    assert_eq!(warnings.len(), 1);
    // A damaged BTH0 magic: that packet is skipped, the rest kept.
    let mut data = clean.clone();
    data[1152 + 256] = b'X';
    let (packets, warnings, _) = read_all(&data);
    assert_eq!(packets.len(), 3);
    assert_eq!(warnings.len(), 1);
    assert!(warnings[0].message.contains("BTH0"), "{}", warnings[0].message);
    // A damaged BTH0 body: skipped with a warning naming the field.
    let mut data = clean.clone();
    let points_at = 1152 + 256 + bth0::BTH0_HEADER_LEN + bth0::H0_LEN - 2;
    data[points_at..points_at + 2].copy_from_slice(&u16::MAX.to_be_bytes());
    let (packets, warnings, _) = read_all(&data);
    assert_eq!(packets.len(), 3);
    assert!(warnings[0].message.contains("R0_Range"), "{}", warnings[0].message);
}

#[test]
fn xtf_file_groups_packets() {
    let dir = std::env::temp_dir().join(format!("wobble-xtf-unit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let p = dir.join("t.xtf");
    std::fs::write(&p, file(1, 0)).expect("write");
    let f = File::read(&p).expect("read");
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(f.attitude.len(), 2);
    assert_eq!(f.raw_positions.len(), 1);
    assert_eq!(f.bathy.len(), 1);
    assert_eq!(f.counts.get(&3), Some(&2));
    assert!(f.file_header.is_some());
    assert!(f.warnings.is_empty());
    assert_eq!(header_type_name(107), "POS_RAW_NAVIGATION");
    assert_eq!(header_type_name(250), "UNKNOWN");
}
