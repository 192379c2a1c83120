//! Times reading an interchange survey directory and prints the peak
//! resident memory of the process.
//!
//! ```text
//! cargo xtask measure read-timing DIR [REPEATS [BLOCK_BYTES]]
//! ```
//!
//! Prints one line per read: the beam count, seconds, the process's peak
//! RSS so far (`VmHWM` of `/proc/self/status`, Linux only) and the bytes
//! the beams themselves take. The
//! threads are rayon's (`RAYON_NUM_THREADS`); `BLOCK_BYTES` is
//! [`ReadOptions::block_bytes`](wobble_survey::interchange::ReadOptions).

use std::time::Instant;
use wobble_survey::interchange::{ReadOptions, read_survey_dir_with};

/// `VmHWM` of this process in MiB, if the platform reports it.
fn peak_rss_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

/// Reads `dir` `repeats` times (blocks of `block_bytes`, when given).
pub fn run(dir: &std::path::Path, repeats: usize, block_bytes: Option<usize>) -> anyhow::Result<()> {
    let mut options = ReadOptions::default();
    if let Some(bytes) = block_bytes {
        options.block_bytes = bytes;
    }
    println!("peak RSS before reading: {:.1} MiB", peak_rss_mib().unwrap_or(f64::NAN));
    for _ in 0..repeats {
        let start = Instant::now();
        let survey = read_survey_dir_with(dir, &options)?;
        let seconds = start.elapsed().as_secs_f64();
        let beam_bytes = survey.beam_count() * std::mem::size_of::<wobble_survey::Beam>();
        println!(
            "read {} beams in {} pings: {seconds:.3} s, peak RSS {:.1} MiB (the beams: {:.1} MiB)",
            survey.beam_count(),
            survey.pings().len(),
            peak_rss_mib().unwrap_or(f64::NAN),
            beam_bytes as f64 / (1024.0 * 1024.0)
        );
    }
    Ok(())
}
