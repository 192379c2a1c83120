//! Compares wobble's georeferencing of the raw range and angle beams with
//! the sonar's own soundings on every `.all` and `.kmall` sample file and
//! prints the tables of `docs/validation.md`.
//!
//! `cargo xtask validate-formats [DATA_DIR] [--means] [--diagnostics] [--breakdown] [--mount-scan]`
//! (default data directory: `../shared/data` of the workspace). Without
//! options: wobble's table and the interchange-midpoint table. `--means`
//! adds the mean differences per file, `--diagnostics` the tables of the
//! diagnostic variants (straight rays; sound speed at the arrays from the
//! profile; heave frozen at transmit; motion-sensor offsets applied;
//! receive attitude taken at transmit; sectors at the ping time; internal
//! acoustic-centre offsets), `--breakdown` per-sector means and
//! the differences fitted against the across-track distance, and
//! `--mount-scan` the depth RMS, share within target and mean along/across
//! differences of every head with its RX mount roll or its TX mount pitch
//! changed by −0.16…+0.16°, or its beam times shifted by −40…+40 ms against
//! the attitude and navigation (sensitivity scans, not corrections: they say
//! what size of angle or time a residual is equivalent to).

// The comparison is the one `wobble-formats`' validation test asserts on;
// it is compiled here from beside that test so that the tables and the
// regression bounds can never come from two copies.
#[path = "../../crates/formats/tests/xyz_compare/mod.rs"]
mod xyz_compare;

use std::path::{Path, PathBuf};
use xyz_compare::{Geometry, Row, breakdown, compare_dir, compare_dir_detailed, markdown, short_name};

/// What to print besides the two main tables.
#[derive(Clone, Copy, Debug, Default)]
pub struct Extras {
    /// The mean differences per file.
    pub means: bool,
    /// The tables of the diagnostic geometries.
    pub diagnostics: bool,
    /// Per-sector means and the differences fitted against across-track.
    pub breakdown: bool,
    /// The mount-angle and timing sensitivity scans.
    pub mount_scan: bool,
}

/// The default data directory: `../shared/data` beside the workspace.
pub fn default_data_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/data"))
}

/// Prints the tables for every sample file under `dir`.
pub fn run(dir: &Path, extras: Extras) {
    let (means, details, scan) = (extras.means, extras.breakdown, extras.mount_scan);
    let mut geometries = vec![Geometry::Wobble, Geometry::Midpoint];
    if extras.diagnostics {
        geometries.extend(Geometry::DIAGNOSTICS);
    }
    for g in geometries {
        let detailed = compare_dir_detailed(dir, g);
        let rows: Vec<_> = detailed.iter().map(|(r, _)| r.clone()).collect();
        println!("### {}\n", g.title());
        println!("{}", markdown(&rows));
        if means {
            for r in rows.iter().filter(|r| r.skipped.is_none()) {
                println!(
                    "{} h{}: mean depth {:.1} m; mean differences depth {:+.3} across {:+.3} along {:+.3}; \
                     |tx depth − XYZ88| max {}; |datagram − attitude heading| max {:.3}°; mean pitch {:+.2}°; failures {}",
                    r.file,
                    r.head,
                    r.mean_depth_m,
                    r.depth.mean,
                    r.across.mean,
                    r.along.mean,
                    r.tx_depth_max.map_or("–".to_string(), |t| format!("{t:.3}")),
                    r.heading_diff_max_deg,
                    r.mean_pitch_deg,
                    r.failures
                );
            }
            println!();
        }
        if details {
            println!("{}", breakdown(&detailed));
        }
    }
    if scan {
        // (what, the scanned geometry, step, steps per unit)
        type Scan = (&'static str, fn(i16) -> Geometry, i16, f64);
        let scans: [Scan; 3] = [
            ("RX mount roll (°)", Geometry::RxRoll, 4, 100.0),
            ("TX mount pitch (°)", Geometry::TxPitch, 4, 100.0),
            ("beam times (s)", Geometry::TimeShift, 10, 1000.0),
        ];
        for (what, make, step, unit) in scans {
            let steps: Vec<i16> = (-4..=4).map(|k| step * k).collect();
            let runs: Vec<Vec<Row>> = steps.iter().map(|&c| compare_dir(dir, make(c))).collect();
            println!(
                "### scan: {what} changed — depth RMS m, share within target %, mean along / across differences m\n"
            );
            let head: Vec<String> = steps.iter().map(|c| format!("{:+.2}", f64::from(*c) / unit)).collect();
            println!("| file | head | {} |", head.join(" | "));
            println!("|---|---|{}", "---|".repeat(steps.len()));
            for (i, r) in runs[0].iter().enumerate().filter(|(_, r)| r.skipped.is_none()) {
                let cells: Vec<String> = runs
                    .iter()
                    .map(|run| {
                        let x = &run[i];
                        format!(
                            "{:.3} {:.0}% {:+.3}/{:+.3}",
                            x.depth.rms, x.within_pct, x.along.mean, x.across.mean
                        )
                    })
                    .collect();
                println!("| {} | {} | {} |", short_name(&r.file), r.head, cells.join(" | "));
            }
            println!();
        }
    }
}
