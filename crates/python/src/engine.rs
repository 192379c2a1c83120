//! The Rust side of the bindings, free of Python: reading any input,
//! simulating, calibrating and applying, with errors as `anyhow` chains
//! worded as the CLI words them (`wobble` prints `error: {e:#}`; the Python
//! module raises `WobbleError` with the same `{e:#}` text).

use anyhow::{Context, Result, bail};
use std::path::Path;
use wobble_calibrate::{CalibrationConfig, GlobalMethod, ParameterSet, apply_calibration};
use wobble_fitness::{SelectionConfig, SurfaceKind};
use wobble_motion::{AttitudeSeries, ErrorParameters};
use wobble_sim::{SimConfig, SonarKind};
use wobble_survey::{Survey, binary, interchange};

/// The parameters `calibrate` solves unless told otherwise (the CLI's default).
pub const DEFAULT_SOLVE: &str = "latency,roll_scale,yaw_misalignment,lever_arm_x,lever_arm_y";
/// What `calibrate_site` solves by default, as `wobble calibrate --joint` on
/// a site: all nine, leaving out what the lines cannot determine.
pub const DEFAULT_SITE_SOLVE: &str = "site";

/// The patch-test errors a simulation injects (interchange §3b).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SiteErrors {
    /// Boresight roll, degrees.
    pub boresight_roll_deg: f64,
    /// Boresight pitch, degrees.
    pub boresight_pitch_deg: f64,
    /// Boresight heading, degrees.
    pub boresight_heading_deg: f64,
    /// Surface sound speed error, m/s.
    pub sss_error_m_per_s: f64,
}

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
        Some(p) => wobble_survey::interchange::read_installation_patch(p)
            .with_context(|| format!("reading installation {}", p.display()))?,
    };
    let read = wobble_formats::read_any_heads_with(path, wobble_formats::Heads::One(head), &patch)?
        .pop()
        .context("no survey read")?;
    Ok((read.survey, read.warnings))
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

/// The options of `wobble simulate`, with the CLI's defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulateOptions {
    /// Random seed.
    pub seed: u64,
    /// Number of pings.
    pub pings: usize,
    /// Injected latency, ms.
    pub latency_ms: f64,
    /// Injected roll scale.
    pub roll_scale: f64,
    /// Injected yaw misalignment, degrees.
    pub yaw_deg: f64,
    /// Injected lever-arm error x, m.
    pub lever_dx: f64,
    /// Injected lever-arm error y, m.
    pub lever_dy: f64,
    /// Beams per ping (`None`: the sonar's default).
    pub beams: Option<usize>,
    /// Nominal depth, m (`None`: the sonar's default).
    pub depth_m: Option<f64>,
    /// Seabed slope, degrees.
    pub slope_deg: f64,
    /// Seabed roughness amplitude, m.
    pub roughness_m: f64,
    /// `em2040` or `em1002`.
    pub sonar: String,
    /// Trace rays through a sound-speed profile.
    pub svp: bool,
    /// Depth noise, 1σ, as a fraction of depth.
    pub noise_fraction: f64,
    /// Patch-test errors.
    pub site_errors: SiteErrors,
}

impl Default for SimulateOptions {
    fn default() -> Self {
        Self {
            seed: 1,
            pings: 400,
            latency_ms: 10.0,
            roll_scale: 1.02,
            yaw_deg: 2.0,
            lever_dx: 0.5,
            lever_dy: 0.5,
            beams: None,
            depth_m: None,
            slope_deg: 0.0,
            roughness_m: 0.0,
            sonar: "em2040".into(),
            svp: false,
            noise_fraction: 0.0003,
            site_errors: SiteErrors::default(),
        }
    }
}

impl SimulateOptions {
    /// The simulator's configuration, built as `wobble simulate` builds it.
    pub fn config(&self) -> Result<SimConfig> {
        let sonar = match self.sonar.to_ascii_lowercase().as_str() {
            "em2040" => SonarKind::Em2040,
            "em1002" => SonarKind::Em1002,
            other => bail!("unknown sonar `{other}` (expected em2040 or em1002)"),
        };
        Ok(SimConfig {
            seed: self.seed,
            sonar,
            pings: self.pings,
            beams: self.beams,
            depth_m: self.depth_m,
            slope_deg: self.slope_deg,
            roughness_m: self.roughness_m,
            svp: self.svp,
            depth_noise_fraction: self.noise_fraction,
            errors: ErrorParameters {
                latency_s: self.latency_ms * 1e-3,
                roll_scale: self.roll_scale,
                yaw_misalignment_rad: self.yaw_deg.to_radians(),
                lever_arm_error_x_m: self.lever_dx,
                lever_arm_error_y_m: self.lever_dy,
                boresight_roll_rad: self.site_errors.boresight_roll_deg.to_radians(),
                boresight_pitch_rad: self.site_errors.boresight_pitch_deg.to_radians(),
                boresight_heading_rad: self.site_errors.boresight_heading_deg.to_radians(),
                surface_sound_speed_error_m_per_s: self.site_errors.sss_error_m_per_s,
            },
            ..SimConfig::default()
        })
    }
}

/// `wobble simulate`: simulates a line and writes it, with `truth.json`, as
/// an interchange directory. Returns (pings, soundings).
pub fn simulate(outdir: &Path, options: &SimulateOptions) -> Result<(usize, usize)> {
    let sim = wobble_sim::simulate(&options.config()?).context("simulating")?;
    interchange::write_survey_dir(outdir, &sim.survey, Some(&sim.truth))
        .with_context(|| format!("writing {}", outdir.display()))?;
    Ok((sim.survey.pings().len(), sim.survey.beam_count()))
}

/// `wobble simulate-site`: a calibration site of `lines` lines over one
/// seabed (`pattern` "reciprocal", "cross" or "star"), with the line
/// options of `options` and, when `sand_waves` is given, sand waves of
/// (amplitude m, wavelength m, crest direction degrees from north); written
/// as `wobble simulate-site` writes it. Returns the line directories.
pub fn simulate_site(
    outdir: &Path,
    options: &SimulateOptions,
    pattern: &str,
    lines: usize,
    sand_waves: Option<(f64, f64, f64)>,
) -> Result<Vec<std::path::PathBuf>> {
    let pattern = match pattern {
        "reciprocal" => wobble_sim::SitePattern::Reciprocal,
        "cross" => wobble_sim::SitePattern::Cross,
        "star" => wobble_sim::SitePattern::Star,
        other => bail!("unknown pattern `{other}` (expected reciprocal, cross or star)"),
    };
    let mut line = options.config()?;
    if let Some((amplitude_m, wavelength_m, crests_deg)) = sand_waves {
        line.sand_waves = Some((amplitude_m, wavelength_m));
        line.sand_wave_crest_direction_rad = Some(crests_deg.to_radians());
    }
    let site = wobble_sim::simulate_site(&wobble_sim::SiteConfig {
        pattern,
        lines,
        seed: options.seed,
        line,
        ..wobble_sim::SiteConfig::default()
    })
    .context("simulating the site")?;
    wobble_sim::write_site(outdir, &site)?;
    Ok((0..site.lines.len())
        .map(|i| outdir.join(wobble_sim::line_name(i)))
        .collect())
}

/// The options of `wobble calibrate` (one line), with the CLI's defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrateOptions {
    /// `de`, `ga` or `none`.
    pub method: String,
    /// Seed of the global search.
    pub seed: u64,
    /// Comma-separated parameters to solve.
    pub solve: String,
    /// `plane` or `quadric`.
    pub surface: String,
    /// Ping positions `A..B` to use.
    pub pings: Option<(usize, usize)>,
    /// Equal numbers of port and starboard beams per ping.
    pub symmetric: bool,
    /// Automatic flat-area selection.
    pub flat_area: bool,
    /// Estimate only what both halves of the line support (`--split-half`).
    pub split_half: bool,
}

impl Default for CalibrateOptions {
    fn default() -> Self {
        Self {
            method: "de".into(),
            seed: 1,
            solve: DEFAULT_SOLVE.into(),
            surface: "plane".into(),
            pings: None,
            symmetric: false,
            flat_area: false,
            split_half: false,
        }
    }
}

impl CalibrateOptions {
    /// The calibration's configuration, built as `wobble calibrate` builds it.
    pub fn config(&self) -> Result<CalibrationConfig> {
        let method: GlobalMethod = self
            .method
            .parse()
            .map_err(|e: String| anyhow::anyhow!("invalid method `{}`: {e}", self.method))?;
        let solve: ParameterSet = self
            .solve
            .parse()
            .map_err(|e: String| anyhow::anyhow!("invalid solve `{}`: {e}", self.solve))?;
        let surface = match self.surface.as_str() {
            "plane" => SurfaceKind::Plane,
            "quadric" => SurfaceKind::Quadric,
            other => bail!("invalid surface `{other}`: expected plane or quadric"),
        };
        if let Some((a, b)) = self.pings {
            if b <= a {
                bail!("invalid pings `{a}:{b}`: B must be greater than A");
            }
        }
        Ok(CalibrationConfig {
            solve,
            method,
            seed: self.seed,
            surface,
            selection: SelectionConfig {
                ping_range: self.pings,
                symmetric: self.symmetric,
                flat_area: self.flat_area.then(Default::default),
                ..SelectionConfig::default()
            },
            ..CalibrationConfig::default()
        })
    }
}

/// Calibrates one line as `wobble calibrate LINE` does and returns the
/// `calibration.json` document as JSON text (the file the CLI writes, before
/// pretty-printing). `label` names the line in the error chain.
/// With `options.split_half`, as `wobble calibrate --split-half`: only the
/// parameters both halves of the line support are estimated.
pub fn calibrate(survey: &Survey, label: &str, options: &CalibrateOptions) -> Result<String> {
    let config = options.config()?;
    let doc = if options.split_half {
        wobble_calibrate::calibrate_supported(survey, &config)
            .with_context(|| format!("calibrating {label} with the split-half check"))?
            .to_document()
    } else {
        wobble_calibrate::calibrate(survey, &config, &mut |_| {})
            .with_context(|| format!("calibrating {label}"))?
            .to_document()
    };
    serde_json::to_string(&doc).context("encoding the calibration")
}

/// Calibrates the lines of a site as `wobble calibrate L1 L2 … --joint`
/// does with the shared seabed surface (`cell_m`, `smoothing_m` as
/// `--cell-m`, `--smoothing-m`) and returns the document as JSON text,
/// with the lines' labels in `lines` (without the CLI's per-line checks).
pub fn calibrate_site(
    surveys: &[Survey],
    labels: &[String],
    options: &CalibrateOptions,
    cell_m: Option<f64>,
    smoothing_m: Option<f64>,
) -> Result<String> {
    let config = options.config()?;
    for (name, v) in [("cell_m", cell_m), ("smoothing_m", smoothing_m)] {
        if let Some(v) = v {
            if !(v.is_finite() && v > 0.0) {
                bail!("invalid {name} `{v}`: expected a positive number of metres");
            }
        }
    }
    let site = wobble_calibrate::SiteOptions {
        surface: wobble_fitness::seabed::SeabedSurfaceConfig {
            cell_m,
            ..Default::default()
        },
        smoothing_m,
        ..Default::default()
    };
    let result = wobble_calibrate::calibrate_site(surveys, &config, &site, &mut |_| {})
        .with_context(|| format!("calibrating the site {}", labels.join(", ")))?;
    let mut doc = result.to_document();
    doc.extra.insert("lines".into(), labels.to_vec().into());
    serde_json::to_string(&doc).context("encoding the calibration")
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
    let (soundings, skipped) = apply_calibration(survey, params);
    if soundings.is_empty() {
        bail!("no sounding could be corrected");
    }
    let mut c = Columns {
        skipped,
        ..Columns::default()
    };
    for s in &soundings {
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
    format!("{skipped} soundings could not be corrected (outside the attitude record or no geometric solution)")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small_line(dir: &Path, pings: usize) -> std::path::PathBuf {
        let out = dir.join("line");
        let options = SimulateOptions {
            pings,
            beams: Some(32),
            ..SimulateOptions::default()
        };
        let (p, s) = simulate(&out, &options).expect("simulate");
        assert_eq!(p, pings);
        assert!(s > 0);
        out
    }

    #[test]
    fn defaults_are_the_cli_defaults() {
        let sim = SimulateOptions::default().config().expect("config");
        assert_eq!(sim.seed, 1);
        assert_eq!(sim.pings, 400);
        assert_eq!(sim.errors.latency_s, 0.010);
        assert_eq!(sim.errors.roll_scale, 1.02);
        assert_eq!(sim.errors.yaw_misalignment_rad, 2f64.to_radians());
        assert_eq!(sim.sonar, SonarKind::Em2040);
        let cal = CalibrateOptions::default().config().expect("config");
        assert_eq!(cal, CalibrationConfig::default());
    }

    #[test]
    fn bad_options_are_refused_with_the_parsers_words() {
        let bad = |f: fn(&mut CalibrateOptions)| {
            let mut o = CalibrateOptions::default();
            f(&mut o);
            format!("{:#}", o.config().expect_err("bad option"))
        };
        assert!(bad(|o| o.method = "sa".into()).contains("unknown method `sa` (expected de, ga or none)"));
        assert!(bad(|o| o.solve = "latency,pitch".into()).contains("unknown parameter `pitch`"));
        assert!(bad(|o| o.solve = String::new()).contains("no parameter to solve"));
        assert!(bad(|o| o.surface = "cubic".into()).contains("expected plane or quadric"));
        assert!(bad(|o| o.pings = Some((5, 5))).contains("B must be greater than A"));
        let sonar = SimulateOptions {
            sonar: "em712".into(),
            ..SimulateOptions::default()
        };
        assert!(format!("{:#}", sonar.config().expect_err("bad sonar")).contains("unknown sonar `em712`"));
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
        let e = calibrate(&survey, "L", &CalibrateOptions::default()).expect_err("too short");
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
