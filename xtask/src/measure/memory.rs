//! Peak memory of a calibration: `cargo xtask measure memory [PINGS [DIR]]`.
//! Prints the peak resident set (VmHWM) after simulating and after calibrating.
use wobble_calibrate::{CalibrationConfig, calibrate};
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, simulate};

fn peak_kb() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}

fn current_kb() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}

/// Calibrates a simulated line of `pings` pings, or the interchange
/// directory `dir` when given, and prints the resident memory before and
/// the peak during the calibration.
pub fn run(pings: usize, dir: Option<&std::path::Path>) {
    let errors = ErrorParameters {
        latency_s: 0.01,
        roll_scale: 1.02,
        yaw_misalignment_rad: 0.035,
        lever_arm_error_x_m: 0.5,
        lever_arm_error_y_m: 0.5,
        ..Default::default()
    };
    // An interchange directory is read instead of simulating (to compare a
    // read survey with a simulated one).
    let survey = match dir {
        Some(dir) => wobble_survey::interchange::read_survey_dir(dir).expect("reads"),
        None => {
            simulate(&SimConfig {
                pings,
                errors,
                ..SimConfig::default()
            })
            .expect("sim")
            .survey
        }
    };
    let n = survey.beam_count();
    // Reset the high-water mark so only the calibration is measured.
    let _ = std::fs::write("/proc/self/clear_refs", "5");
    let before = current_kb();
    let t = std::time::Instant::now();
    let mut last_kind = 0u8;
    let phase_start = std::time::Instant::now();
    let cal = calibrate(&survey, &CalibrationConfig::default(), &mut |e| {
        let kind = match e {
            wobble_calibrate::ProgressEvent::Global { .. } => 1,
            wobble_calibrate::ProgressEvent::Refine { .. } => 2,
            // A single line has no stages of a site.
            wobble_calibrate::ProgressEvent::Stage(_) => return,
        };
        if kind != last_kind {
            eprintln!(
                "{:.2} s: {}",
                phase_start.elapsed().as_secs_f64(),
                if kind == 1 {
                    "global search starts"
                } else {
                    "refinement starts"
                }
            );
            last_kind = kind;
        }
        if let wobble_calibrate::ProgressEvent::Refine { iteration, rms_m } = e {
            eprintln!(
                "{:.2} s: refine iteration {iteration}, rms {rms_m:.6}",
                phase_start.elapsed().as_secs_f64()
            );
        }
    })
    .expect("cal");
    let peak = peak_kb();
    println!(
        "{n} soundings: resident before calibration {:.1} MB ({:.0} B/sounding for the survey model and simulator), peak during calibration {:.1} MB: {:.0} B per sounding above the survey; {:.2} s; latency {:.4} ms",
        before as f64 / 1e3,
        before as f64 * 1e3 / n as f64,
        peak as f64 / 1e3,
        (peak.saturating_sub(before)) as f64 * 1e3 / n as f64,
        t.elapsed().as_secs_f64(),
        cal.parameters.latency_s * 1e3
    );
}
