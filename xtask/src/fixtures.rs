//! The simulated-error fixtures of `fixtures/`: the paper's §4.1 cases and
//! a calibration site over relief, regenerated deterministically from fixed
//! seeds.

use anyhow::{Context, Result, bail};
use std::path::Path;
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, SiteConfig, SitePattern, SonarKind, line_name, simulate, simulate_site};
use wobble_survey::{binary, interchange};

/// One fixture: a name and its simulation settings.
pub struct Fixture {
    /// File stem in `fixtures/`.
    pub name: &'static str,
    /// What it is.
    pub description: &'static str,
    /// Settings.
    pub config: SimConfig,
}

/// The combined case of the paper (1.02, 10 ms, 2°, 0.5 m, 0.5 m).
pub fn combined_errors() -> ErrorParameters {
    ErrorParameters::PAPER_COMBINED
}

/// Pings of each compact fixture (keeps `fixtures/` well under 20 MB).
pub const FIXTURE_PINGS: usize = 160;

/// All fixtures, in a fixed order.
pub fn fixtures() -> Vec<Fixture> {
    let base = SimConfig {
        pings: FIXTURE_PINGS,
        ..SimConfig::default()
    };
    let e = ErrorParameters::NONE;
    vec![
        Fixture {
            name: "control",
            description: "error-free control",
            config: SimConfig {
                seed: 101,
                ..base.clone()
            },
        },
        Fixture {
            name: "roll_scale",
            description: "roll scale 1.02",
            config: SimConfig {
                seed: 102,
                errors: ErrorParameters { roll_scale: 1.02, ..e },
                ..base.clone()
            },
        },
        Fixture {
            name: "latency",
            description: "latency 15 ms",
            config: SimConfig {
                seed: 103,
                errors: ErrorParameters { latency_s: 0.015, ..e },
                ..base.clone()
            },
        },
        Fixture {
            name: "yaw",
            description: "yaw misalignment 2°",
            config: SimConfig {
                seed: 104,
                errors: ErrorParameters {
                    yaw_misalignment_rad: 2f64.to_radians(),
                    ..e
                },
                ..base.clone()
            },
        },
        Fixture {
            name: "lever_arm",
            description: "lever-arm errors 1 m and 1 m",
            config: SimConfig {
                seed: 105,
                errors: ErrorParameters {
                    lever_arm_error_x_m: 1.0,
                    lever_arm_error_y_m: 1.0,
                    ..e
                },
                ..base.clone()
            },
        },
        Fixture {
            name: "combined",
            description: "combined: 1.02, 10 ms, 2°, 0.5 m, 0.5 m",
            config: SimConfig {
                seed: 106,
                errors: combined_errors(),
                ..base.clone()
            },
        },
        Fixture {
            name: "sand_waves",
            description: "combined errors over 0.3 m sand waves (25 m) and 5 cm roughness (paper §5.2)",
            config: SimConfig {
                seed: 107,
                errors: combined_errors(),
                sand_waves: Some((0.3, 25.0)),
                roughness_m: 0.05,
                ..base.clone()
            },
        },
        Fixture {
            name: "deep_em1002",
            description: "combined errors, EM1002-like at 180 m with a sound-speed profile",
            config: SimConfig {
                seed: 108,
                sonar: SonarKind::Em1002,
                pings: 100,
                svp: true,
                errors: combined_errors(),
                ..base
            },
        },
    ]
}

/// A site fixture: several lines over one seabed, written as
/// `NAME/line1.wbs`, `NAME/line1.truth.json`, … and `NAME/truth.json` (the
/// site's), as `wobble simulate-site` lays out a site.
pub struct SiteFixture {
    /// Directory in `fixtures/`.
    pub name: &'static str,
    /// What it is.
    pub description: &'static str,
    /// Settings.
    pub config: SiteConfig,
}

/// Pings of each line of a site fixture (a 100 m line at 4 m/s, four sand
/// wavelengths; about 2 MB a line).
pub const SITE_PINGS: usize = 200;

/// All site fixtures, in a fixed order.
pub fn sites() -> Vec<SiteFixture> {
    vec![SiteFixture {
        name: "relief_site",
        description: "reciprocal pair of EM2040-like lines, combined errors, over 0.3 m sand waves (25 m, crests at \
                      100° from north: 70° to the first line's 30° track) and 5 cm roughness",
        config: SiteConfig {
            pattern: SitePattern::Reciprocal,
            lines: 2,
            seed: 201,
            seabed_seed: Some(202),
            line: SimConfig {
                pings: SITE_PINGS,
                errors: combined_errors(),
                sand_waves: Some((0.3, 25.0)),
                sand_wave_crest_direction_rad: Some(100f64.to_radians()),
                roughness_m: 0.05,
                ..SimConfig::default()
            },
            ..SiteConfig::default()
        },
    }]
}

/// The fixture also written as an interchange directory.
pub const INTERCHANGE_FIXTURE: &str = "combined";
/// Pings of the interchange copy.
pub const INTERCHANGE_PINGS: usize = 60;

/// Generated files: (relative path, bytes).
pub fn generate() -> Result<Vec<(String, Vec<u8>)>> {
    let mut files = Vec::new();
    for f in fixtures() {
        let sim = simulate(&f.config).with_context(|| format!("simulating {}", f.name))?;
        files.push((format!("{}.wbs", f.name), binary::encode(&sim.survey)?));
        let mut truth = sim.truth.clone();
        truth.extra.insert("description".into(), f.description.into());
        files.push((format!("{}.truth.json", f.name), serde_json::to_vec_pretty(&truth)?));
        if f.name == INTERCHANGE_FIXTURE {
            let small = simulate(&SimConfig {
                pings: INTERCHANGE_PINGS,
                ..f.config.clone()
            })?;
            let tmp = std::env::temp_dir().join(format!("wobble-fixture-{}", std::process::id()));
            interchange::write_survey_dir(&tmp, &small.survey, Some(&truth))?;
            let mut names: Vec<_> = std::fs::read_dir(&tmp)?
                .filter_map(|e| e.ok())
                .map(|e| e.file_name())
                .collect();
            names.sort();
            for name in names {
                let bytes = std::fs::read(tmp.join(&name))?;
                files.push((format!("{}/{}", f.name, name.to_string_lossy()), bytes));
            }
            let _ = std::fs::remove_dir_all(&tmp);
        }
    }
    for f in sites() {
        let site = simulate_site(&f.config).with_context(|| format!("simulating {}", f.name))?;
        for (index, sim) in site.lines.iter().enumerate() {
            let line = format!("{}/{}", f.name, line_name(index));
            files.push((format!("{line}.wbs"), binary::encode(&sim.survey)?));
            let mut truth = sim.truth.clone();
            truth.extra.insert("description".into(), f.description.into());
            files.push((format!("{line}.truth.json"), serde_json::to_vec_pretty(&truth)?));
        }
        let mut truth = site.truth.clone();
        truth.extra.insert("description".into(), f.description.into());
        files.push((format!("{}/truth.json", f.name), serde_json::to_vec_pretty(&truth)?));
    }
    Ok(files)
}

/// Writes every fixture into `dir`.
pub fn write(dir: &Path) -> Result<usize> {
    let files = generate()?;
    let mut total = 0;
    for (name, bytes) in &files {
        let path = dir.join(name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)?;
        }
        interchange::write_atomically(&path, bytes)?;
        total += bytes.len();
    }
    Ok(total)
}

/// Fails when the committed fixtures in `dir` differ from what the
/// generator makes now.
pub fn check(dir: &Path) -> Result<()> {
    let files = generate()?;
    let mut stale = Vec::new();
    for (name, bytes) in &files {
        match std::fs::read(dir.join(name)) {
            Ok(existing) if existing == *bytes => {}
            Ok(_) => stale.push(format!("{name} differs")),
            Err(_) => stale.push(format!("{name} is missing")),
        }
    }
    if !stale.is_empty() {
        bail!(
            "fixtures are stale ({}); run `cargo xtask simulate` and commit the result",
            stale.join(", ")
        );
    }
    Ok(())
}
