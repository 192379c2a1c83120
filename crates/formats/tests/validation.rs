//! Validation against the sonar: wobble's georeferencing of the raw range
//! and angle beams of every `.all` / `.kmall` sample file, compared with the
//! sonar's own XYZ 88 / `#MRZ` soundings (see `xyz_compare` and
//! `docs/validation.md`, whose tables `cargo xtask validate-formats` prints).
//!
//! The bounds are regression guards set just above today's figures (see
//! the table in `docs/validation.md`): a sign, mount, head-mapping, ray
//! origin or timing mistake in the conversion or the geometry costs
//! centimetres to metres, and fails them.

mod xyz_compare;

use std::path::Path;
use xyz_compare::{Geometry, Row, compare_dir};

fn rows(g: Geometry) -> Option<Vec<Row>> {
    let dir = Path::new(wobble_testdata::DATA_DIR);
    if wobble_testdata::missing(dir) {
        return None;
    }
    Some(compare_dir(dir, g))
}

fn find<'a>(rows: &'a [Row], file_prefix: &str, head: u8) -> &'a Row {
    rows.iter()
        .find(|r| r.file.starts_with(file_prefix) && r.head == head && r.skipped.is_none())
        .unwrap_or_else(|| panic!("no row for {file_prefix} head {head}"))
}

/// (file prefix, head, largest depth RMS m, largest across RMS m, largest
/// along RMS m, smallest share of beams within target %) for wobble's
/// geometry: today's figures plus a margin of about 20 % (at least 3 mm,
/// 5 points).
const WOBBLE_GUARDS: [(&str, u8, f64, f64, f64, f64); 15] = [
    ("em2040_0077", 1, 0.014, 0.035, 0.009, 0.0),
    ("em2040_0077", 2, 0.008, 0.021, 0.007, 80.0),
    ("em2040_a-c", 1, 0.014, 0.087, 0.130, 0.0),
    ("em2040_a-c", 2, 0.015, 0.063, 0.144, 0.0),
    ("em2040_simon", 1, 0.010, 0.020, 0.008, 95.0),
    ("em2040_turbeams", 1, 0.022, 0.010, 0.018, 83.0),
    ("em2040_turbeams", 2, 0.024, 0.055, 0.017, 0.0),
    ("em2045", 1, 0.017, 0.023, 0.022, 40.0),
    ("em710_0000", 1, 0.271, 0.320, 0.044, 0.0),
    ("em710_a-f", 1, 0.119, 0.076, 0.023, 99.0),
    ("em710_g", 1, 0.030, 0.060, 0.015, 99.5),
    ("em710_he", 1, 0.134, 0.053, 0.041, 58.0),
    ("em2040p_eg", 1, 0.049, 0.067, 0.006, 15.0),
    ("em2042_OS01", 1, 0.132, 0.244, 0.013, 0.0),
    ("em2042_OS02", 1, 0.007, 0.010, 0.003, 92.0),
];

#[test]
fn wobble_geometry_reproduces_the_sonar() {
    let Some(rows) = rows(Geometry::Wobble) else {
        return;
    };
    println!("{}", xyz_compare::markdown(&rows));
    let compared: Vec<&Row> = rows.iter().filter(|r| r.skipped.is_none()).collect();
    // 9 .all files (3 with two heads) and 3 .kmall files with attitude.
    assert_eq!(compared.len(), WOBBLE_GUARDS.len(), "{rows:#?}");
    for r in &compared {
        assert!(r.beams > 400, "{}: only {} beams compared", r.file, r.beams);
        assert_eq!(r.failures, 0, "{}", r.file);
    }
    for (file, head, depth, across, along, within) in WOBBLE_GUARDS {
        let r = find(&rows, file, head);
        assert!(r.depth.rms <= depth, "{file} head {head}: depth {:?}", r.depth);
        assert!(r.across.rms <= across, "{file} head {head}: across {:?}", r.across);
        assert!(r.along.rms <= along, "{file} head {head}: along {:?}", r.along);
        assert!(
            r.within_pct >= within,
            "{file} head {head}: {:.1} % within target",
            r.within_pct
        );
    }
    // Every EM2040 head (separate TX and RX arrays): depth RMS under 2.5 cm.
    for r in compared.iter().filter(|r| r.file.starts_with("em2040_")) {
        assert!(r.depth.rms < 0.025, "{} head {}: {:?}", r.file, r.head, r.depth);
    }
    // The .kmall files without #IIP / #SKM are reported, not compared.
    assert_eq!(rows.iter().filter(|r| r.skipped.is_some()).count(), 2);
}

/// The interchange midpoint origin (`RayOrigin::Midpoint`) is 4–19 times
/// worse in depth wherever the arrays are apart, and no worse where they
/// nearly coincide (the EM2040C).
#[test]
fn midpoint_origin_is_worse_where_the_arrays_are_apart() {
    let (Some(wobble), Some(midpoint)) = (rows(Geometry::Wobble), rows(Geometry::Midpoint)) else {
        return;
    };
    for (file, head) in [
        ("em2040_0077", 1),
        ("em2040_0077", 2),
        ("em2040_a-c", 1),
        ("em2040_a-c", 2),
        ("em2040_simon", 1),
        ("em2040_turbeams", 1),
        ("em2040_turbeams", 2),
        ("em2042_OS02", 1),
    ] {
        let (w, m) = (find(&wobble, file, head), find(&midpoint, file, head));
        assert!(
            m.depth.rms > 3.0 * w.depth.rms,
            "{file} head {head}: {:?} vs {:?}",
            m.depth,
            w.depth
        );
    }
    for (file, head) in [("em710_a-f", 1), ("em710_g", 1), ("em2042_OS02", 1)] {
        let (w, m) = (find(&wobble, file, head), find(&midpoint, file, head));
        assert!(
            m.along.rms > 3.0 * w.along.rms,
            "{file} head {head}: {:?} vs {:?}",
            m.along,
            w.along
        );
    }
    let (w, m) = (find(&wobble, "em2045", 1), find(&midpoint, "em2045", 1));
    assert!(
        (m.depth.rms - w.depth.rms).abs() < 0.002,
        "{:?} vs {:?}",
        m.depth,
        w.depth
    );
}

#[test]
fn heave_frozen_at_transmit_fits_the_em710s() {
    let Some(rows) = rows(Geometry::HeaveAtTransmit) else {
        return;
    };
    for f in ["em710_a-f", "em710_g", "em710_he"] {
        let r = find(&rows, f, 1);
        assert!(r.depth.mean.abs() < 0.015, "{f}: {r:?}");
        assert!(r.within_pct > 85.0, "{f}: {r:?}");
    }
}

/// The transmit sectors' own phase centres (port sector to port, the
/// readers' `tx_sector_offsets`) explain the 3-sector EM2040 `simon` and
/// EM2042 `OS02` residuals: without them both fall back.
#[test]
fn sector_phase_centres_fit_the_three_sector_files() {
    let (Some(rows), Some(without)) = (rows(Geometry::Wobble), rows(Geometry::NoSectorOffsets)) else {
        return;
    };
    let simon = find(&rows, "em2040_simon", 1);
    assert!(simon.within_pct > 99.0 && simon.depth.rms < 0.009, "{simon:?}");
    let os02 = find(&rows, "em2042_OS02", 1);
    assert!(os02.within_pct > 95.0 && os02.depth.rms < 0.006, "{os02:?}");
    assert!(find(&without, "em2040_simon", 1).within_pct < 80.0);
    assert!(find(&without, "em2042_OS02", 1).within_pct < 93.0);
}

/// `.kmall` sound speed at the arrays: OS01's soundings follow the
/// recorded speed spliced into the profile, eg's the profile's own speed.
#[test]
fn sound_speed_at_the_arrays_differs_between_kmall_files() {
    let (Some(spliced), Some(profile)) = (rows(Geometry::SplicedProfile), rows(Geometry::ProfileSpeed)) else {
        return;
    };
    let os01 = find(&spliced, "em2042_OS01", 1);
    assert!(os01.within_pct > 85.0 && os01.depth.rms < 0.006, "{os01:?}");
    let eg = find(&profile, "em2040p_eg", 1);
    assert!(eg.within_pct > 99.0 && eg.depth.rms < 0.006, "{eg:?}");
    // And the other way round, each is wrong for the other file.
    assert!(find(&profile, "em2042_OS01", 1).within_pct < 5.0);
    assert!(find(&spliced, "em2040p_eg", 1).within_pct < 5.0);
    // em710_g: the spliced profile halves the depth RMS; the profile's
    // speed at the arrays costs a metre.
    assert!(find(&spliced, "em710_g", 1).depth.rms < 0.015);
    assert!(find(&profile, "em710_g", 1).depth.rms > 0.5);
}

#[test]
fn larger_u_z_is_the_root_in_front_of_the_rx_face_on_every_beam() {
    let dir = Path::new(wobble_testdata::DATA_DIR);
    if wobble_testdata::missing(dir) {
        return;
    }
    let (checked, differ) = xyz_compare::root_rule_disagreements(dir);
    assert!(checked > 40_000, "{checked}");
    assert_eq!(differ, 0, "{differ} of {checked} beams");
}

/// The diagnostics that change the array poses rebuild them as the library
/// does: unchanged, they reproduce `georeference_beam` to rounding.
#[test]
fn diagnostic_poses_are_the_library_poses() {
    let dir = Path::new(wobble_testdata::DATA_DIR);
    if wobble_testdata::missing(dir) {
        return;
    }
    let (beams, worst) = xyz_compare::pose_path_agreement(dir);
    assert!(beams > 40_000, "{beams}");
    assert!(worst < 1e-9, "{worst} m");
}
