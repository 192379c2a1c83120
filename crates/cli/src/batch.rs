//! `wobble batch`: many lines calibrated independently, in parallel.

use crate::input::read_survey;
use anyhow::{Context, Result, bail};
use clap::Args;
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;
use wobble_app::CalibrateOptions;
use wobble_calibrate::calibrate_owned;
use wobble_survey::interchange;

/// Arguments of `wobble batch`.
#[derive(Args, Debug)]
pub struct BatchArgs {
    /// A directory of lines (interchange sub-directories, .wbs, .all, .kmall or .gsf files), or a
    /// pattern with `*` in its last component (e.g. `survey/line_*`).
    pub lines: String,
    /// Results directory: one LINE.calibration.json per line, summary.csv and summary.json.
    #[arg(long)]
    pub out: PathBuf,
    /// Lines calibrated at the same time (default: the number of cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Seed of each line's global search.
    #[arg(long, default_value_t = CalibrateOptions::default().seed)]
    pub seed: u64,
    #[command(flatten)]
    pub installation: crate::input::InstallationArg,
}

/// One line's outcome, as written to the summary.
#[derive(Debug, Serialize)]
pub struct LineResult {
    /// The line's path.
    pub line: String,
    /// "ok" or "failed".
    pub status: &'static str,
    /// Error message of a failed line.
    pub error: Option<String>,
    /// Estimates and 1σ in file units (latency s, yaw degrees).
    pub parameters: Option<wobble_survey::ParameterValues>,
    /// 1σ.
    pub uncertainty_1sigma: Option<wobble_survey::ParameterUncertainties>,
    /// RMS before, m.
    pub rms_before_m: Option<f64>,
    /// RMS after, m.
    pub rms_after_m: Option<f64>,
    /// Soundings used.
    pub soundings_used: Option<usize>,
    /// Wall time, s.
    pub seconds: f64,
}

fn is_line(path: &Path) -> bool {
    if path.is_dir() {
        return path.join("beams.csv").exists();
    }
    matches!(
        path.extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref(),
        Some("wbs" | "all" | "kmall" | "gsf")
    )
}

fn matches_pattern(pattern: &str, name: &str) -> bool {
    let parts: Vec<&str> = pattern.split('*').collect();
    if parts.len() == 1 {
        return pattern == name;
    }
    let mut rest = name;
    for (i, part) in parts.iter().enumerate() {
        if i == 0 {
            let Some(r) = rest.strip_prefix(part) else { return false };
            rest = r;
        } else if i == parts.len() - 1 {
            return rest.ends_with(part);
        } else {
            let Some(pos) = rest.find(part) else { return false };
            rest = &rest[pos + part.len()..];
        }
    }
    true
}

/// The lines named by a directory or a pattern, sorted.
pub fn find_lines(spec: &str) -> Result<Vec<PathBuf>> {
    let path = PathBuf::from(spec);
    let mut lines = Vec::new();
    if path.is_dir() && !is_line(&path) {
        for entry in std::fs::read_dir(&path).with_context(|| format!("reading {}", path.display()))? {
            let p = entry?.path();
            if is_line(&p) {
                lines.push(p);
            }
        }
    } else if spec.contains('*') {
        let dir = path
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let pattern = path.file_name().and_then(|n| n.to_str()).unwrap_or("*");
        for entry in std::fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))? {
            let p = entry?.path();
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            if matches_pattern(pattern, name) && is_line(&p) {
                lines.push(p);
            }
        }
    } else if is_line(&path) {
        lines.push(path);
    }
    lines.sort();
    if lines.is_empty() {
        bail!("{spec}: no survey lines found (interchange directories, .wbs, .all, .kmall or .gsf files)");
    }
    Ok(lines)
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "line".into())
}

/// `wobble batch`.
pub fn batch(args: BatchArgs) -> Result<()> {
    let lines = find_lines(&args.lines)?;
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .context("starting the worker threads")?;
    let installation = args.installation.patch()?;
    let done = AtomicUsize::new(0);
    let total = lines.len();
    let started = Instant::now();
    eprintln!("calibrating {total} lines, {jobs} at a time");
    let config = CalibrateOptions {
        seed: args.seed,
        ..CalibrateOptions::default()
    }
    .config()?;
    let results: Vec<LineResult> = pool.install(|| {
        lines
            .par_iter()
            .map(|line| {
                let t = Instant::now();
                // Each line is read only when its turn comes, so memory stays
                // bounded by the lines in flight.
                let outcome = read_survey(line, &installation).and_then(|survey| {
                    let cal = calibrate_owned(survey, &config, &mut |_| {})?;
                    let doc = cal.to_document();
                    doc.write(&args.out.join(format!("{}.calibration.json", stem(line))))?;
                    Ok(doc)
                });
                let n = done.fetch_add(1, Ordering::SeqCst) + 1;
                let seconds = t.elapsed().as_secs_f64();
                match outcome {
                    Ok(doc) => {
                        eprintln!(
                            "[{n}/{total}] {}: ok ({seconds:.1} s, RMS {:.4} → {:.4} m)",
                            line.display(),
                            doc.rms_before_m.unwrap_or(f64::NAN),
                            doc.rms_after_m.unwrap_or(f64::NAN)
                        );
                        LineResult {
                            line: line.display().to_string(),
                            status: "ok",
                            error: None,
                            parameters: Some(doc.parameters),
                            uncertainty_1sigma: Some(doc.uncertainty_1sigma),
                            rms_before_m: doc.rms_before_m,
                            rms_after_m: doc.rms_after_m,
                            soundings_used: doc.soundings_used,
                            seconds,
                        }
                    }
                    Err(e) => {
                        eprintln!("[{n}/{total}] {}: FAILED: {}", line.display(), crate::describe(&e));
                        LineResult {
                            line: line.display().to_string(),
                            status: "failed",
                            error: Some(crate::describe(&e)),
                            parameters: None,
                            uncertainty_1sigma: None,
                            rms_before_m: None,
                            rms_after_m: None,
                            soundings_used: None,
                            seconds,
                        }
                    }
                }
            })
            .collect()
    });
    let mut csv = String::from(
        "line,status,latency_s,roll_scale,yaw_misalignment_deg,lever_arm_error_x_m,lever_arm_error_y_m,rms_before_m,rms_after_m,soundings_used,seconds,error\n",
    );
    for r in &results {
        let p = r.parameters;
        let f = |v: Option<f64>| v.map(|x| format!("{x}")).unwrap_or_default();
        csv.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{:.3},\"{}\"\n",
            r.line,
            r.status,
            f(p.map(|p| p.latency_s)),
            f(p.map(|p| p.roll_scale)),
            f(p.map(|p| p.yaw_misalignment_deg)),
            f(p.map(|p| p.lever_arm_error_x_m)),
            f(p.map(|p| p.lever_arm_error_y_m)),
            f(r.rms_before_m),
            f(r.rms_after_m),
            r.soundings_used.map(|n| n.to_string()).unwrap_or_default(),
            r.seconds,
            r.error.clone().unwrap_or_default().replace('"', "'")
        ));
    }
    interchange::write_atomically(&args.out.join("summary.csv"), csv.as_bytes())?;
    interchange::write_atomically(
        &args.out.join("summary.json"),
        serde_json::to_string_pretty(&results)?.as_bytes(),
    )?;
    let failed = results.iter().filter(|r| r.status != "ok").count();
    println!(
        "{} lines calibrated, {failed} failed, in {:.1} s ({:.1} lines per minute); summary in {}",
        total - failed,
        started.elapsed().as_secs_f64(),
        total as f64 / started.elapsed().as_secs_f64() * 60.0,
        args.out.join("summary.csv").display()
    );
    if failed == total {
        bail!("every line failed");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::matches_pattern;

    #[test]
    fn patterns() {
        assert!(matches_pattern("line_*", "line_01"));
        assert!(matches_pattern("*.all", "a.all"));
        assert!(!matches_pattern("*.all", "a.kmall.x"));
        assert!(matches_pattern("a*b*c", "aXbYc"));
        assert!(!matches_pattern("line_*", "other"));
    }
}
