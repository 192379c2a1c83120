//! `wobble plan-site`: the classic calibration-site line patterns, each
//! simulated at the user's depth and swath and calibrated for all nine
//! parameters, so that a surveyor knows before going to sea what each
//! pattern determines and how well.

use super::simulate::SonarArg;
use anyhow::{Context, Result, bail};
use clap::Args;
use std::io::Write as _;
use wobble_calibrate::{CalibrationConfig, Parameter, ParameterSet, SiteCalibration, SiteOptions, calibrate_site};
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, SiteConfig, SitePattern, simulate_site};

/// Arguments of `wobble plan-site`.
#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct PlanSiteArgs {
    /// Water depth, metres.
    #[arg(long)]
    pub depth_m: f64,
    /// Swath used, degrees (full angle): beams further than half of it from broadside are not
    /// formed (at most the sonar's own swath, 130° for both sonars).
    #[arg(long, default_value_t = 130.0)]
    pub swath_deg: f64,
    /// Seabed slope of the sloping patterns, degrees.
    #[arg(long, default_value_t = 5.0)]
    pub slope_deg: f64,
    /// Pings per line (8 Hz for the EM2040-like sonar: 400 ≈ 50 s).
    #[arg(long, default_value_t = 400)]
    pub pings: usize,
    /// Sonar.
    #[arg(long, value_enum, default_value_t = SonarArg::Em2040)]
    pub sonar: SonarArg,
    /// Seed of the simulated sites.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// One pattern of the plan.
struct Pattern {
    name: &'static str,
    pattern: SitePattern,
    lines: usize,
    sloping: bool,
}

const PATTERNS: [Pattern; 3] = [
    Pattern {
        name: "reciprocal pair over flat ground",
        pattern: SitePattern::Reciprocal,
        lines: 2,
        sloping: false,
    },
    Pattern {
        name: "reciprocal pair up and down the slope",
        pattern: SitePattern::Reciprocal,
        lines: 2,
        sloping: true,
    },
    Pattern {
        name: "two reciprocal pairs crossing over the slope",
        pattern: SitePattern::Cross,
        lines: 4,
        sloping: true,
    },
];

/// `wobble plan-site`.
pub fn plan_site(args: PlanSiteArgs) -> Result<()> {
    if !(args.depth_m.is_finite() && args.depth_m > 0.0) {
        bail!("--depth-m must be a positive number of metres");
    }
    if !(args.swath_deg.is_finite() && args.swath_deg > 0.0 && args.swath_deg <= 180.0) {
        bail!("--swath-deg must be in (0, 180] degrees");
    }
    if !(args.slope_deg.is_finite() && args.slope_deg.abs() < 30.0) {
        bail!("--slope-deg must be within ±30°");
    }
    println!(
        "site plans at {} m, swath {}°, {} pings per line; expected 1σ of each parameter from a simulated site \
         (the five wobble errors and the patch test's), '—' where the pattern cannot determine it:\n",
        args.depth_m, args.swath_deg, args.pings
    );
    let mut out = std::io::stdout().lock();
    let header: Vec<String> = Parameter::ALL
        .iter()
        .map(|p| match p.display_unit() {
            "" => p.cli_name().to_string(),
            unit => format!("{} ({unit})", p.cli_name()),
        })
        .collect();
    let _ = writeln!(out, "{:<56} {}", "pattern", header.join("  "));
    for pattern in &PATTERNS {
        let result = simulate_and_calibrate(&args, pattern).with_context(|| format!("planning {}", pattern.name))?;
        let cells: Vec<String> = Parameter::ALL
            .iter()
            .zip(&header)
            .map(|(p, h)| {
                let cell = result.calibration.sigma[p.index()]
                    .map_or("—".to_string(), |s| three_significant(p.to_display(s)));
                format!("{cell:>w$}", w = h.chars().count())
            })
            .collect();
        let _ = writeln!(
            out,
            "{:<56} {}",
            format!("{} ({} lines)", pattern.name, pattern.lines),
            cells.join("  ")
        );
    }
    let _ = writeln!(
        out,
        "\nThese σ come from the simulator's noise alone (0.03 % of depth): real lines also carry what no model \
         holds, so expect several times more; what a pattern cannot determine it cannot determine anywhere. \
         What each leaves out, and the line that would fix it: run `wobble simulate-site` with the pattern and \
         `wobble calibrate ... --joint`; its warnings name them. The slope dips along the first line."
    );
    Ok(())
}

/// `x` with three significant digits (no exponent).
fn three_significant(x: f64) -> String {
    if !(x.is_finite() && x > 0.0) {
        return format!("{x}");
    }
    let decimals = (2 - x.log10().floor() as i64).max(0) as usize;
    format!("{x:.decimals$}")
}

/// The pattern simulated without errors (the information matrix at the
/// truth) and calibrated for all nine.
fn simulate_and_calibrate(args: &PlanSiteArgs, pattern: &Pattern) -> Result<SiteCalibration> {
    let heading_deg = 0.0;
    let site = simulate_site(&SiteConfig {
        pattern: pattern.pattern,
        lines: pattern.lines,
        seed: args.seed,
        line: SimConfig {
            sonar: args.sonar.into(),
            pings: args.pings,
            depth_m: Some(args.depth_m),
            heading_deg,
            slope_deg: if pattern.sloping { args.slope_deg } else { 0.0 },
            slope_direction_deg: heading_deg,
            max_steer_deg: (0.5 * args.swath_deg).min(90.0),
            errors: ErrorParameters::NONE,
            ..SimConfig::default()
        },
        ..SiteConfig::default()
    })?;
    let lines = site.into_surveys();
    let config = CalibrationConfig {
        solve: ParameterSet::site(),
        ..CalibrationConfig::default()
    };
    Ok(calibrate_site(&lines, &config, &SiteOptions::default(), &mut |_| {})?)
}
