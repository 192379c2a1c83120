//! The conversion into wobble's survey model on the real files: installation
//! (lever arms from the motion sensor, mounts, waterline, sound speed),
//! dual-RX heads, attitude signs, ping/beam selection, skipped pings,
//! navigation, the `SurveyReader` implementations and the errors.

mod common;

use std::path::{Path, PathBuf};

use wobble_formats::survey::{LocalFrame, ReadOptions};
use wobble_formats::{
    AllSurveyReader, FormatError, GsfSurveyReader, KmallSurveyReader, read_survey, read_survey_with, read_surveys,
};
use wobble_survey::SurveyReader;

fn file(rel: &str) -> Option<PathBuf> {
    wobble_testdata::sample(rel)
}

fn extrapolated() -> ReadOptions {
    ReadOptions {
        nav_extrapolation_s: 2.0,
        ..ReadOptions::default()
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

#[test]
fn all_dual_rx_gives_one_survey_per_head() {
    let Some(p) = file("all/em2040_0077_20221109_123655_Belgica.all") else {
        return;
    };
    let heads = read_surveys(&p, &extrapolated()).expect("read");
    assert_eq!(heads.len(), 2);
    assert_eq!((heads[0].rx_head, heads[0].rx_serial), (1, Some(2004)));
    assert_eq!((heads[1].rx_head, heads[1].rx_serial), (2, Some(2031)));
    for h in &heads {
        let i = h.survey.installation();
        // Motion sensor at the vessel reference point (MSX/Y/Z = 0): lever arms are S1/S2/S3.
        assert!((i.lever_arm_tx_m - glam::DVec3::new(0.377, 0.008, 0.426)).length() < 1e-9);
        assert!(close(i.mount_tx.to_degrees()[2], 180.52));
        assert!(close(i.ref_below_waterline_m, 4.908), "{}", i.ref_below_waterline_m);
        assert!(close(i.sound_speed_ms, 1498.0));
        assert!(h.survey.svp().is_some());
    }
    let (rx1, rx2) = (heads[0].survey.installation(), heads[1].survey.installation());
    assert!((rx1.lever_arm_rx_m - glam::DVec3::new(0.246, -0.374, 0.301)).length() < 1e-9);
    assert!(close(rx1.mount_rx.to_degrees()[0], 35.54));
    assert!((rx2.lever_arm_rx_m - glam::DVec3::new(0.235, 0.387, 0.307)).length() < 1e-9);
    assert!(close(rx2.mount_rx.to_degrees()[0], -34.13));
    // 5 ping cycles, 2 before the attitude record starts.
    assert_eq!(heads[0].survey.pings().len(), 3);
    // Head 2 lost its last XYZ 88, not its raw range and angle: same pings.
    assert_eq!(heads[1].survey.pings().len(), 3);
    assert!(
        heads[0].warnings.iter().any(|w| w.contains("skipped 2 of 5 pings")),
        "{:?}",
        heads[0].warnings
    );
    // Every beam valid (README: 256 valid of 256), starboard-positive: the
    // first beam (port-most) has the most negative rx steering.
    let ping = &heads[0].survey.pings()[0];
    assert_eq!(ping.beams.len(), 256);
    let (first, last) = (ping.beams[0].rx_steer_rad, ping.beams[255].rx_steer_rad);
    assert!(first < last, "{first} {last}");
    for b in &ping.beams {
        assert!(close(b.tx_steer_rad.to_degrees(), 1.25));
        assert!(b.twtt_s > 0.01 && b.twtt_s < 0.1);
        assert!(ping.tx_time_s(b) > 1.6e9);
    }
    // read_survey reads head 1 and says so.
    let (one, warnings) = read_survey_with(&p, &extrapolated()).expect("read");
    assert_eq!(one.installation(), heads[0].survey.installation());
    assert!(warnings.iter().any(|w| w.contains("2 RX heads")), "{warnings:?}");
    let two = read_survey_with(
        &p,
        &ReadOptions {
            rx_head: 2,
            ..extrapolated()
        },
    )
    .expect("head 2");
    assert_eq!(two.0.installation(), heads[1].survey.installation());
    let none = read_survey_with(
        &p,
        &ReadOptions {
            rx_head: 3,
            ..extrapolated()
        },
    );
    assert!(matches!(none, Err(FormatError::Survey { .. })), "{none:?}");
}

#[test]
fn all_attitude_signs_and_active_sensor() {
    let Some(p) = file("all/em2040_0077_20221109_123655_Belgica.all") else {
        return;
    };
    let f = wobble_formats::all::File::read(&p).expect("read");
    let raw = f.active_attitude();
    let (s, _) = read_survey_with(&p, &extrapolated()).expect("read");
    let att = s.attitude();
    assert_eq!(att.len(), raw.len());
    for (i, r) in raw.iter().enumerate().step_by(37) {
        let a = att.sample(i).expect("sample");
        assert!(close(a.time_s, r.time));
        assert!(close(a.roll_rad, r.roll_deg.to_radians()), "roll keeps its sign");
        assert!(close(a.pitch_rad, r.pitch_deg.to_radians()));
        assert!(close(a.heave_m, -r.heave_m), "heave becomes positive up");
    }
}

#[test]
fn all_single_head_and_strict_navigation() {
    // EM2040C: one head, only S1 in the installation; one position fix.
    let Some(p) = file("all/em2045_a-y_-1333931979274893952.all") else {
        return;
    };
    let strict = read_survey(&p);
    let Err(FormatError::Survey { reason, .. }) = strict else {
        panic!("one fix must not make a navigation: {strict:?}");
    };
    assert!(reason.contains("at least 2 position fixes"), "{reason}");
    let (s, warnings) = read_survey_with(&p, &extrapolated()).expect("extrapolated");
    assert!(
        warnings.iter().any(|w| w.contains("RX array taken as S1")),
        "{warnings:?}"
    );
    assert_eq!(s.installation().lever_arm_tx_m, s.installation().lever_arm_rx_m);
    assert_eq!(s.pings().len(), 27);
    // 374–396 valid of 400 per ping; real-time-cleaned beams are dropped too.
    for ping in s.pings() {
        assert!((300..=396).contains(&ping.beams.len()), "{}", ping.beams.len());
    }
    let keep = read_survey_with(
        &p,
        &ReadOptions {
            keep_cleaned_beams: true,
            ..extrapolated()
        },
    )
    .expect("read");
    assert!(keep.0.beam_count() >= s.beam_count());
}

#[test]
fn all_sectors_have_their_own_transmit_time() {
    let Some(p) = file("all/em710_g_-7041029013895133878.all") else {
        return;
    };
    let (s, _) = read_survey(&p).expect("read");
    assert!(!s.pings().is_empty());
    for ping in s.pings() {
        let mut sectors: Vec<u16> = ping.beams.iter().map(|b| b.sector).collect();
        sectors.sort_unstable();
        sectors.dedup();
        assert_eq!(sectors.len(), 3);
        let t = |k: u16| {
            ping.beams
                .iter()
                .find(|b| b.sector == k)
                .map(|b| ping.tx_time_s(b))
                .expect("sector")
        };
        assert!((t(0) - t(1) - 0.00085).abs() < 1e-5 && (t(2) - t(1) - 0.0017).abs() < 1e-5);
    }
    // The RX array is turned 180° (S2H = 179.98): that lives in the mount.
    assert!((s.installation().mount_rx.to_degrees()[2] - 179.98).abs() < 1e-9);
}

#[test]
fn kmall_survey() {
    let Some(p) = file("kmall/em2042_OS02_-7271638332082878302.kmall") else {
        return;
    };
    let (s, warnings) = read_survey(&p).expect("read");
    let i = s.installation();
    // TRAI_TX1 X/Y/Z + the centre-sector offset turned by the 177.92° mount.
    assert!((i.lever_arm_tx_m.x - (-0.512)).abs() < 0.001, "{:?}", i.lever_arm_tx_m);
    assert!(
        (i.lever_arm_tx_m.y - (-0.090 - 0.0065)).abs() < 0.001,
        "{:?}",
        i.lever_arm_tx_m
    );
    assert!(
        (i.lever_arm_rx_m.x - (-0.270 - 0.010)).abs() < 0.001,
        "{:?}",
        i.lever_arm_rx_m
    );
    assert!((i.mount_tx.to_degrees()[2] - 177.92).abs() < 1e-9);
    assert!((i.ref_below_waterline_m - (-0.670)).abs() < 1e-9);
    assert!((i.sound_speed_ms - 1480.708).abs() < 0.01);
    // 6 pings, 2 outside the 3 position fixes; pings sorted although the file is not.
    assert_eq!(s.pings().len(), 4, "{warnings:?}");
    assert!(s.pings().windows(2).all(|w| w[1].ping > w[0].ping));
    assert!(s.pings().iter().all(|p| p.beams.len() > 300));
    let heads = read_surveys(&p, &extrapolated()).expect("read");
    assert_eq!(heads.len(), 1);
    assert_eq!(heads[0].survey.pings().len(), 6);
    // A single #MRZ without installation or attitude cannot make a survey.
    if let Some(f) = file("kmall/em2040_MRZ_versionF.kmall") {
        let e = read_survey(&f).expect_err("no #IIP");
        assert!(e.to_string().contains("no installation parameters (#IIP)"), "{e}");
        assert!(e.to_string().contains("em2040_MRZ_versionF.kmall"), "{e}");
    }
}

#[test]
fn kmall_portable_head() {
    let Some(p) = file("kmall/em2040p_eg_-7360358516350552537.kmall") else {
        return;
    };
    let (s, _) = read_survey_with(&p, &extrapolated()).expect("read");
    let i = s.installation();
    // TRAI_HD1 (1.100, 0.020, 0.510) with the TX centre (ICX…) and RX (IRX…) offsets.
    assert!((i.lever_arm_tx_m - glam::DVec3::new(1.102, 0.020, 0.504)).length() < 1e-6);
    assert!((i.lever_arm_rx_m - glam::DVec3::new(1.304, 0.020, 0.4785)).length() < 1e-6);
    assert_eq!(s.pings().len(), 23);
    // Main valid detections only (444–479 per ping; no extra detections).
    assert!(s.pings().iter().all(|p| (440..=480).contains(&p.beams.len())));
}

#[test]
fn gsf_survey_assumptions() {
    let Some(p) = file("gsf/em302_GSF3_08_test_file.gsf") else {
        return;
    };
    let (s, warnings) = read_survey(&p).expect("read");
    assert!(warnings.iter().any(|w| w.contains("no installation")), "{warnings:?}");
    let i = s.installation();
    assert_eq!(i.lever_arm_tx_m, glam::DVec3::ZERO);
    assert_eq!(i.ref_below_waterline_m, 0.0);
    assert!((i.sound_speed_ms - 1541.9).abs() < 1e-9);
    assert_eq!(s.pings().len(), 8);
    // Port beams (GSF angle positive to port) get negative rx steering.
    let b = &s.pings()[0].beams[0];
    assert!(b.rx_steer_rad < -0.2, "{b:?}");
    assert!(b.twtt_s > 5.0);
}

#[test]
fn survey_readers() {
    let (Some(all), Some(kmall), Some(gsf)) = (
        file("all/em710_g_-7041029013895133878.all"),
        file("kmall/em2042_OS02_-7271638332082878302.kmall"),
        file("gsf/em302_gsfpy_test_data.gsf"),
    ) else {
        return;
    };
    let readers: [(&dyn SurveyReader, &PathBuf); 3] = [
        (&AllSurveyReader::default(), &all),
        (&KmallSurveyReader::default(), &kmall),
        (&GsfSurveyReader::default(), &gsf),
    ];
    for (i, (r, p)) in readers.iter().enumerate() {
        assert!(r.can_read(p), "{} {}", r.format_name(), p.display());
        let s = r.read(p).unwrap_or_else(|e| panic!("{}: {e}", r.format_name()));
        assert!(!s.pings().is_empty());
        // Each reader refuses the other formats.
        let other = readers[(i + 1) % 3].1;
        assert!(!r.can_read(other));
        assert!(r.read(other).is_err());
    }
    assert!(!AllSurveyReader::default().can_read(Path::new("/nonexistent.all")));
    assert_eq!(AllSurveyReader::default().format_name(), "kongsberg-all");
}

#[test]
fn local_frame() {
    let f = LocalFrame::new(51.5, 2.9);
    let (n, e) = f.to_local(51.5 + 1.0 / 60.0, 2.9);
    assert!(
        (n - 1853.0).abs() < 2.0,
        "one minute of latitude ≈ 1 nautical mile: {n}"
    );
    assert!(e.abs() < 1e-9);
}

#[test]
fn damaged_files_give_errors_or_surveys_never_panics() {
    let Some(files) = wobble_testdata::sample_files() else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("wobble-formats-survey-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let mut rng = common::Rng(7);
    for f in files {
        let bytes = std::fs::read(&f).expect("read");
        let ext = f.extension().and_then(|e| e.to_str()).unwrap_or("bin").to_string();
        for k in 0..6 {
            let mut b = bytes.clone();
            if k % 2 == 0 {
                b.truncate(rng.below(bytes.len()));
            } else {
                for _ in 0..8 {
                    let i = rng.below(b.len());
                    b[i] ^= 1 << rng.below(8);
                }
            }
            let p = dir.join(format!("damaged_{k}.{ext}"));
            std::fs::write(&p, &b).expect("write");
            let _ = read_surveys(&p, &extrapolated());
            let _ = read_survey(&p);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Vendor files trace their rays from the bistatic offset origin unless the
/// options say the interchange midpoint; nothing else in the survey changes.
#[test]
fn vendor_surveys_choose_the_bistatic_offset_origin() {
    use wobble_formats::RayOrigin;
    for rel in [
        "all/em2040_0077_20221109_123655_Belgica.all",
        "kmall/em2042_OS02_-7271638332082878302.kmall",
        "gsf/em302_gsfpy_test_data.gsf",
    ] {
        let Some(p) = file(rel) else {
            continue;
        };
        let (offset, _) = read_survey_with(&p, &extrapolated()).expect("read");
        assert_eq!(offset.ray_origin(), RayOrigin::BistaticOffset, "{rel}");
        let midpoint_options = ReadOptions {
            ray_origin: RayOrigin::Midpoint,
            ..extrapolated()
        };
        let (midpoint, _) = read_survey_with(&p, &midpoint_options).expect("read");
        assert_eq!(midpoint.ray_origin(), RayOrigin::Midpoint, "{rel}");
        assert_eq!(midpoint.with_ray_origin(RayOrigin::BistaticOffset), offset, "{rel}");
    }
}

/// `ReadOptions::array_sound_speed` on OS01, whose profile (1505.9 m/s at
/// the transducer) disagrees with the sonar's 1477.2 m/s.
#[test]
fn array_sound_speed_options() {
    use wobble_formats::ArraySoundSpeed;
    let Some(p) = file("kmall/em2042_OS01_-6133896825737735245.kmall") else {
        return;
    };
    let read = |choice| {
        let options = ReadOptions {
            array_sound_speed: choice,
            ..extrapolated()
        };
        read_survey_with(&p, &options).expect("read")
    };
    let (recorded, warnings) = read(ArraySoundSpeed::Recorded);
    assert!(warnings.iter().any(|w| w.contains("array_sound_speed")), "{warnings:?}");
    let (spliced, _) = read(ArraySoundSpeed::SplicedIntoProfile);
    let (profile, _) = read(ArraySoundSpeed::Profile);
    let i = recorded.installation();
    let tx_depth = i.ref_below_waterline_m + i.lever_arm_tx_m.z;
    assert!((i.sound_speed_ms - 1477.15).abs() < 0.1, "{}", i.sound_speed_ms);
    assert_eq!(spliced.installation(), i);
    assert!((profile.installation().sound_speed_ms - 1505.92).abs() < 0.01);
    let (rp, sp) = (recorded.svp().expect("profile"), spliced.svp().expect("profile"));
    assert_eq!(profile.svp(), Some(rp));
    // The spliced profile starts at the transmitter with the recorded speed
    // and keeps the deeper points.
    assert!((sp.depths_m()[0] - tx_depth).abs() < 1e-12);
    assert_eq!(sp.speeds_ms()[0], i.sound_speed_ms);
    assert_eq!(&sp.depths_m()[1..], &rp.depths_m()[1..]);
    assert!((sp.speed_at(25.0) - (1477.15 + (1505.92 - 1477.15) * (25.0 - tx_depth) / (50.0 - tx_depth))).abs() < 0.01);
}

const XTF: &str = "xtf/r2sonic2026_0009_150708_R2Testing.xtf";

/// The XTF file gives lever arms, mounts and sound speed but no waterline:
/// without one from the user it is refused by that field's name; with one,
/// the rest comes from the file header and the BTH0 records.
#[test]
fn xtf_survey_needs_the_waterline_and_takes_the_rest_from_the_file() {
    let Some(p) = file(XTF) else {
        return;
    };
    let refused = read_survey(&p).expect_err("no waterline in an XTF file");
    let message = refused.to_string();
    assert!(message.contains("ref_below_waterline_m"), "{message}");
    assert!(message.contains("--installation"), "{message}");
    assert!(
        !message.contains("lever_arm"),
        "the file gives the lever arms: {message}"
    );

    let waterline = wobble_survey::InstallationPatch {
        ref_below_waterline_m: Some(0.25),
        ..Default::default()
    };
    let options = ReadOptions {
        installation: waterline.clone(),
        ..ReadOptions::default()
    };
    let (survey, warnings) = read_survey_with(&p, &options).expect("XTF with a waterline");
    let inst = survey.installation();
    // XTF channel offsets X 5.341 starboard, Y 1.219 forward, Z 3.38 down.
    for arm in [inst.lever_arm_tx_m, inst.lever_arm_rx_m] {
        assert!(
            (arm - glam::DVec3::new(1.219, 5.341, 3.38)).abs().max_element() < 1e-6,
            "{arm}"
        );
    }
    let mount = inst.mount_rx.to_degrees();
    for (got, want) in mount.iter().zip([1.77, 2.81, 1.19]) {
        assert!((got - want).abs() < 1e-5, "{mount:?}");
    }
    assert_eq!(inst.mount_tx, inst.mount_rx);
    assert!(close(inst.ref_below_waterline_m, 0.25));
    // The median H0 sound speed (1514.96–1514.97 m/s over the line).
    assert!((inst.sound_speed_ms - 1514.97).abs() < 0.02, "{}", inst.sound_speed_ms);
    // 923 pings, 2 of them starting before the first attitude sample.
    assert_eq!(survey.pings().len(), 921);
    assert_eq!(survey.beam_count(), 921 * 256);
    assert!(
        warnings.iter().any(|w| w.contains("2 outside the attitude record")),
        "{warnings:?}"
    );
    assert!(
        warnings.iter().any(|w| w.contains("ref_below_waterline_m")),
        "{warnings:?}"
    );
    // Beams: travel time and angle as BTH0 gives them, the port-most first.
    let ping = &survey.pings()[0];
    let first = &ping.beams[0];
    assert!(first.rx_steer_rad < -1.0 && first.twtt_s > 0.01, "{first:?}");

    // A user's lever arm replaces the file's; the rest stays the file's.
    let options = ReadOptions {
        installation: wobble_survey::InstallationPatch {
            lever_arm_rx_m: Some(glam::DVec3::new(0.1, 0.2, 0.3)),
            ..waterline
        },
        ..ReadOptions::default()
    };
    let (survey, _) = read_survey_with(&p, &options).expect("XTF with a lever arm");
    assert_eq!(survey.installation().lever_arm_rx_m, glam::DVec3::new(0.1, 0.2, 0.3));
    assert!((survey.installation().lever_arm_tx_m.x - 1.219).abs() < 1e-6);
    // One head only.
    let two = ReadOptions {
        rx_head: 2,
        ..ReadOptions::default()
    };
    assert!(read_survey_with(&p, &two).is_err());
}

/// Files read with one origin share one local frame: the same file read in
/// the frame of a point one minute of latitude north and one of longitude
/// east of its first fix lands exactly where that frame puts it, for every
/// format; and the origin the reader used is reported.
#[test]
fn a_given_origin_puts_files_in_one_local_frame() {
    for rel in [
        "all/em2040_0077_20221109_123655_Belgica.all",
        "gsf/em302_GSF3_08_test_file.gsf",
        "kmall/em2040p_eg_-7360358516350552537.kmall",
    ] {
        let Some(p) = file(rel) else {
            continue;
        };
        let own = wobble_formats::read_survey_head(&p, &ReadOptions::default()).expect("reads");
        let (lat0, lon0) = own.origin_deg;
        let origin = (lat0 + 1.0 / 60.0, lon0 + 1.0 / 60.0);
        let moved = wobble_formats::read_survey_head(
            &p,
            &ReadOptions {
                origin_deg: Some(origin),
                ..ReadOptions::default()
            },
        )
        .expect("reads with an origin");
        assert_eq!(moved.origin_deg, origin, "{rel}");
        // Where the first file's origin lies in the new frame.
        let (dn, de) = LocalFrame::new(origin.0, origin.1).to_local(lat0, lon0);
        assert!((dn + 1853.0).abs() < 20.0 && de < -1000.0, "{rel}: ({dn}, {de})");
        let (a, b) = (own.survey.navigation().samples(), moved.survey.navigation().samples());
        assert_eq!(a.len(), b.len(), "{rel}");
        for (x, y) in a.iter().zip(b) {
            // Within the file's few km the two equirectangular frames differ
            // by a shift (and metres-scale terms of second order): compare
            // the shift at every fix against the one at the origin.
            let (lat, lon) = LocalFrame::new(lat0, lon0).to_geographic(x.north_m, x.east_m);
            let (n, e) = LocalFrame::new(origin.0, origin.1).to_local(lat, lon);
            assert!(
                (y.north_m - n).abs() < 0.01 && (y.east_m - e).abs() < 0.01,
                "{rel}: {:?} vs ({n}, {e})",
                y
            );
        }
    }
}
