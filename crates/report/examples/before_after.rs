//! A before/after report of a correction: the `combined` fixture line
//! corrected with its true errors (`truth.json`), written as `report.html`
//! with its shaded reliefs, charts and grids.
//!
//! `cargo run --release -p wobble-report --example before_after [-- OUT_DIR]`
//! (default: `wobble-before-after` in the temporary directory).

use std::path::{Path, PathBuf};
use wobble_calibrate::apply_calibration;
use wobble_motion::ErrorParameters;
use wobble_report::{KeyedSounding, ReportInput, ReportOptions, write_report};
use wobble_survey::{Survey, TruthDocument, binary};

/// The survey's soundings corrected with `errors`, keyed by ping and beam.
fn corrected(survey: &Survey, errors: &ErrorParameters) -> Vec<KeyedSounding> {
    let (soundings, _) = apply_calibration(survey, errors);
    let key = |s: wobble_calibrate::CorrectedSounding| KeyedSounding {
        ping: s.ping,
        beam: s.beam,
        north_m: s.north_m,
        east_m: s.east_m,
        depth_m: s.depth_m,
    };
    soundings.into_iter().map(key).collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let default = std::env::temp_dir().join("wobble-before-after");
    let out = std::env::args().nth(1).map_or(default, PathBuf::from);
    let fixtures = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures"));
    let survey = binary::read_survey(&fixtures.join("combined.wbs"))?;
    let truth = TruthDocument::read(&fixtures.join("combined.truth.json"))?
        .parameters
        .into();
    let (before, after) = (corrected(&survey, &ErrorParameters::NONE), corrected(&survey, &truth));
    let mut input = ReportInput::from_survey(&survey, &before, &after, None)?;
    input.title = "combined fixture, corrected with its true errors".into();
    let summary = write_report(&out, &input, &ReportOptions::default())?;
    let change = summary.ripple_energy_change_percent;
    println!(
        "wrote {}: ripple energy {change:+.1} % after",
        out.join("report.html").display()
    );
    Ok(())
}
