//! Compares wobble's georeferencing of the raw range and angle beams with
//! the sonar's own soundings on every `.all` and `.kmall` sample file and
//! prints the tables of `docs/validation.md`.
//!
//! `cargo run --release -p wobble-formats --example validate [-- DATA_DIR] [--means] [--diagnostics]`
//! (default data directory: `../shared/data` of the workspace). `--means`
//! adds the mean differences per file, `--diagnostics` the tables of the
//! diagnostic variants (straight rays; sound speed at the arrays from the
//! profile; heave frozen at transmit; motion-sensor offsets applied;
//! receive attitude taken at transmit).

#[path = "../tests/xyz_compare/mod.rs"]
mod xyz_compare;

use std::path::PathBuf;
use xyz_compare::{Geometry, compare_dir, markdown};

fn main() {
    let mut dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data"));
    let mut means = false;
    let mut geometries = vec![Geometry::Wobble, Geometry::Proposed];
    for a in std::env::args().skip(1) {
        if a == "--means" {
            means = true;
        } else if a == "--diagnostics" {
            geometries.extend([
                Geometry::WobbleStraight,
                Geometry::ProposedProfileSpeed,
                Geometry::ProposedHeaveAtTransmit,
                Geometry::ProposedSensorOffsets,
                Geometry::ProposedAttitudeAtTransmit,
            ]);
        } else {
            dir = PathBuf::from(a);
        }
    }
    for g in geometries {
        let rows = compare_dir(&dir, g);
        println!("### {}\n", g.title());
        println!("{}", markdown(&rows));
        if means {
            for r in rows.iter().filter(|r| r.skipped.is_none()) {
                println!(
                    "{} h{}: mean depth {:.1} m; mean differences depth {:+.3} across {:+.3} along {:+.3}; \
                     |tx depth − XYZ88| max {}; failures {}",
                    r.file,
                    r.head,
                    r.mean_depth_m,
                    r.depth.mean,
                    r.across.mean,
                    r.along.mean,
                    r.tx_depth_max.map_or("–".to_string(), |t| format!("{t:.3}")),
                    r.failures
                );
            }
            println!();
        }
    }
}
