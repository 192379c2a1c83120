//! `wobble calibrate`: one line, several lines jointly, or with the split-half check.

use super::installation_values::report_installation;
use super::summary::{print_summary, progress_bar, with_progress};
use crate::input::print_warnings;
use crate::timings::StageTimes;
use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use std::borrow::Cow;
use std::path::PathBuf;
use std::time::Instant;
use wobble_app::{CalibrateOptions, CheckedJoint, JointEstimate, Surface, calibrate_line};
use wobble_calibrate::{GlobalMethod, ParameterSet, ProgressEvent, SiteCalibration};
use wobble_survey::Survey;

/// Surfaces on the command line.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum SurfaceArg {
    /// A least-squares plane (the paper).
    Plane,
    /// A bi-quadratic surface (paper §5.3).
    Quadric,
    /// One seabed surface shared by the lines of a site (--joint, lines over the same seabed).
    Seabed,
}

/// Arguments of `wobble calibrate`.
#[derive(Args, Debug)]
pub struct CalibrateArgs {
    /// Input line(s): interchange directories, .wbs surveys, or Kongsberg .all/.kmall or GSF files (several need --joint).
    #[arg(required = true, num_args = 1..)]
    pub inputs: Vec<PathBuf>,
    /// Calibrate all the given lines with one parameter vector (each keeps its own surface).
    #[arg(long)]
    pub joint: bool,
    /// Receive head of a vendor file with several: 1, 2, … or `all` (every head as a line of
    /// its own; with --joint one parameter vector for them, since they share the motion sensor).
    #[arg(long, default_value = "1", value_parser = crate::input::parse_heads)]
    pub head: wobble_formats::Heads,
    #[command(flatten)]
    pub installation: crate::input::InstallationArg,
    /// Where to write calibration.json.
    #[arg(long, default_value = "calibration.json")]
    pub out: PathBuf,
    /// Also write the corrected installation.json (lever arms and, on a site, the boresight in the
    /// mounts) here, and the calibration of what it cannot hold beside it as NAME.remaining.json.
    #[arg(long)]
    pub out_installation: Option<PathBuf>,
    /// Global search: de (differential evolution), ga (the paper's GA), none (least squares only).
    #[arg(long, default_value = "de")]
    pub method: GlobalMethod,
    /// Seed of the global search.
    #[arg(long, default_value_t = CalibrateOptions::default().seed)]
    pub seed: u64,
    /// Parameters to solve, comma-separated: latency, roll_scale, yaw_misalignment, lever_arm_x,
    /// lever_arm_y (the wobble errors) and boresight_roll, boresight_pitch, boresight_heading,
    /// surface_sound_speed (the patch test's, which need a calibration site); `site` for all nine
    /// [default: the five wobble errors; on a calibration site all nine, leaving out and naming
    /// what the lines cannot determine].
    #[arg(long)]
    pub solve: Option<ParameterSet>,
    /// Pings to use, as A:B (positions, B exclusive).
    #[arg(long, value_parser = parse_range)]
    pub pings: Option<(usize, usize)>,
    /// Surface fitted to the soundings [default: with --joint, `seabed` when the lines overlap
    /// (a plane per line otherwise); one line: `plane`].
    #[arg(long, value_enum)]
    pub surface: Option<SurfaceArg>,
    /// Seabed surface: cell size, metres [default: from the sounding density].
    #[arg(long, requires = "joint")]
    pub cell_m: Option<f64>,
    /// Seabed surface: smoothing length (the wavelength passed at half strength), metres
    /// [default: chosen from a ladder by the noise estimate].
    #[arg(long, requires = "joint")]
    pub smoothing_m: Option<f64>,
    /// Keep only beams with |across-track distance| at most this, metres.
    #[arg(long)]
    pub max_across_m: Option<f64>,
    /// Keep only beams with |rx steering| in MIN:MAX, degrees (e.g. 10:60).
    #[arg(long, value_parser = parse_angle_range)]
    pub beam_angles: Option<(f64, f64)>,
    /// Keep only areas whose fitted curvature is below the threshold (paper §5.1).
    #[arg(long)]
    pub flat_area: bool,
    /// Keep equal numbers of port and starboard beams per ping (the paper's symmetric soundings).
    #[arg(long)]
    pub symmetric: bool,
    /// Write the flat-area selection's cells (centre, soundings, curvature, roughness, kept) to this JSON file.
    #[arg(long, requires = "flat_area")]
    pub selection_report: Option<PathBuf>,
    /// Calibrate the first and second half of the pings alone and estimate only the parameters
    /// whose halves agree within 3 combined σ (the others are held at no error, named in a
    /// warning; every check is in calibration.json as `split_half`).
    #[arg(long, conflicts_with = "joint")]
    pub split_half: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Print the wall time of each stage (reading, the planes, each line alone, the shared
    /// surface's refinements...) to stderr at the end.
    #[arg(long)]
    pub timings: bool,
}

fn parse_angle_range(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s
        .split_once(':')
        .ok_or_else(|| format!("`{s}`: expected MIN:MAX in degrees"))?;
    let a: f64 = a
        .trim()
        .parse()
        .map_err(|_| format!("`{a}` is not an angle in degrees"))?;
    let b: f64 = b
        .trim()
        .parse()
        .map_err(|_| format!("`{b}` is not an angle in degrees"))?;
    if !(0.0 <= a && a < b && b <= 90.0) {
        return Err(format!("`{s}`: need 0 ≤ MIN < MAX ≤ 90"));
    }
    Ok((a, b))
}

fn parse_range(s: &str) -> Result<(usize, usize), String> {
    let (a, b) = s.split_once(':').ok_or_else(|| format!("`{s}`: expected A:B"))?;
    let a: usize = a.trim().parse().map_err(|_| format!("`{a}` is not a ping position"))?;
    let b: usize = b.trim().parse().map_err(|_| format!("`{b}` is not a ping position"))?;
    if b <= a {
        return Err(format!("`{s}`: B must be greater than A"));
    }
    Ok((a, b))
}

impl From<SurfaceArg> for Surface {
    fn from(surface: SurfaceArg) -> Self {
        match surface {
            SurfaceArg::Plane => Surface::Plane,
            SurfaceArg::Quadric => Surface::Quadric,
            SurfaceArg::Seabed => Surface::Seabed,
        }
    }
}

impl CalibrateArgs {
    /// The calibration's options.
    fn options(&self) -> CalibrateOptions {
        CalibrateOptions {
            method: self.method,
            seed: self.seed,
            solve: self.solve,
            surface: self.surface.map(Surface::from),
            pings: self.pings,
            max_across_m: self.max_across_m,
            beam_angles: self.beam_angles,
            flat_area: self.flat_area,
            symmetric: self.symmetric,
            split_half: self.split_half,
            cell_m: self.cell_m,
            smoothing_m: self.smoothing_m,
        }
    }
}

/// `wobble calibrate`.
pub fn calibrate(args: CalibrateArgs) -> Result<()> {
    let start = Instant::now();
    if args.inputs.len() > 1 && !args.joint {
        bail!(
            "{} lines given: add --joint to calibrate them together, or use `wobble batch` to calibrate each alone",
            args.inputs.len()
        );
    }
    if args.joint {
        // Before reading: the reader's large buffers then go back too.
        crate::memory::map_large_blocks_alone();
    }
    let installation = args.installation.patch()?;
    // Vendor files in the local frame of the first, so that lines over one
    // seabed overlap.
    let mut lines: Vec<(String, Survey)> = wobble_app::read_inputs(&args.inputs, args.head, &installation)?
        .into_iter()
        .map(|r| {
            print_warnings(&r.warnings);
            (r.name, r.survey)
        })
        .collect();
    if lines.len() > 1 && !args.joint {
        bail!(
            "{} has {} receive heads: add --joint to calibrate them together (they share the motion sensor), or choose one with --head",
            args.inputs[0].display(),
            lines.len()
        );
    }
    let options = args.options();
    let config = options.config()?;
    if let Some(path) = &args.selection_report {
        if let Some(report) = wobble_app::write_selection_report(&lines[0].1, &config.selection, path)? {
            println!(
                "flat-area selection: kept {} of {} soundings in {} of {} cells of {:.1} m (details in {})",
                report.soundings_kept,
                report.soundings_before,
                report.cells.iter().filter(|c| c.kept).count(),
                report.cells.len(),
                report.cell_size_m,
                path.display()
            );
        }
    }
    if matches!(args.surface, Some(SurfaceArg::Seabed)) && !args.joint {
        bail!(
            "--surface seabed needs several lines over the same seabed and --joint: on one straight line the \
             wobble is itself a smooth field along the track, and a surface free enough to follow relief follows it too"
        );
    }
    if args.joint {
        return calibrate_jointly(&args, lines, &options, start);
    }
    let (name, survey) = lines.pop().context("no line read")?;
    let recorded_installation = survey.installation().clone();
    let line = if args.split_half {
        if !args.quiet {
            eprintln!("split-half check: calibrating each half of the line alone, then only what they agree on");
        }
        calibrate_line(Cow::Owned(survey), &name, &options, &mut |_| {})?
    } else {
        with_progress(args.quiet, |sink| {
            calibrate_line(Cow::Owned(survey), &name, &options, sink)
        })?
    };
    let (cal, supported) = (&line.calibration, &line.supported);
    line.to_document()
        .write(&args.out)
        .with_context(|| format!("writing {}", args.out.display()))?;
    print_summary(cal, None, start.elapsed().as_secs_f64());
    report_installation(cal, &recorded_installation, args.out_installation.as_deref())?;
    match supported {
        Some(s) => {
            for h in &s.checks {
                print_split_half(h);
            }
            for w in s.warnings() {
                println!("warning: {w}");
            }
        }
        None => println!(
            "note: the ± 1σ hold if the residuals about the surface are independent noise; on a real line, \
             --split-half checks them against the halves of the line"
        ),
    }
    if let Some(bytes) = crate::memory::peak_resident_bytes() {
        println!(
            "peak resident memory {:.1} MiB ({:.0} B per sounding used)",
            bytes as f64 / (1024.0 * 1024.0),
            bytes as f64 / cal.soundings_used.max(1) as f64
        );
    }
    println!("wrote {}", args.out.display());
    Ok(())
}

/// The split-half table of one check.
fn print_split_half(h: &wobble_calibrate::SplitHalf) {
    println!(
        "split-half check (pings {}:{} against {}:{}):",
        h.first_pings.0, h.first_pings.1, h.second_pings.0, h.second_pings.1
    );
    println!(
        "{:<18} {:>12} {:>12} {:>12} {:>12} {:>7}  unit",
        "parameter", "first", "second", "difference", "combined σ", "z"
    );
    for c in &h.comparisons {
        let p = c.parameter;
        println!(
            "{:<18} {:>12.6} {:>12.6} {:>12.6} {:>12.6} {:>7.1}  {}",
            p.cli_name(),
            p.to_display(c.first),
            p.to_display(c.second),
            p.to_display(c.difference),
            p.to_display(c.combined_sigma),
            c.z,
            p.display_unit()
        );
    }
}

/// `--joint`: the lines with one parameter vector (`wobble_app::calibrate_joint`:
/// on one shared seabed surface when they overlap), then each alone.
fn calibrate_jointly(
    args: &CalibrateArgs,
    lines: Vec<(String, Survey)>,
    options: &CalibrateOptions,
    start: Instant,
) -> Result<()> {
    let line_count = lines.len();
    let site = wobble_app::uses_site_surface(line_count, options);
    if site {
        if let Some(c) = args.cell_m {
            if !(c.is_finite() && c > 0.0) {
                bail!("--cell-m must be a positive number of metres");
            }
        }
    }
    let bar = progress_bar(args.quiet);
    bar.set_message(if site {
        "site calibration: a plane per line first"
    } else {
        "joint calibration"
    });
    let mut times = StageTimes::new(start);
    let mut on_progress = |e| match e {
        ProgressEvent::Global { generation, of, .. } => {
            bar.set_length(of as u64);
            bar.set_position(generation as u64);
        }
        ProgressEvent::Refine { iteration, rms_m } => {
            if site {
                bar.set_message(format!("refining (iteration {iteration}), RMS {rms_m:.5} m"));
            }
        }
        ProgressEvent::Stage(stage) => {
            times.begin(stage);
            bar.set_message(stage.describe());
        }
    };
    let result = wobble_app::calibrate_joint_releasing(
        lines,
        options,
        &mut on_progress,
        &mut crate::memory::release_free_memory,
    );
    bar.finish_and_clear();
    times.begin_named("printing and writing the document");
    let run = result?;
    if let Some(note) = run.fallback_note() {
        println!("note: {note}");
    }
    let cal = run.estimate.calibration();
    match &run.estimate {
        JointEstimate::Site(site) => {
            let s = &site.surface;
            println!(
                "site estimate over {line_count} lines with one shared seabed surface ({} nodes, cell {} m, smoothing length {} m, relief {:.3} m RMS):",
                s.nodes, s.cell_m, s.smoothing_m, s.relief_m
            );
            print_summary(cal, None, start.elapsed().as_secs_f64());
            print_site(site, &run.estimate, &run.names);
        }
        JointEstimate::Planes(_) => {
            println!("joint estimate over {line_count} lines:");
            print_summary(cal, None, start.elapsed().as_secs_f64());
        }
    }
    report_installation(cal, run.recorded_installation(), args.out_installation.as_deref())?;
    let checked = run.check_lines();
    print_per_line(&checked);
    checked
        .to_document()
        .write(&args.out)
        .with_context(|| format!("writing {}", args.out.display()))?;
    println!("wrote {}", args.out.display());
    if args.timings {
        times.print();
    }
    Ok(())
}

/// What a site calibration adds to the summary: what the lines determine,
/// the planes stage against the site estimate, and each line's overlap and
/// offset.
fn print_site(site: &SiteCalibration, estimate: &JointEstimate, names: &[String]) {
    let o = &site.observability;
    if let Some(w) = &o.weakest {
        println!("observability: {w}");
    }
    for c in &o.correlated {
        println!(
            "observability: {} and {} are correlated {:+.3}",
            c.a.cli_name(),
            c.b.cli_name(),
            c.correlation
        );
    }
    println!("\na plane per line (what the seabed's relief does to it):");
    println!(
        "{:<18} {:>14} {:>12} {:>16} {:>5}",
        "parameter", "planes", "± 1σ", "minus site (σ)", "unit"
    );
    for c in estimate.planes_comparison() {
        let p = c.parameter;
        println!(
            "{:<18} {:>14.6} {:>12} {:>16} {:>5}",
            p.cli_name(),
            p.to_display(c.planes),
            c.planes_sigma
                .map_or("n/a".into(), |v| format!("{:.6}", p.to_display(v))),
            c.minus_site_sigmas.map_or("n/a".into(), |z| format!("{z:+.1}")),
            p.display_unit()
        );
    }
    let s = &site.surface;
    println!("\nlines:");
    println!("{:<40} {:>10} {:>14} {:>10}", "line", "overlap", "offset m", "± 1σ m");
    for (l, name) in names.iter().enumerate() {
        println!(
            "{:<40} {:>9.0}% {:>14.4} {:>10.4}",
            name,
            100.0 * s.line_overlap[l],
            s.line_offsets_m[l],
            s.line_offsets_sigma_m[l]
        );
    }
    println!("(offsets: each line's vertical offset against the first, for tide and draft differences)");
}

/// Prints each line's own calibration and the inconsistencies (the
/// document records them).
fn print_per_line(joint: &CheckedJoint) {
    println!(
        "\nper line (alone{}):",
        if matches!(joint.estimate, JointEstimate::Site(_)) {
            ", each with its own plane: over relief these carry the relief's bias"
        } else {
            ""
        }
    );
    println!(
        "{:<40} {:>11} {:>11} {:>10} {:>9} {:>9}",
        "line", "latency ms", "roll scale", "yaw deg", "x m", "y m"
    );
    for (name, r) in joint.names.iter().zip(&joint.checks.per_line) {
        match r {
            Ok(c) => {
                let p = c.parameters;
                println!(
                    "{:<40} {:>11.4} {:>11.6} {:>10.4} {:>9.4} {:>9.4}",
                    name,
                    p.latency_s * 1e3,
                    p.roll_scale,
                    p.yaw_misalignment_rad.to_degrees(),
                    p.lever_arm_error_x_m,
                    p.lever_arm_error_y_m
                );
            }
            Err(e) => println!("{name:<40} cannot be calibrated alone: {e}"),
        }
    }
    for (line, p, z) in &joint.checks.inconsistent {
        let name = &joint.names[*line];
        println!(
            "warning: {name}: {} differs from the joint estimate by {z:+.1} σ",
            p.cli_name()
        );
    }
}
