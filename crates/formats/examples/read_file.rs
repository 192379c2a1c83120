//! Read a vendor sonar file (Kongsberg `.all`/`.kmall`, GSF, R2Sonic XTF)
//! into wobble's survey model: what the file holds, then the survey made of
//! it, ready for `wobble_calibrate::calibrate`.
//!
//! `cargo run --release -p wobble-formats --example read_file [-- FILE]`
//! (default: a small EM2040 `.all` file of the sample data, in `$WOBBLE_DATA`
//! or else `../shared/data` beside the workspace).

use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let beside = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data"));
    let data = std::env::var_os("WOBBLE_DATA").map_or(beside, PathBuf::from);
    let sample = data.join("all/em2040_simon_7287506659992808476.all");
    let file = std::env::args().nth(1).map_or(sample, PathBuf::from);
    let ins = wobble_formats::inspect(&file)?;
    let sonar = ins.sonar_model.as_deref().unwrap_or("unknown sonar");
    println!(
        "{}: {} file, {sonar}, {} pings, {} RX heads",
        file.display(),
        ins.format,
        ins.pings,
        ins.rx_heads
    );
    let (survey, warnings) = wobble_formats::read_any(&file)?;
    let (pings, beams) = (survey.pings().len(), survey.beam_count());
    let points = survey.svp().map_or(0, |p| p.depths_m().len());
    println!("survey of head 1: {pings} pings, {beams} beams, a sound-speed profile of {points} points");
    let inst = survey.installation();
    println!("lever arms (m): tx {}, rx {}", inst.lever_arm_tx_m, inst.lever_arm_rx_m);
    for w in warnings {
        println!("warning: {w}");
    }
    Ok(())
}
