//! Writing a survey directory: every file staged under a temporary name,
//! then all renamed into place; the CSV tables' text.

use super::installation_file::installation_json;
use super::origin_file::origin_json;
use super::{
    ATTITUDE_FILE, BEAMS_FILE, INSTALLATION_FILE, NAVIGATION_FILE, ORIGIN_FILE, SVP_FILE, TRUTH_FILE, bad_document,
    degrees_for_file,
};
use crate::atomic::{Staged, commit_all};
use crate::{AttitudeSeries, Navigation, Ping, RayOrigin, SoundSpeedProfile, Survey, SurveyError, TruthDocument};
use std::fmt::Write as _;
use std::path::Path;

/// Writes `survey` (and `truth`, if given, as `truth.json`) into the
/// directory `dir`, creating it if needed. Angles are written in degrees,
/// chosen so that reading the directory back with [`read_survey_dir`](super::read_survey_dir) gives
/// a survey equal to `survey`, every `f64` bit for bit (see
/// [`degrees_for_file`] for the rare angle that cannot be).
///
/// Every file is first written to a temporary name in `dir` and flushed;
/// only when all are written are they renamed over the old files, so a
/// failure while writing leaves the old survey in place and no temporary
/// behind. A stale `svp.csv` (or `truth.json`) of a previous survey is
/// removed when `survey` has no profile (or `truth` is `None`), so that the
/// directory describes exactly the new survey.
///
/// `beams.csv` has one row per beam, so a ping without beams is not
/// written (and absent after reading back); a survey without any beam is
/// refused ([`SurveyError::Invalid`]) since the reader rejects an empty
/// `beams.csv`.
///
/// The interchange format traces rays through `svp.csv` from the midpoint
/// of the arrays (§4) and has no place for another origin: a survey with a
/// profile and a [`RayOrigin`] other than [`RayOrigin::Midpoint`] (a vendor
/// file's) is refused rather than written with a geometry it did not have
/// (write it as `.wbs`, or choose the midpoint with
/// [`Survey::with_ray_origin`]). Without a profile the origin plays no part
/// and such a survey is written (and reads back as a midpoint survey).
pub fn write_survey_dir(dir: &Path, survey: &Survey, truth: Option<&TruthDocument>) -> Result<(), SurveyError> {
    if survey.beam_count() == 0 {
        // beams.csv would have no data rows, which the reader rejects.
        return Err(SurveyError::Invalid(format!(
            "{}: a survey without beams cannot be written in the interchange format",
            dir.display()
        )));
    }
    if survey.svp().is_some() && survey.ray_origin() != RayOrigin::Midpoint {
        return Err(SurveyError::Invalid(format!(
            "{}: the survey traces its rays through the profile from an origin other than the midpoint of the \
             arrays ({:?}), which the interchange format cannot express (interchange §4); write it as .wbs",
            dir.display(),
            survey.ray_origin()
        )));
    }
    std::fs::create_dir_all(dir).map_err(|e| SurveyError::io(dir, e))?;
    let mut files: Vec<(&str, Vec<u8>)> = vec![
        (
            INSTALLATION_FILE,
            installation_json(&dir.join(INSTALLATION_FILE), survey.installation())?.into_bytes(),
        ),
        (ATTITUDE_FILE, attitude_csv(survey.attitude()).into_bytes()),
        (NAVIGATION_FILE, navigation_csv(survey.navigation()).into_bytes()),
        (BEAMS_FILE, beams_csv(survey.pings()).into_bytes()),
    ];
    if let Some(svp) = survey.svp() {
        files.push((SVP_FILE, svp_csv(svp).into_bytes()));
    }
    if let Some(origin) = survey.origin() {
        files.push((ORIGIN_FILE, origin_json(&dir.join(ORIGIN_FILE), origin)?.into_bytes()));
    }
    if let Some(truth) = truth {
        let path = dir.join(TRUTH_FILE);
        let text = serde_json::to_string_pretty(truth).map_err(|e| bad_document(&path, e.to_string()))?;
        files.push((TRUTH_FILE, text.into_bytes()));
    }
    // Phase 1: all temporaries (dropping the vector on an error removes them).
    let staged = files
        .iter()
        .map(|(name, bytes)| Staged::new(&dir.join(name), bytes))
        .collect::<Result<Vec<_>, _>>()?;
    // Phase 2: the renames.
    commit_all(staged)?;
    let stale = [
        (SVP_FILE, survey.svp().is_none()),
        (TRUTH_FILE, truth.is_none()),
        (ORIGIN_FILE, survey.origin().is_none()),
    ];
    for (name, is_stale) in stale {
        let path = dir.join(name);
        if is_stale && path.is_file() {
            std::fs::remove_file(&path).map_err(|e| SurveyError::io(&path, e))?;
        }
    }
    // Make the renames durable (best effort: not every platform can sync a
    // directory).
    if let Ok(handle) = std::fs::File::open(dir) {
        let _ = handle.sync_all();
    }
    Ok(())
}

// `{}` on f64 prints the shortest decimal string that parses back to the
// same value. Writing into a String cannot fail, hence the ignored results.

fn attitude_csv(attitude: &AttitudeSeries) -> String {
    let mut out = String::with_capacity(64 * (attitude.len() + 1));
    out.push_str("time_s,roll_deg,pitch_deg,heading_deg,heave_m\n");
    for s in attitude.samples() {
        let _ = writeln!(
            out,
            "{},{},{},{},{}",
            s.time_s,
            degrees_for_file(s.roll_rad),
            degrees_for_file(s.pitch_rad),
            // Unwrapped: the reader's unwrapping leaves it unchanged.
            degrees_for_file(s.heading_rad),
            s.heave_m
        );
    }
    out
}

fn navigation_csv(navigation: &Navigation) -> String {
    let mut out = String::with_capacity(48 * (navigation.samples().len() + 1));
    out.push_str("time_s,north_m,east_m\n");
    for s in navigation.samples() {
        let _ = writeln!(out, "{},{},{}", s.time_s, s.north_m, s.east_m);
    }
    out
}

fn beams_csv(pings: &[Ping]) -> String {
    let beams: usize = pings.iter().map(|p| p.beams.len()).sum();
    let mut out = String::with_capacity(80 * (beams + 1));
    out.push_str("ping,beam,tx_time_s,twtt_s,tx_steer_deg,rx_steer_deg,sector\n");
    for ping in pings {
        for b in &ping.beams {
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{}",
                ping.ping,
                b.beam,
                ping.tx_time_s(b),
                b.twtt_s,
                degrees_for_file(b.tx_steer_rad),
                degrees_for_file(b.rx_steer_rad),
                b.sector
            );
        }
    }
    out
}

fn svp_csv(svp: &SoundSpeedProfile) -> String {
    let mut out = String::from("depth_m,sound_speed_ms\n");
    for (d, c) in svp.depths_m().iter().zip(svp.speeds_ms()) {
        let _ = writeln!(out, "{d},{c}");
    }
    out
}
