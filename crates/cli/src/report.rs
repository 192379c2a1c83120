//! `wobble report`: shaded relief before and after, diagnostics, HTML; for
//! a calibration site (several lines, or a calibration with a shared seabed
//! surface) the site report.

use crate::input::read_survey_head;
use anyhow::{Context, Result, bail};
use clap::Args;
use std::path::PathBuf;
use wobble_calibrate::apply_calibration;
use wobble_motion::ErrorParameters;
use wobble_report::{
    GridFormat, KeyedSounding, ReportInput, ReportOptions, SiteLine, SiteReportInput, SiteReportOptions,
    SiteSurfaceSettings, write_report, write_site_report,
};
use wobble_survey::{CalibrationDocument, TruthDocument};

/// Arguments of `wobble report`.
#[derive(Args, Debug)]
pub struct ReportArgs {
    /// Input: an interchange directory, a .wbs survey, or a Kongsberg .all/.kmall or GSF file.
    /// Several inputs (the lines of a calibration site, in the order they were calibrated), or
    /// a calibration with a shared seabed surface (`calibrate --joint`), make a site report:
    /// the shared surface, the residuals about it before and after, and each line's relief.
    #[arg(required = true, num_args = 1..)]
    pub inputs: Vec<PathBuf>,
    /// calibration.json to apply.
    #[arg(long)]
    pub calibration: PathBuf,
    /// Output directory (created; only the report's own files are replaced).
    #[arg(long)]
    pub out: PathBuf,
    /// Grid cell size, metres (default: chosen from the sounding spacing).
    #[arg(long)]
    pub resolution: Option<f64>,
    /// truth.json of a simulation, for depth differences against the truth
    /// (default: INPUT/truth.json when it exists; single-line reports only).
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// Receive head of a vendor file with several (1, 2, …).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..))]
    pub head: u8,
    /// Format of the depth grids: tif (GeoTIFF, float32, the CRS in its GeoKeys) or asc (ESRI
    /// ASCII grid). Either is in the UTM zone of the survey's geodetic anchor when it has one
    /// (as `wobble grid --crs auto`), else in its local frame.
    #[arg(long, default_value = "tif")]
    pub grid_format: GridFormat,
    #[command(flatten)]
    pub installation: crate::input::InstallationArg,
}

fn keyed(survey: &wobble_survey::Survey, params: &ErrorParameters) -> Vec<KeyedSounding> {
    apply_calibration(survey, params)
        .0
        .into_iter()
        .map(|s| KeyedSounding {
            ping: s.ping,
            beam: s.beam,
            north_m: s.north_m,
            east_m: s.east_m,
            depth_m: s.depth_m,
        })
        .collect()
}

/// `wobble report`.
pub fn report(args: ReportArgs) -> Result<()> {
    let doc = CalibrationDocument::read(&args.calibration)?;
    if args.inputs.len() > 1 || doc.extra.contains_key("seabed_surface") {
        return site_report(&args, doc);
    }
    let input_path = &args.inputs[0];
    let survey = read_survey_head(input_path, args.head, &args.installation.patch()?)?;
    let params = ErrorParameters::from(doc.parameters);
    let before = keyed(&survey, &ErrorParameters::NONE);
    let after = keyed(&survey, &params);
    if after.is_empty() {
        bail!("no sounding could be corrected");
    }
    let truth_path = args.truth.clone().or_else(|| {
        let p = input_path.join("truth.json");
        p.exists().then_some(p)
    });
    let truth_depth: Option<Vec<f64>> = match &truth_path {
        Some(p) => {
            let truth = TruthDocument::read(p)?;
            let reference = keyed(&survey, &ErrorParameters::from(truth.parameters));
            let by_key: std::collections::HashMap<(u64, u32), f64> =
                reference.iter().map(|s| ((s.ping, s.beam), s.depth_m)).collect();
            // One depth per corrected sounding, in the same order.
            after.iter().map(|s| by_key.get(&(s.ping, s.beam)).copied()).collect()
        }
        None => None,
    };
    let mut input =
        ReportInput::from_survey(&survey, &before, &after, truth_depth.as_deref()).context("preparing the report")?;
    input.set_calibration(&doc);
    input.command_line = std::env::args().collect::<Vec<_>>().join(" ");
    input.title = format!("wobble report: {}", input_path.display());
    let options = ReportOptions {
        resolution_m: args.resolution,
        grid_format: args.grid_format,
        ..ReportOptions::default()
    };
    let summary =
        write_report(&args.out, &input, &options).with_context(|| format!("writing {}", args.out.display()))?;
    println!(
        "wrote {} ({} soundings, {:.2} m cells): cell std max {:.4} → {:.4} m ({:+.1} %), mean {:.4} → {:.4} m ({:+.1} %); open report.html",
        args.out.display(),
        summary.soundings,
        summary.resolution_m,
        summary.cell_std_before.max_m,
        summary.cell_std_after.max_m,
        summary.cell_std_max_change_percent,
        summary.cell_std_before.mean_m,
        summary.cell_std_after.mean_m,
        summary.cell_std_mean_change_percent
    );
    println!("grids in {}", summary.grid_crs);
    Ok(())
}

/// The site report of `wobble report L1 L2 ... --calibration site.json`.
fn site_report(args: &ReportArgs, doc: CalibrationDocument) -> Result<()> {
    if args.truth.is_some() {
        bail!(
            "--truth is for the report of one line; a site report shows the residuals about the shared seabed surface"
        );
    }
    SiteSurfaceSettings::from_calibration(&doc).with_context(|| format!("reading {}", args.calibration.display()))?;
    let installation = args.installation.patch()?;
    let mut surveys = Vec::with_capacity(args.inputs.len());
    let mut names = Vec::with_capacity(args.inputs.len());
    for path in &args.inputs {
        surveys.push(read_survey_head(path, args.head, &installation)?);
        names.push(path.display().to_string());
    }
    let input = SiteReportInput {
        title: names.join(", "),
        lines: names
            .iter()
            .zip(&surveys)
            .map(|(name, survey)| SiteLine { name, survey })
            .collect(),
        calibration: doc,
        command_line: std::env::args().collect::<Vec<_>>().join(" "),
    };
    let options = SiteReportOptions {
        line: ReportOptions {
            resolution_m: args.resolution,
            grid_format: args.grid_format,
            ..ReportOptions::default()
        },
        ..SiteReportOptions::default()
    };
    let summary =
        write_site_report(&args.out, &input, &options).with_context(|| format!("writing {}", args.out.display()))?;
    println!(
        "wrote {} (site of {} line{}, {} soundings; shared seabed surface of {} nodes, {} m cells, smoothing length {} m): RMS about the surface {:.4} → {:.4} m ({:+.1} %); open report.html",
        args.out.display(),
        summary.lines.len(),
        if summary.lines.len() == 1 { "" } else { "s" },
        summary.soundings,
        summary.nodes,
        summary.cell_m,
        summary.smoothing_m,
        summary.rms_before_m,
        summary.rms_after_m,
        summary.rms_change_percent
    );
    println!("surface grid in {}", summary.surface_grid_crs);
    if summary.lines.len() == 1 {
        println!(
            "note: on one line the surface follows the wobble too, so these residuals say little; run a reciprocal or a crossing line"
        );
    }
    for (k, l) in summary.lines.iter().enumerate() {
        println!(
            "  line {} {}: RMS {:.4} → {:.4} m ({:+.1} %)",
            k + 1,
            l.name,
            l.rms_before_m,
            l.rms_after_m,
            l.rms_change_percent
        );
    }
    Ok(())
}
