//! What the calibrating commands share: the progress bar and the printed summary.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::Write;
use wobble_calibrate::{Calibration, Parameter, ProgressEvent};
use wobble_motion::ErrorParameters;

pub(super) fn progress_bar(quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template("{spinner} {msg} [{bar:30}] {pos}/{len} ({elapsed})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar
}

/// Runs `run` with a progress bar fed by its calibration's progress events.
pub(super) fn with_progress<R>(quiet: bool, run: impl FnOnce(&mut dyn FnMut(ProgressEvent)) -> R) -> R {
    let bar = progress_bar(quiet);
    let mut sink = |e: ProgressEvent| match e {
        ProgressEvent::Global {
            generation,
            of,
            best_rms_m,
        } => {
            bar.set_length(of as u64);
            bar.set_position(generation as u64);
            bar.set_message(format!("global search, best RMS {:.4} m", best_rms_m));
        }
        ProgressEvent::Refine { iteration, rms_m } => {
            bar.set_message(format!("refining (iteration {iteration}), RMS {rms_m:.5} m"));
        }
        ProgressEvent::Stage(stage) => bar.set_message(stage.describe()),
    };
    let result = run(&mut sink);
    bar.finish_and_clear();
    result
}

pub(super) fn print_summary(cal: &Calibration, truth: Option<&ErrorParameters>, seconds: f64) {
    let values = cal.parameters.to_all_array();
    let truth_values = truth.map(|t| t.to_all_array());
    let mut out = std::io::stdout().lock();
    let _ = writeln!(
        out,
        "{:<18} {:>14} {:>12} {:>5}{}",
        "parameter",
        "estimate",
        "± 1σ",
        "unit",
        if truth.is_some() { "           truth" } else { "" }
    );
    // The five always; a site error when it was solved or is not zero.
    let shown = Parameter::ALL.into_iter().filter(|p| {
        !p.is_site()
            || cal.solved.contains(*p)
            || values[p.index()] != 0.0
            || truth_values.is_some_and(|t| t[p.index()] != 0.0)
    });
    for p in shown {
        let est = p.to_display(values[p.index()]);
        let sigma = cal.sigma[p.index()]
            .map(|s| format!("{:.6}", p.to_display(s)))
            .unwrap_or_else(|| {
                if cal.solved.contains(p) {
                    "n/a".into()
                } else {
                    "fixed".into()
                }
            });
        let t = truth_values
            .map(|t| format!("{:>16.6}", p.to_display(t[p.index()])))
            .unwrap_or_default();
        let _ = writeln!(
            out,
            "{:<18} {:>14.6} {:>12} {:>5}{}",
            p.cli_name(),
            est,
            sigma,
            p.display_unit(),
            t
        );
    }
    let _ = writeln!(
        out,
        "RMS about the surface: {:.4} m before, {:.4} m after ({} soundings, {} evaluations, {:.2} s)",
        cal.rms_before_m, cal.rms_after_m, cal.soundings_used, cal.evaluations, seconds
    );
    for w in &cal.warnings {
        let _ = writeln!(out, "warning: {w}");
    }
}
