//! Read a line in the interchange format, look at what it holds, and keep
//! it as the compact binary `.wbs`, read back unchanged.
//!
//! `cargo run --release -p wobble-survey --example read_line [-- DIR]`
//! (default: the `fixtures/combined` line of this repository).

use std::path::PathBuf;
use wobble_survey::{SurveyError, TruthDocument, binary, interchange};

fn main() -> Result<(), SurveyError> {
    let fixture = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/combined"));
    let dir = std::env::args().nth(1).map_or(fixture, PathBuf::from);
    let survey = interchange::read_survey_dir(&dir)?;
    let (start, end) = survey.attitude().span_s();
    let (pings, beams) = (survey.pings().len(), survey.beam_count());
    println!(
        "{}: {pings} pings, {beams} beams, attitude over {:.1} s",
        dir.display(),
        end - start
    );
    let sound_speed = survey.installation().sound_speed_ms;
    println!(
        "sound speed at the arrays {sound_speed} m/s, profile: {}",
        survey.svp().is_some()
    );
    if let Ok(truth) = TruthDocument::read(&dir.join("truth.json")) {
        let p = truth.parameters;
        println!("truth.json: latency {} s, roll scale {}", p.latency_s, p.roll_scale);
    }
    let wbs = std::env::temp_dir().join(format!("wobble-read-line-{}.wbs", std::process::id()));
    binary::write_survey(&wbs, &survey)?;
    let back = binary::read_survey(&wbs);
    std::fs::remove_file(&wbs).ok();
    let same = back? == survey;
    println!(
        "written as .wbs and read back: {}",
        if same { "identical" } else { "DIFFERENT" }
    );
    Ok(())
}
