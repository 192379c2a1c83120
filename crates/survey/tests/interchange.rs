//! The interchange reader and writer (interchange.md §2): every bad input
//! gives an error naming the file, line and column; write → read is the
//! identity, bit for bit.

#![allow(clippy::unwrap_used)]

use proptest::prelude::*;
use std::path::{Path, PathBuf};
use wobble_frames::Mount;
use wobble_survey::interchange::{
    InterchangeReader, degrees_for_file, read_survey_dir, representable_radians, write_survey_dir,
};
use wobble_survey::{
    AttitudeSample, AttitudeSeries, BeamRecord, ErrorParameters, Installation, Navigation, NavigationSample, Ping,
    RayOrigin, SoundSpeedProfile, Survey, SurveyError, SurveyReader, TruthDocument,
};

// ---------------------------------------------------------------------------
// A small valid survey directory, written by hand.

const INSTALLATION: &str = r#"{
  "format": "wobble-interchange/1",
  "lever_arm_tx_m": [0.5, -0.1, 0.3],
  "lever_arm_rx_m": [0.4, 0.1, 0.3],
  "mount_tx_deg": [0.1, -0.2, 0.3],
  "mount_rx_deg": [-0.15, 0.1, 0.2],
  "ref_below_waterline_m": 0.25,
  "sound_speed_ms": 1500.0
}
"#;

/// Attitude 100.0..=102.0 s at 10 Hz (header at line 1, time t_i at line i + 2).
fn attitude_csv() -> String {
    let mut s = String::from("time_s,roll_deg,pitch_deg,heading_deg,heave_m\n");
    for i in 0..=20 {
        s += &format!("{:.1},1,-0.5,45,0.01\n", 100.0 + i as f64 / 10.0);
    }
    s
}

/// Navigation 100.5..=101.5 s at 10 Hz (time t_i at line i + 2).
fn navigation_csv() -> String {
    let mut s = String::from("time_s,north_m,east_m\n");
    for i in 0..=10 {
        s += &format!("{:.1},{},{}\n", 100.5 + i as f64 / 10.0, i, 2 * i);
    }
    s
}

const BEAMS: &str = "ping,beam,tx_time_s,twtt_s,tx_steer_deg,rx_steer_deg
1,0,101.0,0.03,0.5,-45.0
1,1,101.0,0.03,0.5,0.0
1,2,101.0,0.03,0.5,45.0
2,0,101.2,0.03,-0.5,-45.0
2,1,101.2,0.03,-0.5,0.0
2,2,101.2,0.03,-0.5,45.0
";

fn put(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).unwrap();
}

fn fixture() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    put(dir.path(), "installation.json", INSTALLATION);
    put(dir.path(), "attitude.csv", &attitude_csv());
    put(dir.path(), "navigation.csv", &navigation_csv());
    put(dir.path(), "beams.csv", BEAMS);
    dir
}

/// The fixture with `name` replaced by `text`, read.
fn read_with(name: &str, text: &str) -> Result<Survey, SurveyError> {
    let dir = fixture();
    put(dir.path(), name, text);
    read_survey_dir(dir.path())
}

/// Replaces the first occurrence of `from` in `text` (which must occur).
fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "`{from}` not in the fixture");
    text.replacen(from, to, 1)
}

#[track_caller]
fn assert_bad_field(result: Result<Survey, SurveyError>, file: &str, line: usize, column: &str) -> String {
    let error = result.expect_err("the read must fail");
    let message = error.to_string();
    match &error {
        SurveyError::BadField {
            path,
            line: l,
            column: c,
            ..
        } => {
            assert!(path.ends_with(file), "{message}");
            assert_eq!(*l, line, "{message}");
            assert_eq!(c, column, "{message}");
        }
        other => panic!("expected BadField, got {other:?}"),
    }
    assert!(message.contains(file), "{message}");
    assert!(message.contains(&format!(":{line}:")), "{message}");
    assert!(message.contains(&format!("`{column}`")), "{message}");
    message
}

#[track_caller]
fn assert_missing_file(name: &str) {
    let dir = fixture();
    std::fs::remove_file(dir.path().join(name)).unwrap();
    let error = read_survey_dir(dir.path()).expect_err("must fail");
    assert!(
        matches!(&error, SurveyError::MissingFile { path, .. } if path.ends_with(name)),
        "{error:?}"
    );
    assert!(error.to_string().contains(name), "{error}");
}

// ---------------------------------------------------------------------------
// Bad input: one test per case.

#[test]
fn fixture_is_valid() {
    let survey = read_survey_dir(fixture().path()).unwrap();
    assert_eq!(survey.pings().len(), 2);
    assert_eq!(survey.beam_count(), 6);
    assert!(survey.svp().is_none());
    assert_eq!(survey.installation().mount_tx, Mount::from_degrees(0.1, -0.2, 0.3));
    assert_eq!(survey.installation().sound_speed_ms, 1500.0);
    assert_eq!(survey.pings()[0].beams[2].rx_steer_rad, 45f64.to_radians());
    assert_eq!(survey.attitude().roll_rad()[0], 1f64.to_radians());
}

#[test]
fn missing_installation_file() {
    assert_missing_file("installation.json");
}

#[test]
fn missing_attitude_file() {
    assert_missing_file("attitude.csv");
}

#[test]
fn missing_navigation_file() {
    assert_missing_file("navigation.csv");
}

#[test]
fn missing_beams_file() {
    assert_missing_file("beams.csv");
}

#[test]
fn missing_column() {
    let text = format!("# exported\n\n{}", attitude_csv().replace(",heave_m", ",heave"));
    let error = read_with("attitude.csv", &text).expect_err("must fail");
    assert!(
        matches!(&error, SurveyError::MissingColumn { path, line: 3, column: "heave_m" } if path.ends_with("attitude.csv")),
        "{error:?}"
    );
    let message = error.to_string();
    assert!(
        message.contains("attitude.csv:3:") && message.contains("`heave_m`"),
        "{message}"
    );
}

#[test]
fn unparseable_number() {
    let text = edit(&navigation_csv(), "100.7,2,4", "100.7,2.x,4");
    let message = assert_bad_field(read_with("navigation.csv", &text), "navigation.csv", 4, "north_m");
    assert!(message.contains("2.x"), "{message}");
}

#[test]
fn nan_is_rejected() {
    let text = edit(&attitude_csv(), "100.3,1,", "100.3,NaN,");
    assert_bad_field(read_with("attitude.csv", &text), "attitude.csv", 5, "roll_deg");
}

#[test]
fn infinity_is_rejected() {
    let text = edit(BEAMS, "2,1,101.2,0.03,", "2,1,101.2,inf,");
    assert_bad_field(read_with("beams.csv", &text), "beams.csv", 6, "twtt_s");
}

#[test]
fn attitude_times_not_increasing() {
    let text = edit(&attitude_csv(), "100.5,", "100.35,");
    let message = assert_bad_field(read_with("attitude.csv", &text), "attitude.csv", 7, "time_s");
    assert!(message.contains("line 6"), "names the previous line: {message}");
}

#[test]
fn navigation_times_not_increasing() {
    // A repeated time does not increase either.
    let text = edit(&navigation_csv(), "101.2,", "101.1,");
    assert_bad_field(read_with("navigation.csv", &text), "navigation.csv", 9, "time_s");
}

#[test]
fn beam_before_attitude_span() {
    let text = edit(BEAMS, "1,1,101.0,", "1,1,99.5,");
    let message = assert_bad_field(read_with("beams.csv", &text), "beams.csv", 3, "tx_time_s");
    assert!(message.contains("attitude span 100..102 s"), "{message}");
}

#[test]
fn beam_received_after_attitude_span() {
    let dir = fixture();
    // Navigation wider than attitude, so that the attitude span is the one hit.
    let mut nav = String::from("time_s,north_m,east_m\n");
    for i in 0..=30 {
        nav += &format!("{:.1},0,0\n", 99.5 + i as f64 / 10.0);
    }
    put(dir.path(), "navigation.csv", &nav);
    put(
        dir.path(),
        "beams.csv",
        &edit(BEAMS, "2,2,101.2,0.03,", "2,2,101.99,0.03,"),
    );
    let message = assert_bad_field(read_survey_dir(dir.path()), "beams.csv", 7, "twtt_s");
    assert!(message.contains("attitude span 100..102 s"), "{message}");
}

#[test]
fn beam_before_navigation_span() {
    let text = edit(BEAMS, "2,0,101.2,", "2,0,100.2,");
    let message = assert_bad_field(read_with("beams.csv", &text), "beams.csv", 5, "tx_time_s");
    assert!(message.contains("navigation span 100.5..101.5 s"), "{message}");
}

#[test]
fn beam_received_after_navigation_span() {
    let text = edit(BEAMS, "2,1,101.2,0.03,", "2,1,101.48,0.03,");
    let message = assert_bad_field(read_with("beams.csv", &text), "beams.csv", 6, "twtt_s");
    assert!(message.contains("navigation span 100.5..101.5 s"), "{message}");
}

#[test]
fn unknown_format_version() {
    let text = edit(INSTALLATION, "wobble-interchange/1", "wobble-interchange/2");
    let error = read_with("installation.json", &text).expect_err("must fail");
    assert!(
        matches!(&error, SurveyError::BadDocument { path, .. } if path.ends_with("installation.json")),
        "{error:?}"
    );
    let message = error.to_string();
    assert!(
        message.contains("installation.json") && message.contains("`wobble-interchange/2`"),
        "{message}"
    );
}

#[test]
fn missing_installation_key() {
    let text = edit(INSTALLATION, "\"sound_speed_ms\"", "\"speed_of_sound\"");
    let error = read_with("installation.json", &text).expect_err("must fail");
    assert!(matches!(error, SurveyError::BadDocument { .. }), "{error:?}");
    let message = error.to_string();
    assert!(
        message.contains("installation.json") && message.contains("`sound_speed_ms`"),
        "{message}"
    );
}

#[test]
fn installation_key_of_wrong_shape() {
    let text = edit(INSTALLATION, "[0.1, -0.2, 0.3]", "[0.1, -0.2]");
    let message = read_with("installation.json", &text)
        .expect_err("must fail")
        .to_string();
    assert!(
        message.contains("installation.json") && message.contains("`mount_tx_deg`"),
        "{message}"
    );
}

#[test]
fn malformed_installation_json_names_the_line() {
    let text = edit(INSTALLATION, "0.25,", "0.25");
    let error = read_with("installation.json", &text).expect_err("must fail");
    assert!(matches!(error, SurveyError::BadDocument { .. }), "{error:?}");
    let message = error.to_string();
    assert!(
        message.contains("installation.json") && message.contains("line 8"),
        "{message}"
    );
}

#[test]
fn empty_table() {
    let error = read_with(
        "beams.csv",
        "# no beams today\nping,beam,tx_time_s,twtt_s,tx_steer_deg,rx_steer_deg\n\n",
    )
    .expect_err("must fail");
    assert!(
        matches!(&error, SurveyError::EmptyTable { path } if path.ends_with("beams.csv")),
        "{error:?}"
    );
    assert!(error.to_string().contains("beams.csv"), "{error}");
}

#[test]
fn empty_file() {
    let error = read_with("navigation.csv", "").expect_err("must fail");
    assert!(
        matches!(&error, SurveyError::EmptyTable { path } if path.ends_with("navigation.csv")),
        "{error:?}"
    );
}

#[test]
fn short_row_names_the_first_missing_column() {
    let text = edit(BEAMS, "1,2,101.0,0.03,0.5,45.0", "1,2,101.0,0.03");
    let message = assert_bad_field(read_with("beams.csv", &text), "beams.csv", 4, "tx_steer_deg");
    assert!(message.contains("4 fields"), "{message}");
}

#[test]
fn long_row_is_rejected() {
    let text = edit(BEAMS, "1,2,101.0,0.03,0.5,45.0", "1,2,101.0,0.03,0.5,45.0,7");
    assert_bad_field(read_with("beams.csv", &text), "beams.csv", 4, "field 7");
}

#[test]
fn duplicate_beam_names_both_lines() {
    let text = format!("{BEAMS}1,1,101.0,0.03,0.5,1.0\n");
    let message = assert_bad_field(read_with("beams.csv", &text), "beams.csv", 8, "beam");
    assert!(message.contains("line 3"), "{message}");
}

#[test]
fn non_positive_travel_time() {
    let text = edit(BEAMS, "1,1,101.0,0.03,", "1,1,101.0,0,");
    assert_bad_field(read_with("beams.csv", &text), "beams.csv", 3, "twtt_s");
}

#[test]
fn steering_beyond_ninety_degrees() {
    let text = edit(BEAMS, "0.5,45.0", "0.5,90.0");
    assert_bad_field(read_with("beams.csv", &text), "beams.csv", 4, "rx_steer_deg");
}

#[test]
fn negative_ping_number() {
    let text = edit(BEAMS, "2,0,101.2", "-2,0,101.2");
    assert_bad_field(read_with("beams.csv", &text), "beams.csv", 5, "ping");
}

#[test]
fn svp_depth_not_increasing() {
    let dir = fixture();
    put(
        dir.path(),
        "svp.csv",
        "depth_m,sound_speed_ms\n0,1500\n10,1495\n# dip\n10,1490\n",
    );
    assert_bad_field(read_survey_dir(dir.path()), "svp.csv", 5, "depth_m");
}

#[test]
fn svp_empty_table() {
    let dir = fixture();
    put(dir.path(), "svp.csv", "depth_m,sound_speed_ms\n");
    let error = read_survey_dir(dir.path()).expect_err("must fail");
    assert!(
        matches!(&error, SurveyError::EmptyTable { path } if path.ends_with("svp.csv")),
        "{error:?}"
    );
}

#[test]
fn garbage_never_panics() {
    // Odd inputs of every kind end in an error, not a panic.
    let inputs = [
        ",,,,,",
        "\u{0}",
        "time_s\n1",
        "a,b\n\"1\",2",
        "time_s,north_m,east_m\n1e999,0,0",
        "{",
        "[]",
        "\u{feff}",
    ];
    for name in [
        "installation.json",
        "attitude.csv",
        "navigation.csv",
        "beams.csv",
        "svp.csv",
    ] {
        for text in inputs {
            assert!(read_with(name, text).is_err(), "{name}: {text:?}");
        }
    }
    // Invalid UTF-8.
    let dir = fixture();
    std::fs::write(dir.path().join("beams.csv"), b"ping,beam\n\xff\xfe\n").unwrap();
    assert!(read_survey_dir(dir.path()).is_err());
}

// ---------------------------------------------------------------------------
// Positive cases.

#[test]
fn columns_in_another_order() {
    let mut beams = String::from("rx_steer_deg,twtt_s,beam,tx_steer_deg,ping,tx_time_s\n");
    for line in BEAMS.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        beams += &format!("{},{},{},{},{},{}\n", f[5], f[3], f[1], f[4], f[0], f[2]);
    }
    let reordered = read_with("beams.csv", &beams).unwrap();
    assert_eq!(reordered, read_survey_dir(fixture().path()).unwrap());
}

#[test]
fn extra_columns_are_ignored() {
    let mut nav = String::from("quality, time_s ,north_m,comment,east_m,depth_m\n");
    for line in navigation_csv().lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        nav += &format!("4, {} ,{},fine,{},20.5\n", f[0], f[1], f[2]);
    }
    let extra = read_with("navigation.csv", &nav).unwrap();
    assert_eq!(extra, read_survey_dir(fixture().path()).unwrap());
}

#[test]
fn comments_and_blank_lines_anywhere() {
    let mut text = String::from("# attitude exported by hand\n\n   \n# another comment\n");
    for (i, line) in attitude_csv().lines().enumerate() {
        text += line;
        text += if i % 3 == 0 { "\r\n\n# between rows\n" } else { "\n" };
    }
    text += "\n# trailing comment";
    let commented = read_with("attitude.csv", &text).unwrap();
    assert_eq!(commented, read_survey_dir(fixture().path()).unwrap());
    // Errors still name the line as in the file: the second data row is line 9.
    let broken = text.replacen("100.1,1,", "100.1,x,", 1);
    assert_bad_field(read_with("attitude.csv", &broken), "attitude.csv", 9, "roll_deg");
}

#[test]
fn high_precision_times_keep_f64_precision() {
    let dir = fixture();
    let t0 = "1668000000.123456789";
    let mut attitude = String::from("time_s,roll_deg,pitch_deg,heading_deg,heave_m\n");
    let mut navigation = String::from("time_s,north_m,east_m\n");
    for i in 0..10 {
        // 1668000000.123456789 + i·0.02 written with all digits.
        let t = format!("1668000000.{:09}", 123_456_789 + i * 20_000_000);
        attitude += &format!("{t},0,0,10,0\n");
        navigation += &format!("{t},0,0\n");
    }
    put(dir.path(), "attitude.csv", &attitude);
    put(dir.path(), "navigation.csv", &navigation);
    put(
        dir.path(),
        "beams.csv",
        "ping,beam,tx_time_s,twtt_s,tx_steer_deg,rx_steer_deg\n7,0,1668000000.133456789,0.030000000001,0,10\n",
    );
    let survey = read_survey_dir(dir.path()).unwrap();
    let times = survey.attitude().times_s();
    let expected: f64 = t0.parse().unwrap();
    assert_eq!(times[0].to_bits(), expected.to_bits());
    assert_ne!(times[0], f64::from(expected as f32));
    let ping = &survey.pings()[0];
    let beam = ping.record(&ping.beams[0]);
    assert_eq!(beam.tx_time_s, "1668000000.133456789".parse::<f64>().unwrap());
    assert_eq!(beam.twtt_s, 0.030000000001);
    for (i, pair) in times.windows(2).enumerate() {
        assert!(
            (pair[1] - pair[0] - 0.02).abs() < 1e-6,
            "step {i}: {}",
            pair[1] - pair[0]
        );
    }
    assert!((beam.tx_time_s - times[0] - 0.01).abs() < 1e-6);
}

#[test]
fn heading_crossing_north_is_unwrapped() {
    let mut attitude = String::from("time_s,roll_deg,pitch_deg,heading_deg,heave_m\n");
    for (i, h) in [357.0, 358.0, 359.0, 0.0, 1.0, 2.0, 1.0, 359.5, 358.0]
        .iter()
        .enumerate()
    {
        attitude += &format!("{},0,0,{h},0\n", 100.0 + i as f64 * 0.25);
    }
    let survey = read_with("attitude.csv", &attitude).unwrap();
    let deg: Vec<f64> = survey.attitude().heading_rad().iter().map(|h| h.to_degrees()).collect();
    let want = [357.0, 358.0, 359.0, 360.0, 361.0, 362.0, 361.0, 359.5, 358.0];
    for (got, want) in deg.iter().zip(want) {
        assert!((got - want).abs() < 1e-9, "{deg:?}");
    }
    // Interpolation does not swing the long way round.
    let mid = survey.attitude().sample_at(100.625).unwrap().heading_rad.to_degrees();
    assert!((mid - 359.5).abs() < 1e-9, "{mid}");
}

#[test]
fn pings_sorted_beams_in_file_order_and_sectors() {
    let text = "ping,beam,tx_time_s,twtt_s,tx_steer_deg,rx_steer_deg,sector
9,5,101.2,0.03,0.5,10,2
9,1,101.2,0.03,0.5,-10,1
3,2,101.0,0.03,0.5,0,0
3,0,101.0,0.03,0.5,-20,1
";
    let survey = read_with("beams.csv", text).unwrap();
    let numbers: Vec<u64> = survey.pings().iter().map(|p| p.ping).collect();
    assert_eq!(numbers, [3, 9]);
    let beams: Vec<(u32, u16)> = survey.pings()[1].beams.iter().map(|b| (b.beam, b.sector)).collect();
    assert_eq!(beams, [(5, 2), (1, 1)]);
    assert_eq!(survey.pings()[0].beams[1].sector, 1);
    // Without the column, sector 0.
    assert!(
        read_survey_dir(fixture().path()).unwrap().pings()[0]
            .beams
            .iter()
            .all(|b| b.sector == 0)
    );
}

#[test]
fn svp_is_read() {
    let dir = fixture();
    put(
        dir.path(),
        "svp.csv",
        "# CTD cast\nsound_speed_ms,depth_m\n1500.5,0\n1495.25,10.5\n1490,40\n",
    );
    let survey = read_survey_dir(dir.path()).unwrap();
    let svp = survey.svp().unwrap();
    assert_eq!(svp.depths_m(), [0.0, 10.5, 40.0]);
    assert_eq!(svp.speeds_ms(), [1500.5, 1495.25, 1490.0]);
}

#[test]
fn interchange_reader_contract() {
    let reader = InterchangeReader;
    let dir = fixture();
    assert_eq!(reader.format_name(), "interchange");
    assert!(reader.can_read(dir.path()));
    assert!(!reader.can_read(&dir.path().join("beams.csv")));
    assert!(!reader.can_read(&dir.path().join("nowhere")));
    let empty = tempfile::tempdir().unwrap();
    assert!(!reader.can_read(empty.path()));
    assert_eq!(reader.read(dir.path()).unwrap(), read_survey_dir(dir.path()).unwrap());
}

// ---------------------------------------------------------------------------
// Round trips.

/// xorshift64*, uniform in [0, 1).
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn between(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
}

/// A realistic survey: 300 attitude samples at 50 Hz, navigation at 10 Hz,
/// 20 pings × 30 beams in 3 sectors, an svp, nonzero mounts and lever arms.
/// With `snap`, angles are made representable in degree files (attitude as
/// if recorded in degrees; steering through `representable_radians`, as a
/// simulator computing steering with `asin` would do); without, the raw
/// radians are kept.
fn realistic_survey(seed: u64, snap: bool) -> Survey {
    let mut rng = Rng(seed | 1);
    let angle = |rad: f64| {
        if snap { representable_radians(rad) } else { rad }
    };
    let t0 = 1_668_000_000.0 + rng.between(0.0, 1.0);
    let (phase_r, phase_p, phase_h) = (rng.between(0.0, 6.0), rng.between(0.0, 6.0), rng.between(0.0, 6.0));
    let samples: Vec<AttitudeSample> = (0..300)
        .map(|i| {
            let t = t0 + i as f64 / 50.0;
            let s = i as f64 / 50.0;
            let roll_deg = 4.0 * (0.9 * s + phase_r).sin() + rng.between(-0.01, 0.01);
            let pitch_deg = 1.5 * (0.6 * s + phase_p).sin();
            // Turning through north: 358° → 362° (unwrapped).
            let heading_deg = 358.0 + 0.66 * s + 0.2 * (0.3 * s + phase_h).sin();
            let heave = 0.3 * (0.8 * s).sin() + rng.between(-0.001, 0.001);
            let (r, p, h) = if snap {
                (roll_deg.to_radians(), pitch_deg.to_radians(), heading_deg.to_radians())
            } else {
                // Converted another way: arbitrary doubles, not all representable.
                let rad = |deg: f64| deg * std::f64::consts::PI / 180.0;
                (rad(roll_deg), rad(pitch_deg), rad(heading_deg))
            };
            AttitudeSample::new(t, r, p, h, heave)
        })
        .collect();
    let attitude = AttitudeSeries::new(samples).unwrap();
    let navigation = Navigation::new(
        (0..=60)
            .map(|i| NavigationSample {
                time_s: t0 + i as f64 / 10.0,
                north_m: 5_000_000.0 + 2.5 * i as f64 / 10.0 + rng.between(-0.01, 0.01),
                east_m: 400_000.0 - 0.1 * i as f64 / 10.0 + rng.between(-0.01, 0.01),
            })
            .collect(),
    )
    .unwrap();
    let pings = (0..20u64)
        .map(|p| {
            let ping_t = t0 + 0.5 + p as f64 * 0.25;
            let beams = (0..30u32)
                .map(|b| {
                    let sector = (b / 10) as u16;
                    let across = -1.0 + 2.0 * b as f64 / 29.0;
                    BeamRecord {
                        beam: b,
                        tx_time_s: ping_t + f64::from(sector) * 0.0017,
                        twtt_s: 0.03 / (1.0 - 0.5 * across.abs()) + rng.between(-1e-4, 1e-4),
                        tx_steer_rad: angle((0.01 * (f64::from(sector) - 1.0) + rng.between(-1e-3, 1e-3)).asin()),
                        rx_steer_rad: angle((0.85 * across).asin()),
                        sector,
                    }
                })
                .collect::<Vec<_>>();
            Ping::from_records(1000 + 3 * p, beams).unwrap()
        })
        .collect();
    let installation = Installation {
        lever_arm_tx_m: glam::DVec3::new(rng.between(-2.0, 2.0), rng.between(-1.0, 1.0), rng.between(0.0, 3.0)),
        lever_arm_rx_m: glam::DVec3::new(rng.between(-2.0, 2.0), rng.between(-1.0, 1.0), rng.between(0.0, 3.0)),
        mount_tx: if snap {
            Mount::from_degrees(rng.between(-1.0, 1.0), rng.between(-1.0, 1.0), rng.between(-2.0, 2.0))
        } else {
            Mount::new(
                rng.between(-0.02, 0.02),
                rng.between(-0.02, 0.02),
                rng.between(-0.04, 0.04),
            )
        },
        mount_rx: Mount::new(
            angle(rng.between(-0.02, 0.02)),
            angle(rng.between(-0.02, 0.02)),
            angle(rng.between(-0.04, 0.04)),
        ),
        ref_below_waterline_m: rng.between(0.0, 2.0),
        sound_speed_ms: rng.between(1450.0, 1540.0),
        ray_origin: RayOrigin::Midpoint,
        tx_sector_offsets: wobble_survey::TxSectorOffsets::NONE,
    };
    let depths = vec![0.0, 2.5, 7.25, 15.0, 40.0, 120.0];
    let speeds = depths
        .iter()
        .map(|d| 1500.0 - 0.1 * d + rng.between(-1.0, 1.0))
        .collect();
    let svp = SoundSpeedProfile::new(depths, speeds).unwrap();
    Survey::new(installation, attitude, navigation, pings, Some(svp)).unwrap()
}

/// Bit-identical comparison: the binary encoding holds every f64's bits.
fn bits(survey: &Survey) -> Vec<u8> {
    wobble_survey::binary::encode(survey).unwrap()
}

fn temporaries(dir: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().unwrap().to_string_lossy().contains(".tmp-"))
        .collect()
}

#[test]
fn write_then_read_is_bit_identical() {
    for seed in [1, 0xdead_beef, 42] {
        let survey = realistic_survey(seed, true);
        assert!(
            survey
                .attitude()
                .heading_rad()
                .iter()
                .any(|&h| h > std::f64::consts::TAU)
        );
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("line-1");
        let truth = TruthDocument::new(
            ErrorParameters {
                latency_s: 0.002,
                roll_scale: 1.01,
                yaw_misalignment_rad: 0.5f64.to_radians(),
                lever_arm_error_x_m: 0.05,
                lever_arm_error_y_m: -0.03,
                ..Default::default()
            },
            serde_json::json!({"kind": "plane", "depth_m": 20.0}),
        );
        write_survey_dir(&out, &survey, Some(&truth)).unwrap();
        let back = read_survey_dir(&out).unwrap();
        assert_eq!(back, survey);
        assert_eq!(bits(&back), bits(&survey), "bit-identical");
        // truth.json goes through serde_json, whose default float parsing
        // may be one ulp off: compare to a tolerance.
        let truth_back = TruthDocument::read(&out.join("truth.json")).unwrap();
        assert_eq!((&truth_back.format, &truth_back.seabed), (&truth.format, &truth.seabed));
        let (p, q) = (truth_back.parameters, truth.parameters);
        assert!(
            (p.latency_s - q.latency_s).abs() < 1e-15
                && (p.yaw_misalignment_deg - q.yaw_misalignment_deg).abs() < 1e-12
        );
        assert!(temporaries(&out).is_empty());
        // The files use the names of interchange §2.
        let beams = std::fs::read_to_string(out.join("beams.csv")).unwrap();
        assert!(beams.starts_with("ping,beam,tx_time_s,twtt_s,tx_steer_deg,rx_steer_deg,sector\n"));
        assert_eq!(beams.lines().count(), 1 + 20 * 30);
        let installation = std::fs::read_to_string(out.join("installation.json")).unwrap();
        assert!(
            installation.contains("\"format\": \"wobble-interchange/1\""),
            "{installation}"
        );
        // Writing what was read gives the same bytes.
        let again = dir.path().join("line-2");
        write_survey_dir(&again, &back, None).unwrap();
        for name in [
            "installation.json",
            "attitude.csv",
            "navigation.csv",
            "beams.csv",
            "svp.csv",
        ] {
            assert_eq!(
                std::fs::read(out.join(name)).unwrap(),
                std::fs::read(again.join(name)).unwrap(),
                "{name}"
            );
        }
    }
}

#[test]
fn unsnapped_angles_are_within_one_ulp_and_everything_else_exact() {
    let survey = realistic_survey(7, false);
    let dir = tempfile::tempdir().unwrap();
    write_survey_dir(dir.path(), &survey, None).unwrap();
    let back = read_survey_dir(dir.path()).unwrap();
    let near = |a: f64, b: f64| a == b || a == b.next_up() || a == b.next_down();
    let (a, b) = (survey.attitude(), back.attitude());
    assert_eq!(a.times_s(), b.times_s());
    assert_eq!(a.heave_m(), b.heave_m());
    for (x, y) in [
        (a.roll_rad(), b.roll_rad()),
        (a.pitch_rad(), b.pitch_rad()),
        (a.heading_rad(), b.heading_rad()),
    ] {
        assert!(x.iter().zip(y).all(|(x, y)| near(*x, *y)));
    }
    assert_eq!(survey.navigation(), back.navigation());
    assert_eq!(survey.svp(), back.svp());
    let (i, j) = (survey.installation(), back.installation());
    assert_eq!(
        (i.lever_arm_tx_m, i.lever_arm_rx_m),
        (j.lever_arm_tx_m, j.lever_arm_rx_m)
    );
    assert_eq!(
        (i.ref_below_waterline_m, i.sound_speed_ms),
        (j.ref_below_waterline_m, j.sound_speed_ms)
    );
    assert!(near(i.mount_tx.roll_rad, j.mount_tx.roll_rad) && near(i.mount_tx.heading_rad, j.mount_tx.heading_rad));
    for (p, q) in survey.pings().iter().zip(back.pings()) {
        assert_eq!(p.ping, q.ping);
        for (x, y) in p.records().zip(q.records()) {
            assert_eq!(
                (x.beam, x.tx_time_s, x.twtt_s, x.sector),
                (y.beam, y.tx_time_s, y.twtt_s, y.sector)
            );
            assert!(near(x.tx_steer_rad, y.tx_steer_rad) && near(x.rx_steer_rad, y.rx_steer_rad));
        }
    }
    // A second round trip is exact: what was read is representable.
    let again = tempfile::tempdir().unwrap();
    write_survey_dir(again.path(), &back, None).unwrap();
    assert_eq!(bits(&read_survey_dir(again.path()).unwrap()), bits(&back));
}

#[test]
fn writing_over_an_existing_survey_replaces_it() {
    let dir = tempfile::tempdir().unwrap();
    let first = realistic_survey(3, true);
    let truth = TruthDocument::new(ErrorParameters::default(), serde_json::json!({}));
    write_survey_dir(dir.path(), &first, Some(&truth)).unwrap();
    assert!(dir.path().join("svp.csv").exists() && dir.path().join("truth.json").exists());
    // The second survey has no profile, fewer pings and no truth.
    let (i, a, n, p, _) = realistic_survey(4, true).into_parts();
    let second = Survey::new(i, a, n, p.into_iter().take(5).collect(), None).unwrap();
    write_survey_dir(dir.path(), &second, None).unwrap();
    let back = read_survey_dir(dir.path()).unwrap();
    assert_eq!(bits(&back), bits(&second));
    assert!(!dir.path().join("svp.csv").exists(), "stale profile removed");
    assert!(!dir.path().join("truth.json").exists(), "stale truth removed");
    assert!(temporaries(dir.path()).is_empty());
}

#[test]
fn a_failed_write_leaves_the_old_survey_and_no_temporaries() {
    let dir = tempfile::tempdir().unwrap();
    let first = realistic_survey(5, true);
    write_survey_dir(dir.path(), &first, None).unwrap();
    let before: Vec<(String, Vec<u8>)> = ["installation.json", "attitude.csv", "navigation.csv", "svp.csv"]
        .iter()
        .map(|n| (n.to_string(), std::fs::read(dir.path().join(n)).unwrap()))
        .collect();
    // beams.csv becomes a (non-empty) directory: it cannot be replaced.
    std::fs::remove_file(dir.path().join("beams.csv")).unwrap();
    std::fs::create_dir(dir.path().join("beams.csv")).unwrap();
    std::fs::write(dir.path().join("beams.csv").join("keep"), b"x").unwrap();
    let error = write_survey_dir(dir.path(), &realistic_survey(6, true), None).expect_err("must fail");
    assert!(
        matches!(&error, SurveyError::Io { path, .. } if path.ends_with("beams.csv")),
        "{error:?}"
    );
    assert!(temporaries(dir.path()).is_empty(), "{:?}", temporaries(dir.path()));
    for (name, bytes) in before {
        assert_eq!(
            std::fs::read(dir.path().join(&name)).unwrap(),
            bytes,
            "{name} unchanged"
        );
    }
    // The target directory itself being a file fails cleanly too.
    let file = dir.path().join("plain-file");
    std::fs::write(&file, b"x").unwrap();
    assert!(matches!(
        write_survey_dir(&file, &first, None),
        Err(SurveyError::Io { .. })
    ));
}

#[test]
fn a_survey_without_beams_is_refused() {
    let (i, a, n, _, s) = realistic_survey(8, true).into_parts();
    let empty = Survey::new(i, a, n, vec![Ping::new(1)], s).unwrap();
    let dir = tempfile::tempdir().unwrap();
    assert!(matches!(
        write_survey_dir(dir.path(), &empty, None),
        Err(SurveyError::Invalid(_))
    ));
    assert!(
        std::fs::read_dir(dir.path()).unwrap().next().is_none(),
        "nothing written"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Any value that came from degrees round-trips exactly.
    #[test]
    fn degrees_round_trip_exactly(deg in -720.0f64..720.0) {
        let rad = deg.to_radians();
        let written = degrees_for_file(rad);
        let text = written.to_string();
        let back: f64 = text.parse().unwrap();
        prop_assert_eq!(back.to_radians().to_bits(), rad.to_bits());
    }

    /// Any radian value comes back exactly when a degree double converts to
    /// it exactly, else one ulp away; snapped values always come back exactly.
    #[test]
    fn radians_round_trip_to_the_nearest(rad in -7.0f64..7.0) {
        let back: f64 = degrees_for_file(rad).to_string().parse::<f64>().unwrap().to_radians();
        let snapped = representable_radians(rad);
        prop_assert_eq!(back.to_bits(), snapped.to_bits());
        prop_assert!(back == rad || back == rad.next_up() || back == rad.next_down());
        prop_assert_eq!(representable_radians(snapped).to_bits(), snapped.to_bits());
        // An exact preimage, searched well beyond the writer's own search.
        let (mut up, mut down) = (rad.to_degrees(), rad.to_degrees());
        let mut exact_exists = false;
        for _ in 0..32 {
            exact_exists |= up.to_radians().to_bits() == rad.to_bits() || down.to_radians().to_bits() == rad.to_bits();
            up = up.next_up();
            down = down.next_down();
        }
        prop_assert_eq!(exact_exists, back.to_bits() == rad.to_bits());
    }
}

/// `.wbs` keeps the ray origin: a midpoint survey is version 1 (the bytes of
/// before the origin existed), any other origin version 2, and both round
/// trip exactly; a version-1 file reads as a midpoint survey.
#[test]
fn binary_round_trips_the_ray_origin() {
    let midpoint = realistic_survey(7, true);
    assert_eq!(midpoint.ray_origin(), RayOrigin::Midpoint);
    let v1 = wobble_survey::binary::encode(&midpoint).unwrap();
    assert!(v1.starts_with(b"WOBBLE1\n"));
    let offset = midpoint.clone().with_ray_origin(RayOrigin::BistaticOffset);
    let v2 = wobble_survey::binary::encode(&offset).unwrap();
    assert!(v2.starts_with(b"WOBBLE2\n"));
    // Version 2 = version 1's body followed by the origin.
    assert_eq!(&v2[8..v1.len()], &v1[8..]);
    assert_eq!(v2.len(), v1.len() + 4);
    let dir = tempfile::tempdir().unwrap();
    for (survey, name) in [(&midpoint, "m.wbs"), (&offset, "o.wbs")] {
        let path = dir.path().join(name);
        wobble_survey::binary::write_survey(&path, survey).unwrap();
        let back = wobble_survey::binary::read_survey(&path).unwrap();
        assert_eq!(&back, survey);
        assert_eq!(back.ray_origin(), survey.ray_origin());
    }
    // A version-1 body under the version-2 magic lacks the origin; the
    // origin after a version-1 magic is trailing: both refused, no panic.
    let mut truncated = b"WOBBLE2\n".to_vec();
    truncated.extend_from_slice(&v1[8..]);
    assert!(matches!(
        wobble_survey::binary::decode(&truncated),
        Err(SurveyError::Binary(_))
    ));
    let mut trailing = b"WOBBLE1\n".to_vec();
    trailing.extend_from_slice(&v2[8..]);
    let e = wobble_survey::binary::decode(&trailing).unwrap_err();
    assert!(e.to_string().contains("4 trailing bytes"), "{e}");
    let mut unknown = v2.clone();
    let n = unknown.len();
    unknown[n - 4..].copy_from_slice(&7u32.to_le_bytes());
    assert!(wobble_survey::binary::decode(&unknown).is_err());
}

/// The interchange format has only the midpoint origin (§4): a survey with a
/// profile and the bistatic offset start is refused, not silently changed;
/// without a profile the origin plays no part and the survey is written.
#[test]
fn interchange_refuses_an_origin_it_cannot_express() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("line");
    let with_profile = realistic_survey(3, true).with_ray_origin(RayOrigin::BistaticOffset);
    let e = write_survey_dir(&out, &with_profile, None).unwrap_err();
    assert!(matches!(e, SurveyError::Invalid(_)), "{e}");
    assert!(e.to_string().contains("midpoint"), "{e}");
    assert!(!out.exists(), "nothing written");
    let (i, a, n, p, _) = with_profile.into_parts();
    let straight = Survey::new(i, a, n, p, None).unwrap();
    assert_eq!(straight.ray_origin(), RayOrigin::BistaticOffset);
    write_survey_dir(&out, &straight, None).unwrap();
    let back = read_survey_dir(&out).unwrap();
    assert_eq!(back.ray_origin(), RayOrigin::Midpoint);
    assert_eq!(back, straight.with_ray_origin(RayOrigin::Midpoint));
}

fn sector_table() -> wobble_survey::TxSectorOffsets {
    wobble_survey::TxSectorOffsets::new(vec![
        wobble_survey::SectorTable {
            sectors: 3,
            offsets_m: vec![
                glam::DVec3::new(0.0, -0.0554, -0.012),
                glam::DVec3::new(0.0, 0.0131, -0.006),
                glam::DVec3::new(0.0, 0.0554, -0.012),
            ],
        },
        wobble_survey::SectorTable {
            sectors: 1,
            offsets_m: vec![glam::DVec3::new(0.1, 0.0, 0.0)],
        },
    ])
    .unwrap()
}

/// `.wbs` keeps the transmit sector phase centres in version 3 (the
/// version-2 bytes followed by the table), and round trips them exactly; a
/// version-3 body under an older magic is refused, not misread.
#[test]
fn binary_round_trips_the_sector_phase_centres() {
    let offset = realistic_survey(7, true).with_ray_origin(RayOrigin::BistaticOffset);
    let v2 = wobble_survey::binary::encode(&offset).unwrap();
    let sectors = offset.clone().with_tx_sector_offsets(sector_table());
    let v3 = wobble_survey::binary::encode(&sectors).unwrap();
    assert!(v3.starts_with(b"WOBBLE3\n"));
    assert_eq!(&v3[8..v2.len()], &v2[8..]);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.wbs");
    wobble_survey::binary::write_survey(&path, &sectors).unwrap();
    let back = wobble_survey::binary::read_survey(&path).unwrap();
    assert_eq!(back, sectors);
    assert_eq!(back.installation().tx_sector_offsets, sector_table());
    let mut older = b"WOBBLE2\n".to_vec();
    older.extend_from_slice(&v3[8..]);
    assert!(wobble_survey::binary::decode(&older).is_err());
    // A table that decodes but does not validate (two offsets for three
    // sectors) is refused when read.
    let bad = offset.with_tx_sector_offsets(
        serde_json::from_str(r#"{"tables":[{"sectors":3,"offsets_m":[[0,0,0],[0,0,0]]}]}"#).unwrap(),
    );
    wobble_survey::binary::write_survey(&path, &bad).unwrap();
    let e = wobble_survey::binary::read_survey(&path).unwrap_err();
    assert!(e.to_string().contains("2 offsets for 3 sectors"), "{e}");
}

/// `installation.json` carries the sector table under wobble's own key
/// when there is one (and not otherwise), and reads it back exactly;
/// malformed tables name the key and the entry.
#[test]
fn installation_json_round_trips_the_sector_phase_centres() {
    let survey = realistic_survey(4, true).with_tx_sector_offsets(sector_table());
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("line");
    write_survey_dir(&out, &survey, None).unwrap();
    let text = std::fs::read_to_string(out.join("installation.json")).unwrap();
    assert!(text.contains("\"tx_sector_offsets_m\""), "{text}");
    let back = read_survey_dir(&out).unwrap();
    assert_eq!(back.installation().tx_sector_offsets, sector_table());
    assert_eq!(back, survey);

    let plain = dir.path().join("plain");
    write_survey_dir(&plain, &realistic_survey(4, true), None).unwrap();
    let text = std::fs::read_to_string(plain.join("installation.json")).unwrap();
    assert!(!text.contains("tx_sector_offsets_m"), "{text}");

    for (value, expected) in [
        ("3", "expected an array of sector tables"),
        (
            r#"[{"offsets_m": []}]"#,
            "tx_sector_offsets_m[0]`: missing key `sectors`",
        ),
        (
            r#"[{"sectors": 2.5, "offsets_m": []}]"#,
            "2.5 is not a count of sectors",
        ),
        (
            r#"[{"sectors": 1, "offsets_m": [[0, 0]]}]"#,
            "tx_sector_offsets_m[0].offsets_m[0]`: expected an array of 3 numbers",
        ),
        (
            r#"[{"sectors": 2, "offsets_m": [[0, 0, 0]]}]"#,
            "1 offsets for 2 sectors",
        ),
    ] {
        let edited = text.replacen("{", &format!("{{\n  \"tx_sector_offsets_m\": {value},"), 1);
        std::fs::write(plain.join("installation.json"), edited).unwrap();
        let e = read_survey_dir(&plain).unwrap_err().to_string();
        assert!(e.contains(expected) && e.contains("installation.json"), "{value}: {e}");
    }
}
