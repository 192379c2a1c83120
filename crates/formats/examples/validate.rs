//! Compares wobble's georeferencing of the raw range and angle beams with
//! the sonar's own soundings on every `.all` and `.kmall` sample file and
//! prints the tables of `docs/validation.md`.
//!
//! `cargo run --release -p wobble-formats --example validate [-- DATA_DIR] [--means] [--diagnostics] [--breakdown]`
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

#[path = "../tests/xyz_compare/mod.rs"]
mod xyz_compare;

use std::path::PathBuf;
use xyz_compare::{Geometry, Row, breakdown, compare_dir, compare_dir_detailed, markdown, short_name};

fn main() {
    let mut dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data"));
    let (mut means, mut details, mut scan) = (false, false, false);
    let mut geometries = vec![Geometry::Wobble, Geometry::Midpoint];
    for a in std::env::args().skip(1) {
        match a.as_str() {
            "--means" => means = true,
            "--breakdown" => details = true,
            "--mount-scan" => scan = true,
            "--diagnostics" => geometries.extend(Geometry::DIAGNOSTICS),
            _ => dir = PathBuf::from(a),
        }
    }
    for g in geometries {
        let detailed = compare_dir_detailed(&dir, g);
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
            let runs: Vec<Vec<Row>> = steps.iter().map(|&c| compare_dir(&dir, make(c))).collect();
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
