//! The Rust side of the bindings, free of Python: the application layer's
//! runs (`wobble_app`, shared with the CLI) with their results as the
//! module returns them, pickling of surveys, and errors as `anyhow` chains
//! worded as the CLI words them (`wobble` prints `error: {e:#}`; the Python
//! module raises `WobbleError` with the same `{e:#}` text).

use anyhow::{Context, Result};
use std::borrow::Cow;
use std::path::{Path, PathBuf};
use wobble_app::{CalibrateOptions, Heads, InstallationValues, LineOptions, ReadLine, SiteSimulationOptions};
use wobble_calibrate::Calibration;
use wobble_motion::{AttitudeSeries, ErrorParameters};
use wobble_survey::{Installation, InstallationPatch, Survey, binary};

/// Reads an interchange directory, a binary (`.wbs`) survey, or a Kongsberg
/// `.all` / `.kmall` or GSF file, exactly as `wobble calibrate` does (both
/// use `wobble_formats::read_any`). The conversion's warnings (which the CLI
/// prints to stderr) are returned as `"PATH: warning"` strings.
/// `head` is the RX head (1-based) of a vendor file with several;
/// `installation` an `installation.json` whose keys override or complete
/// the input's installation (`--installation FILE.json`).
pub fn read_survey_head(path: &Path, head: u8, installation: Option<&Path>) -> Result<(Survey, Vec<String>)> {
    let patch = match installation {
        None => wobble_survey::InstallationPatch::default(),
        Some(p) => wobble_app::read_installation(p)?,
    };
    Ok(wobble_app::read_line(path, head, &patch)?)
}

/// A survey as bytes (the `.wbs` encoding), for pickling.
pub fn encode_survey(survey: &Survey) -> Result<Vec<u8>> {
    binary::encode(survey).context("encoding the survey")
}

/// A survey from [`encode_survey`]'s bytes, re-validated as a `.wbs` file is.
pub fn decode_survey(bytes: &[u8]) -> Result<Survey> {
    let survey: Survey = binary::decode(bytes).context("decoding a pickled survey")?;
    let (installation, attitude, navigation, pings, svp) = survey.into_parts();
    let attitude = AttitudeSeries::new(attitude.samples().collect()).context("decoding a pickled survey")?;
    Survey::new(installation, attitude, navigation, pings, svp).context("decoding a pickled survey")
}

/// First transmit and last receive time of any beam, s (`None` without beams).
pub fn time_span(survey: &Survey) -> Option<(f64, f64)> {
    let beams = survey.pings().iter().flat_map(|p| p.beams.iter().map(move |b| (p, b)));
    let (lo, hi) = beams.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (p, b)| {
        (lo.min(p.tx_time_s(b)), hi.max(p.rx_time_s(b)))
    });
    (lo <= hi).then_some((lo, hi))
}

/// `wobble simulate`: simulates a line and writes it, with `truth.json`, as
/// an interchange directory. Returns the warnings of reading the input its
/// installation was taken from.
pub fn simulate(outdir: &Path, options: &LineOptions) -> Result<Vec<String>> {
    let line = options.config()?;
    line.simulate(outdir)?;
    Ok(line.warnings)
}

/// `wobble simulate-site`: a calibration site over one seabed, written as
/// `wobble simulate-site` writes it. Returns the line directories and the
/// warnings of reading the input its installation was taken from.
pub fn simulate_site(outdir: &Path, options: &SiteSimulationOptions) -> Result<(Vec<PathBuf>, Vec<String>)> {
    let run = options.config()?;
    let site = run.simulate(outdir)?;
    Ok((wobble_app::line_dirs(outdir, &site), run.warnings))
}

/// The further outputs of a calibration, as the CLI's
/// `--out-installation` and `--selection-report`.
#[derive(Debug, Clone, Default)]
pub struct Outputs {
    /// Where to write the corrected installation.json, with the remaining
    /// calibration beside it (`NAME.remaining.json`).
    pub out_installation: Option<PathBuf>,
    /// Where to write the flat-area selection's cells (of the first line).
    pub selection_report: Option<PathBuf>,
}

impl Outputs {
    /// The selection report of `survey`, before calibrating.
    fn write_selection_report(&self, survey: &Survey, options: &CalibrateOptions) -> Result<()> {
        if let Some(path) = &self.selection_report {
            wobble_app::write_selection_report(survey, &options.config()?.selection, path)?;
        }
        Ok(())
    }

    /// The corrected installation `calibration` implies for `installation`.
    fn write_installation(&self, calibration: &Calibration, installation: &Installation) -> Result<()> {
        if let Some(path) = &self.out_installation {
            InstallationValues::new(calibration, installation).write(path)?;
        }
        Ok(())
    }
}

/// Reads the chosen receive heads of an input in the local frame kept in
/// `origin_deg` (see `wobble_app::read_heads_in`): every vendor file of one
/// call lands in the frame of the first, as on the CLI.
pub fn read_heads(
    path: &Path,
    heads: Heads,
    installation: &InstallationPatch,
    origin_deg: &mut Option<(f64, f64)>,
) -> Result<Vec<ReadLine>> {
    Ok(wobble_app::read_heads_in(path, heads, installation, origin_deg)?)
}

/// Calibrates one line as `wobble calibrate LINE` does and returns the
/// `calibration.json` document as JSON text (the file the CLI writes, before
/// pretty-printing). `label` names the line in the error chain.
/// With `options.split_half`, as `wobble calibrate --split-half`: only the
/// parameters both halves of the line support are estimated.
pub fn calibrate(survey: &Survey, label: &str, options: &CalibrateOptions, outputs: &Outputs) -> Result<String> {
    outputs.write_selection_report(survey, options)?;
    let line = wobble_app::calibrate_line(Cow::Borrowed(survey), label, options, &mut |_| {})?;
    outputs.write_installation(&line.calibration, survey.installation())?;
    serde_json::to_string(&line.to_document()).context("encoding the calibration")
}

/// Calibrates `lines` (name, survey) jointly as `wobble calibrate L1 L2 …
/// --joint` does (`wobble_app::calibrate_joint`, then each line alone) and
/// returns the document as JSON text, and the note the CLI prints when the
/// lines did not overlap and a plane per line was used instead.
pub fn calibrate_site(
    lines: Vec<(String, Survey)>,
    options: &CalibrateOptions,
    outputs: &Outputs,
) -> Result<(String, Option<String>)> {
    if let Some((_, first)) = lines.first() {
        outputs.write_selection_report(first, options)?;
    }
    let run = wobble_app::calibrate_joint(lines, options, &mut |_| {})?;
    outputs.write_installation(run.estimate.calibration(), run.recorded_installation())?;
    let note = run.fallback_note();
    let checked = run.check_lines();
    let json = serde_json::to_string(&checked.to_document()).context("encoding the calibration")?;
    Ok((json, note))
}

/// Corrected soundings as columns.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Columns {
    /// Ping numbers.
    pub ping: Vec<u64>,
    /// Beam numbers.
    pub beam: Vec<u32>,
    /// North, m.
    pub north_m: Vec<f64>,
    /// East, m.
    pub east_m: Vec<f64>,
    /// Depth below the static waterline, m.
    pub depth_m: Vec<f64>,
    /// Soundings that could not be corrected.
    pub skipped: usize,
}

/// `wobble apply`: every sounding georeferenced with `params` applied.
/// Fails, as the CLI does, when no sounding could be corrected.
pub fn apply(survey: &Survey, params: &ErrorParameters) -> Result<Columns> {
    let corrected = wobble_app::corrected_soundings(survey, params)?;
    let mut c = Columns {
        skipped: corrected.skipped,
        ..Columns::default()
    };
    for s in &corrected.soundings {
        c.ping.push(s.ping);
        c.beam.push(s.beam);
        c.north_m.push(s.north_m);
        c.east_m.push(s.east_m);
        c.depth_m.push(s.depth_m);
    }
    Ok(c)
}

/// The CLI's warning for soundings `apply` left out.
pub fn skipped_warning(skipped: usize) -> String {
    wobble_app::skipped_warning(skipped)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small_line(dir: &Path, pings: usize) -> std::path::PathBuf {
        let out = dir.join("line");
        let options = LineOptions {
            pings,
            beams: Some(32),
            ..LineOptions::default()
        };
        let warnings = simulate(&out, &options).expect("simulate");
        assert!(warnings.is_empty());
        out
    }

    #[test]
    fn inputs_are_read_or_refused_as_the_cli_does() {
        let tmp = tempfile::tempdir().expect("tempdir");
        let missing = tmp.path().join("nope");
        let e = read_survey_head(&missing, 1, None).expect_err("missing");
        assert_eq!(
            format!("{e:#}"),
            format!("{}: no such file or directory", missing.display())
        );
        let e = read_survey_head(tmp.path(), 1, None).expect_err("empty dir");
        assert!(format!("{e:#}").ends_with("a directory without beams.csv is not an interchange survey"));
        let line = small_line(tmp.path(), 20);
        let (survey, warnings) = read_survey_head(&line, 1, None).expect("read");
        assert!(warnings.is_empty());
        assert_eq!(survey.pings().len(), 20);
        let (t0, t1) = time_span(&survey).expect("span");
        assert!(t1 > t0 && t0 > 1.6e9);
        let bytes = encode_survey(&survey).expect("encode");
        assert_eq!(decode_survey(&bytes).expect("decode"), survey);
        let e = decode_survey(b"garbage").expect_err("garbage");
        assert!(format!("{e:#}").starts_with("decoding a pickled survey: "));
    }

    #[test]
    fn too_short_a_line_is_refused_with_the_cli_chain() {
        let tmp = tempfile::tempdir().expect("tempdir");
        let line = small_line(tmp.path(), 20);
        let (survey, _) = read_survey_head(&line, 1, None).expect("read");
        let e = calibrate(&survey, "L", &CalibrateOptions::default(), &Outputs::default()).expect_err("too short");
        assert!(
            format!("{e:#}").starts_with("calibrating L: cannot calibrate: "),
            "{e:#}"
        );
        let cols = apply(&survey, &ErrorParameters::NONE).expect("apply");
        assert_eq!(cols.ping.len() + cols.skipped, survey.beam_count());
        assert_eq!(cols.ping.len(), cols.depth_m.len());
        assert!(cols.depth_m.iter().all(|d| (d - 20.0).abs() < 5.0));
    }
}
