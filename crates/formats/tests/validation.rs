//! Validation against the sonar: wobble's georeferencing of the raw range
//! and angle beams of every `.all` / `.kmall` sample file, compared with the
//! sonar's own XYZ 88 / `#MRZ` soundings (see `xyz_compare` and
//! `docs/validation.md`, whose tables `examples/validate.rs` prints).
//!
//! The bounds are regression guards set above today's figures: a sign,
//! mount, head-mapping or timing mistake in the conversion costs metres,
//! not centimetres.

mod common;
mod xyz_compare;

use std::path::Path;
use xyz_compare::{Geometry, Row, compare_dir};

fn rows(g: Geometry) -> Option<Vec<Row>> {
    let dir = Path::new(common::DATA_DIR);
    if !dir.is_dir() {
        println!("note: {} not found; skipping", dir.display());
        return None;
    }
    Some(compare_dir(dir, g))
}

fn find<'a>(rows: &'a [Row], file_prefix: &str, head: u8) -> &'a Row {
    rows.iter()
        .find(|r| r.file.starts_with(file_prefix) && r.head == head && r.skipped.is_none())
        .unwrap_or_else(|| panic!("no row for {file_prefix} head {head}"))
}

#[test]
fn wobble_geometry_reproduces_the_sonar_to_decimetres() {
    let Some(rows) = rows(Geometry::Wobble) else {
        return;
    };
    println!("{}", xyz_compare::markdown(&rows));
    let compared: Vec<&Row> = rows.iter().filter(|r| r.skipped.is_none()).collect();
    // 8 .all files (3 with two heads) and 3 .kmall files with attitude.
    assert_eq!(compared.len(), 14, "{rows:#?}");
    for r in &compared {
        assert!(r.beams > 400, "{}: only {} beams compared", r.file, r.beams);
        assert_eq!(r.failures, 0, "{}", r.file);
        assert!(r.depth.rms < 0.15, "{} head {}: depth {:?}", r.file, r.head, r.depth);
        assert!(r.across.rms < 0.25, "{} head {}: across {:?}", r.file, r.head, r.across);
        assert!(r.along.rms < 0.20, "{} head {}: along {:?}", r.file, r.head, r.along);
    }
    // The single-head EM2040C, which has co-located arrays, is within target
    // for most beams already.
    assert!(find(&rows, "em2045", 1).within_pct > 40.0);
    // The .kmall files without #IIP / #SKM are reported, not compared.
    assert_eq!(rows.iter().filter(|r| r.skipped.is_some()).count(), 2);
}

#[test]
fn proposed_geometry_meets_the_target_where_the_data_agree() {
    let Some(rows) = rows(Geometry::Proposed) else {
        return;
    };
    // EM710 a-f and g (128–209 m): every beam within max(0.02 m, 0.1 % of depth).
    for f in ["em710_a-f", "em710_g"] {
        let r = find(&rows, f, 1);
        assert!(r.within_pct > 99.0, "{f}: {r:?}");
    }
    // Dual-head EM2040s with a near-constant profile: most beams of one head
    // each (the other head keeps a 3–5 cm across-track bias).
    assert!(find(&rows, "em2040_0077", 2).within_pct > 80.0);
    assert!(find(&rows, "em2040_turbeams", 1).within_pct > 80.0);
    // EM2042 OS02: profile consistent with the sound speed at the arrays.
    let os02 = find(&rows, "em2042_OS02", 1);
    assert!(os02.within_pct > 85.0 && os02.depth.rms < 0.01, "{os02:?}");
    // Every EM2040 head: depth RMS under 2.5 cm (3–9 times better than today's geometry).
    for r in rows
        .iter()
        .filter(|r| r.skipped.is_none() && r.file.starts_with("em2040_"))
    {
        assert!(r.depth.rms < 0.025, "{} head {}: {:?}", r.file, r.head, r.depth);
        assert!(r.across.rms < 0.08, "{} head {}: {:?}", r.file, r.head, r.across);
    }
}

#[test]
fn heave_frozen_at_transmit_fits_the_em710s() {
    let Some(rows) = rows(Geometry::ProposedHeaveAtTransmit) else {
        return;
    };
    for f in ["em710_a-f", "em710_g", "em710_he"] {
        let r = find(&rows, f, 1);
        assert!(r.depth.mean.abs() < 0.015, "{f}: {r:?}");
        assert!(r.within_pct > 85.0, "{f}: {r:?}");
    }
}

#[test]
fn larger_u_z_is_the_root_in_front_of_the_rx_face_on_every_beam() {
    let dir = Path::new(common::DATA_DIR);
    if !dir.is_dir() {
        return;
    }
    let (checked, differ) = xyz_compare::root_rule_disagreements(dir);
    assert!(checked > 40_000, "{checked}");
    assert_eq!(differ, 0, "{differ} of {checked} beams");
}
