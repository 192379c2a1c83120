//! The subcommands.

use crate::input::{read_heads, read_survey, read_survey_head};
use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;
use wobble_calibrate::{
    Calibration, CalibrationConfig, GlobalMethod, Parameter, ParameterSet, ProgressEvent, apply_calibration,
    calibrate_owned as run_calibration,
};
use wobble_fitness::{SelectionConfig, SurfaceKind};
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, SonarKind, simulate as run_simulation};
use wobble_survey::InstallationPatch;
use wobble_survey::{CalibrationDocument, interchange};

/// Sonar kinds on the command line.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum SonarArg {
    /// EM2040-like: 256 beams over ±65°, 3 sectors, 8 Hz, ~20 m.
    Em2040,
    /// EM1002-like: 111 beams, 1 Hz, ~180 m.
    Em1002,
}

/// Arguments of `wobble simulate`.
#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct SimulateArgs {
    /// Output interchange directory (created; existing survey files are replaced).
    pub outdir: PathBuf,
    /// Random seed (same seed, same survey).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Injected latency, milliseconds (attitude late by this much).
    #[arg(long, default_value_t = 10.0)]
    pub latency_ms: f64,
    /// Injected roll scale (recorded roll = scale × true roll).
    #[arg(long, default_value_t = 1.02)]
    pub roll_scale: f64,
    /// Injected yaw misalignment of the motion sensor, degrees.
    #[arg(long, default_value_t = 2.0)]
    pub yaw_deg: f64,
    /// Injected lever-arm error along x (forward), metres.
    #[arg(long, default_value_t = 0.5)]
    pub lever_dx: f64,
    /// Injected lever-arm error along y (starboard), metres.
    #[arg(long, default_value_t = 0.5)]
    pub lever_dy: f64,
    /// Number of pings.
    #[arg(long, default_value_t = 400)]
    pub pings: usize,
    /// Beams per ping (default: 256 for em2040, 111 for em1002).
    #[arg(long)]
    pub beams: Option<usize>,
    /// Nominal depth, metres (default: 20 for em2040, 180 for em1002).
    #[arg(long)]
    pub depth_m: Option<f64>,
    /// Seabed slope, degrees.
    #[arg(long, default_value_t = 0.0)]
    pub slope_deg: f64,
    /// Random seabed roughness amplitude, metres.
    #[arg(long, default_value_t = 0.0)]
    pub roughness_m: f64,
    /// Sonar to imitate.
    #[arg(long, value_enum, default_value_t = SonarArg::Em2040)]
    pub sonar: SonarArg,
    /// Trace rays through a sound-speed profile (writes svp.csv).
    #[arg(long)]
    pub svp: bool,
    /// Depth noise, 1σ, as a fraction of depth.
    #[arg(long, default_value_t = 0.0003)]
    pub noise_fraction: f64,
    /// Line direction, degrees clockwise from north.
    #[arg(long, default_value_t = 30.0)]
    pub heading_deg: f64,
    /// Speed over ground, metres per second.
    #[arg(long, default_value_t = 4.0)]
    pub speed_ms: f64,
    /// Multiplies every motion amplitude (1: roll 3–4°, pitch 1–2°, heave 0.2–0.4 m).
    #[arg(long, default_value_t = 1.0)]
    pub motion_scale: f64,
    /// Take the true installation (lever arms, mount angles, water line, sound speed) from this
    /// input instead of the sonar's: an interchange directory, a .wbs survey, or a Kongsberg
    /// .all/.kmall or GSF file (RX head --head). The simulated rays start at the interchange midpoint.
    #[arg(long)]
    pub installation_from: Option<PathBuf>,
    /// With --installation-from: the receive head whose installation is taken (1, 2, …).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..), requires = "installation_from")]
    pub head: u8,
    #[command(flatten)]
    pub installation: crate::input::InstallationArg,
    /// Beams steered more than this many degrees from their array's broadside are not formed
    /// (about 75 for a receive head tilted to one side; 90 forms the whole fan).
    #[arg(long, default_value_t = 90.0)]
    pub max_steer_deg: f64,
}

impl SimulateArgs {
    fn config(&self) -> SimConfig {
        SimConfig {
            seed: self.seed,
            sonar: match self.sonar {
                SonarArg::Em2040 => SonarKind::Em2040,
                SonarArg::Em1002 => SonarKind::Em1002,
            },
            pings: self.pings,
            beams: self.beams,
            depth_m: self.depth_m,
            slope_deg: self.slope_deg,
            roughness_m: self.roughness_m,
            svp: self.svp,
            depth_noise_fraction: self.noise_fraction,
            heading_deg: self.heading_deg,
            speed_ms: self.speed_ms,
            motion_scale: self.motion_scale,
            max_steer_deg: self.max_steer_deg,
            errors: ErrorParameters {
                latency_s: self.latency_ms * 1e-3,
                roll_scale: self.roll_scale,
                yaw_misalignment_rad: self.yaw_deg.to_radians(),
                lever_arm_error_x_m: self.lever_dx,
                lever_arm_error_y_m: self.lever_dy,
            },
            ..SimConfig::default()
        }
    }
}

/// `wobble simulate`.
pub fn simulate(args: SimulateArgs) -> Result<()> {
    let mut config = args.config();
    if let Some(path) = &args.installation_from {
        let survey = read_survey_head(path, args.head, &args.installation.patch()?)
            .with_context(|| format!("taking the installation from {}", path.display()))?;
        config.installation = Some(wobble_survey::Installation {
            ray_origin: wobble_survey::RayOrigin::Midpoint,
            ..survey.installation().clone()
        });
    }
    let sim = run_simulation(&config).context("simulating")?;
    interchange::write_survey_dir(&args.outdir, &sim.survey, Some(&sim.truth))
        .with_context(|| format!("writing {}", args.outdir.display()))?;
    println!(
        "wrote {} ({} pings, {} soundings, truth.json with the injected errors)",
        args.outdir.display(),
        sim.survey.pings().len(),
        sim.survey.beam_count()
    );
    Ok(())
}

/// Surfaces on the command line.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum SurfaceArg {
    /// A least-squares plane (the paper).
    Plane,
    /// A bi-quadratic surface (paper §5.3).
    Quadric,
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
    /// Global search: de (differential evolution), ga (the paper's GA), none (least squares only).
    #[arg(long, default_value = "de")]
    pub method: GlobalMethod,
    /// Seed of the global search.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Parameters to solve, comma-separated: latency,roll_scale,yaw_misalignment,lever_arm_x,lever_arm_y.
    #[arg(long, default_value = "latency,roll_scale,yaw_misalignment,lever_arm_x,lever_arm_y")]
    pub solve: ParameterSet,
    /// Pings to use, as A:B (positions, B exclusive).
    #[arg(long, value_parser = parse_range)]
    pub pings: Option<(usize, usize)>,
    /// Surface fitted to the soundings.
    #[arg(long, value_enum, default_value_t = SurfaceArg::Plane)]
    pub surface: SurfaceArg,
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

fn progress_bar(quiet: bool) -> ProgressBar {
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

/// Calibrates `survey`, which is dropped once it is prepared (see
/// [`wobble_calibrate::calibrate_owned`]).
fn run_with_progress(survey: wobble_survey::Survey, config: &CalibrationConfig, quiet: bool) -> Result<Calibration> {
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
    };
    let result = run_calibration(survey, config, &mut sink);
    bar.finish_and_clear();
    Ok(result?)
}

fn print_summary(cal: &Calibration, truth: Option<&ErrorParameters>, seconds: f64) {
    let values = cal.parameters.to_array();
    let truth_values = truth.map(|t| t.to_array());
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
    for p in Parameter::ALL {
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

/// `wobble calibrate`.
pub fn calibrate(args: CalibrateArgs) -> Result<()> {
    let start = Instant::now();
    if args.inputs.len() > 1 && !args.joint {
        bail!(
            "{} lines given: add --joint to calibrate them together, or use `wobble batch` to calibrate each alone",
            args.inputs.len()
        );
    }
    let installation = args.installation.patch()?;
    let mut lines = Vec::new();
    for path in &args.inputs {
        lines.extend(read_heads(path, args.head, &installation)?);
    }
    if lines.len() > 1 && !args.joint {
        bail!(
            "{} has {} receive heads: add --joint to calibrate them together (they share the motion sensor), or choose one with --head",
            args.inputs[0].display(),
            lines.len()
        );
    }
    let config = CalibrationConfig {
        solve: args.solve,
        method: args.method,
        seed: args.seed,
        surface: match args.surface {
            SurfaceArg::Plane => SurfaceKind::Plane,
            SurfaceArg::Quadric => SurfaceKind::Quadric,
        },
        selection: SelectionConfig {
            ping_range: args.pings,
            symmetric: args.symmetric,
            max_across_track_m: args.max_across_m,
            min_abs_beam_angle_deg: args.beam_angles.map_or(0.0, |r| r.0),
            max_abs_beam_angle_deg: args.beam_angles.map_or(90.0, |r| r.1),
            flat_area: args.flat_area.then(Default::default),
            ..SelectionConfig::default()
        },
        ..CalibrationConfig::default()
    };
    if let Some(path) = &args.selection_report {
        let (_, report) = wobble_fitness::select_soundings(&lines[0].1, &config.selection);
        if let Some(report) = report {
            let text = serde_json::to_string_pretty(&report)?;
            interchange::write_atomically(path, text.as_bytes())
                .with_context(|| format!("writing {}", path.display()))?;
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
    if args.joint {
        return calibrate_joint_lines(&args, lines, &config, start);
    }
    let (name, survey) = lines.pop().context("no line read")?;
    let (cal, supported) = if args.split_half {
        if !args.quiet {
            eprintln!("split-half check: calibrating each half of the line alone, then only what they agree on");
        }
        let supported = wobble_calibrate::calibrate_supported(&survey, &config)
            .with_context(|| format!("calibrating {name} with the split-half check"))?;
        (supported.calibration.clone(), Some(supported))
    } else {
        let cal = run_with_progress(survey, &config, args.quiet).with_context(|| format!("calibrating {name}"))?;
        (cal, None)
    };
    let doc = match &supported {
        Some(s) => s.to_document(),
        None => cal.to_document(),
    };
    doc.write(&args.out)
        .with_context(|| format!("writing {}", args.out.display()))?;
    print_summary(&cal, None, start.elapsed().as_secs_f64());
    match &supported {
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

fn calibrate_joint_lines(
    args: &CalibrateArgs,
    lines: Vec<(String, wobble_survey::Survey)>,
    config: &CalibrationConfig,
    start: Instant,
) -> Result<()> {
    let (names, surveys): (Vec<String>, Vec<wobble_survey::Survey>) = lines.into_iter().unzip();
    let bar = progress_bar(args.quiet);
    bar.set_message("joint calibration");
    let joint = wobble_calibrate::calibrate_joint(&surveys, config, &mut |e| {
        if let ProgressEvent::Global { generation, of, .. } = e {
            bar.set_length(of as u64);
            bar.set_position(generation as u64);
        }
    })
    .context("joint calibration")?;
    bar.finish_and_clear();
    println!("joint estimate over {} lines:", surveys.len());
    print_summary(&joint.joint, None, start.elapsed().as_secs_f64());
    println!("\nper line (alone):");
    println!(
        "{:<40} {:>11} {:>11} {:>10} {:>9} {:>9}",
        "line", "latency ms", "roll scale", "yaw deg", "x m", "y m"
    );
    let mut per_line = Vec::new();
    for (name, r) in names.iter().zip(&joint.per_line) {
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
                per_line.push(serde_json::json!({"line": name.clone(), "calibration": c.to_document()}));
            }
            Err(e) => {
                println!("{name:<40} cannot be calibrated alone: {e}");
                per_line.push(serde_json::json!({"line": name.clone(), "error": e}));
            }
        }
    }
    let mut inconsistent = Vec::new();
    for (line, p, z) in &joint.inconsistent {
        let name = &names[*line];
        println!(
            "warning: {name}: {} differs from the joint estimate by {z:+.1} σ",
            p.cli_name()
        );
        inconsistent.push(serde_json::json!({"line": name, "parameter": p.file_key(), "sigma": z}));
    }
    let mut doc = joint.joint.to_document();
    doc.extra.insert("lines".into(), names.clone().into());
    doc.extra.insert("per_line".into(), per_line.into());
    doc.extra.insert("inconsistent".into(), inconsistent.into());
    doc.write(&args.out)
        .with_context(|| format!("writing {}", args.out.display()))?;
    println!("wrote {}", args.out.display());
    Ok(())
}

/// Output formats of `wobble apply`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum SoundingFormat {
    /// CSV with header: ping,beam,north_m,east_m,depth_m.
    Csv,
    /// ASCII XYZ: east north depth, space separated (GIS x = east, y = north).
    Xyz,
}

/// Arguments of `wobble apply`.
#[derive(Args, Debug)]
pub struct ApplyArgs {
    /// Input: an interchange directory, a .wbs survey, or a Kongsberg .all/.kmall or GSF file.
    pub input: PathBuf,
    /// calibration.json to apply.
    #[arg(long)]
    pub calibration: PathBuf,
    /// Output file of corrected soundings.
    #[arg(long)]
    pub out: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value_t = SoundingFormat::Csv)]
    pub format: SoundingFormat,
    /// Receive head of a vendor file with several (1, 2, …).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..))]
    pub head: u8,
    #[command(flatten)]
    pub installation: crate::input::InstallationArg,
}

/// `wobble apply`.
pub fn apply(args: ApplyArgs) -> Result<()> {
    let survey = read_survey_head(&args.input, args.head, &args.installation.patch()?)?;
    let doc = CalibrationDocument::read(&args.calibration)?;
    let params = ErrorParameters::from(doc.parameters);
    let (soundings, skipped) = apply_calibration(&survey, &params);
    if soundings.is_empty() {
        bail!("no sounding could be corrected");
    }
    let mut text = String::with_capacity(soundings.len() * 48);
    match args.format {
        SoundingFormat::Csv => {
            text.push_str("ping,beam,north_m,east_m,depth_m\n");
            for s in &soundings {
                text.push_str(&format!(
                    "{},{},{:.4},{:.4},{:.4}\n",
                    s.ping, s.beam, s.north_m, s.east_m, s.depth_m
                ));
            }
        }
        SoundingFormat::Xyz => {
            for s in &soundings {
                text.push_str(&format!("{:.4} {:.4} {:.4}\n", s.east_m, s.north_m, s.depth_m));
            }
        }
    }
    interchange::write_atomically(&args.out, text.as_bytes())
        .with_context(|| format!("writing {}", args.out.display()))?;
    println!(
        "wrote {} corrected soundings to {}",
        soundings.len(),
        args.out.display()
    );
    if skipped > 0 {
        eprintln!(
            "warning: {skipped} soundings could not be corrected (outside the attitude record or no geometric solution)"
        );
    }
    Ok(())
}

/// Arguments of `wobble demo`.
#[derive(Args, Debug)]
pub struct DemoArgs {
    /// Seed of the simulation and the search.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Pings to simulate.
    #[arg(long, default_value_t = 400)]
    pub pings: usize,
    /// Keep the simulated survey here instead of a temporary directory.
    #[arg(long)]
    pub keep: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// `wobble demo`: the paper's combined case (1.02, 10 ms, 2°, 0.5 m, 0.5 m).
pub fn demo(args: DemoArgs) -> Result<()> {
    let start = Instant::now();
    let truth = ErrorParameters::PAPER_COMBINED;
    let sim = run_simulation(&SimConfig {
        seed: args.seed,
        pings: args.pings,
        errors: truth,
        ..SimConfig::default()
    })?;
    let tmp;
    let dir = match &args.keep {
        Some(d) => d.clone(),
        None => {
            tmp = tempfile::tempdir().context("creating a temporary directory")?;
            tmp.path().join("combined")
        }
    };
    interchange::write_survey_dir(&dir, &sim.survey, Some(&sim.truth))?;
    println!(
        "simulated the paper's combined case: {} pings, {} soundings, EM2040-like at 20 m, in {}",
        sim.survey.pings().len(),
        sim.survey.beam_count(),
        dir.display()
    );
    let survey = read_survey(&dir, &InstallationPatch::default())?;
    let config = CalibrationConfig {
        seed: args.seed,
        ..CalibrationConfig::default()
    };
    let cal = run_with_progress(survey, &config, args.quiet)?;
    print_summary(&cal, Some(&truth), start.elapsed().as_secs_f64());
    Ok(())
}
