//! Calibration sites: several lines over one seabed, in one local frame,
//! all through one centre, so that their swaths overlap and a calibration
//! can share one seabed surface between them.

use crate::SimError;
use crate::seabed::Seabed;
use crate::simulate::{PreparedLine, SimConfig, Simulation, prepare};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::json;
use wobble_survey::{Survey, TruthDocument};

/// How the lines of a site are laid out around its centre.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SitePattern {
    /// One track run in alternate directions: headings h, h + 180°, h,
    /// h + 180°, …
    Reciprocal,
    /// Two crossing tracks, each run both ways: h, h + 90°, h + 180°,
    /// h + 270°, then again.
    Cross,
    /// `N` lines spread evenly over 180°: h + k·180°/N.
    Star,
}

impl SitePattern {
    /// Heading of line `index` (from 0) of a site of `lines` lines whose
    /// first line heads `first_deg`, degrees in [0, 360).
    pub fn heading_deg(self, first_deg: f64, index: usize, lines: usize) -> f64 {
        let offset_deg = match self {
            Self::Reciprocal => 180.0 * (index % 2) as f64,
            Self::Cross => 90.0 * (index % 4) as f64,
            Self::Star => 180.0 * index as f64 / lines.max(1) as f64,
        };
        (first_deg + offset_deg).rem_euclid(360.0)
    }
    /// The pattern's name, as `truth.json` and the command line spell it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Reciprocal => "reciprocal",
            Self::Cross => "cross",
            Self::Star => "star",
        }
    }
}

/// What site to simulate. Every field has a default (see [`Default`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SiteConfig {
    /// How the lines are laid out.
    pub pattern: SitePattern,
    /// Number of lines (1 to [`SiteConfig::MAX_LINES`]).
    pub lines: usize,
    /// Site seed: each line's motion and noise seed, and the seabed seed
    /// when [`Self::seabed_seed`] is `None`, are drawn from it.
    pub seed: u64,
    /// Seed of the seabed's random parts (`None`: drawn from [`Self::seed`]).
    pub seabed_seed: Option<u64>,
    /// (north, east) every line passes through at its middle ping, m; the
    /// crest of a bank passes through it too.
    pub centre_m: (f64, f64),
    /// Seconds between the end of one line's attitude and navigation
    /// records and the start of the next's (the turn), so that no two
    /// lines' records overlap in time.
    pub turn_s: f64,
    /// Everything else, for every line: sonar, pings, errors, depth and the
    /// seabed options (made once for the whole site from this template, the
    /// first line's heading deciding any default crest direction). `seed`,
    /// `seabed_seed` and `line_centre_m` are replaced by the site's;
    /// `heading_deg` and `start_time_s` are the first line's, the others
    /// following from [`Self::pattern`] and [`Self::turn_s`].
    pub line: SimConfig,
}

impl SiteConfig {
    /// The most lines a site may have.
    pub const MAX_LINES: usize = 64;
}

impl Default for SiteConfig {
    fn default() -> Self {
        Self {
            pattern: SitePattern::Reciprocal,
            lines: 2,
            seed: 1,
            seabed_seed: None,
            centre_m: (0.0, 0.0),
            turn_s: 60.0,
            line: SimConfig::default(),
        }
    }
}

/// A simulated site.
#[derive(Debug, Clone)]
pub struct Site {
    /// The lines, in the order they were run.
    pub lines: Vec<Simulation>,
    /// The configuration each line was simulated from (its seed, heading,
    /// start time, and the site's seabed).
    pub line_configs: Vec<SimConfig>,
    /// The one seabed under every line.
    pub seabed: Seabed,
    /// `truth.json` of the site: the injected errors (the same for every
    /// line), the seabed, and under `site` and `lines` the pattern, seeds,
    /// centre and each line's name, heading, seed and start time.
    pub truth: TruthDocument,
}

impl Site {
    /// The lines' surveys, in the order they were run.
    pub fn into_surveys(self) -> Vec<Survey> {
        self.lines.into_iter().map(|l| l.survey).collect()
    }
}

/// The name of line `index` (from 0) of a site: `line1`, `line2`, … (the
/// directory `wobble simulate-site` writes it to).
pub fn line_name(index: usize) -> String {
    format!("line{}", index + 1)
}

fn check(config: &SiteConfig) -> Result<(), SimError> {
    if !(1..=SiteConfig::MAX_LINES).contains(&config.lines) {
        return Err(SimError::Config(format!(
            "a site needs 1 to {} lines (got {})",
            SiteConfig::MAX_LINES,
            config.lines
        )));
    }
    let (north_m, east_m) = config.centre_m;
    if !(north_m.is_finite() && east_m.is_finite()) {
        return Err(SimError::Config("the site's centre must be finite".into()));
    }
    if !(config.turn_s.is_finite() && (0.0..1e6).contains(&config.turn_s)) {
        return Err(SimError::Config(
            "the time between lines must be between 0 and 10^6 s".into(),
        ));
    }
    Ok(())
}

/// Simulates a site: `config.lines` lines over one seabed, each with its own
/// motion and noise, the same injected errors, and records that follow one
/// another in time.
pub fn simulate_site(config: &SiteConfig) -> Result<Site, SimError> {
    check(config)?;
    // Seeds drawn in a fixed order (seabed first, whether used or not), so a
    // line's seed depends only on the site seed and its place in the site;
    // 53 bits, so that every JSON reader holds them exactly in truth.json.
    let mut seeds = ChaCha8Rng::seed_from_u64(config.seed);
    let mut draw = || seeds.next_u64() >> 11;
    let drawn_seabed_seed = draw();
    let seabed_seed = config.seabed_seed.unwrap_or(drawn_seabed_seed);
    let line_seeds: Vec<u64> = (0..config.lines).map(|_| draw()).collect();

    let template = SimConfig {
        seed: line_seeds[0],
        seabed_seed: Some(seabed_seed),
        line_centre_m: Some(config.centre_m),
        ..config.line.clone()
    };
    let seabed = template.seabed()?;
    let margin_s = template.record_margin_s()?;

    // A line's start time depends on when the line before it ends, which
    // its preparation (motion, attitude, navigation) already knows: the
    // lines are prepared one after another, then their pings, nearly all
    // of the work, run side by side.
    let mut prepared = Vec::with_capacity(config.lines);
    let mut line_configs = Vec::with_capacity(config.lines);
    let mut start_time_s = config.line.start_time_s;
    for (index, &seed) in line_seeds.iter().enumerate() {
        let line = SimConfig {
            seed,
            heading_deg: config.pattern.heading_deg(config.line.heading_deg, index, config.lines),
            start_time_s,
            // The seabed made once above: every line sees it whatever its
            // heading (a default crest direction follows the first line's).
            seabed: Some(seabed.clone()),
            ..template.clone()
        };
        let line_prepared = prepare(&line);
        line_configs.push(line);
        match line_prepared {
            Ok(p) => {
                // The next line's first record comes `turn_s` after this
                // line's last.
                start_time_s = p.records_end_s() + config.turn_s + margin_s;
                prepared.push(Ok(p));
            }
            Err(e) => {
                // The lines after it are never simulated: the site fails
                // here, or at an earlier line's error.
                prepared.push(Err(e));
                break;
            }
        }
    }
    let finished: Vec<Result<Simulation, SimError>> = prepared
        .into_par_iter()
        .map(|p| p.and_then(PreparedLine::finish))
        .collect();
    // The first error in line order, the one a serial loop would stop at.
    let lines = finished.into_iter().collect::<Result<Vec<_>, _>>()?;

    let seabed_json = serde_json::to_value(&seabed).map_err(|e| SimError::Config(e.to_string()))?;
    let mut truth = TruthDocument::new(config.line.errors, seabed_json);
    truth.extra.insert(
        "site".into(),
        json!({
            "pattern": config.pattern.name(),
            "lines": config.lines,
            "seed": config.seed,
            "seabed_seed": seabed_seed,
            "centre_north_m": config.centre_m.0,
            "centre_east_m": config.centre_m.1,
        }),
    );
    truth.extra.insert(
        "lines".into(),
        line_configs
            .iter()
            .enumerate()
            .map(|(index, line)| {
                json!({
                    "name": line_name(index),
                    "heading_deg": line.heading_deg,
                    "seed": line.seed,
                    "start_time_s": line.start_time_s,
                    "centre_north_m": config.centre_m.0,
                    "centre_east_m": config.centre_m.1,
                })
            })
            .collect(),
    );
    truth.extra.insert(
        "sonar".into(),
        serde_json::to_value(config.line.sonar).map_err(|e| SimError::Config(e.to_string()))?,
    );
    truth
        .extra
        .insert("depth_noise_fraction".into(), config.line.depth_noise_fraction.into());
    Ok(Site {
        lines,
        line_configs,
        seabed,
        truth,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use wobble_motion::ErrorParameters;

    fn small(pattern: SitePattern, lines: usize) -> SiteConfig {
        SiteConfig {
            pattern,
            lines,
            seed: 5,
            centre_m: (250.0, -80.0),
            line: SimConfig {
                pings: 60,
                beams: Some(64),
                roughness_m: 0.05,
                sand_waves: Some((0.3, 25.0)),
                errors: ErrorParameters::PAPER_COMBINED,
                ..SimConfig::default()
            },
            ..SiteConfig::default()
        }
    }

    /// (north min, north max, east min, east max) of the true soundings.
    fn bounds(sim: &Simulation) -> [f64; 4] {
        sim.true_soundings.iter().fold(
            [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY],
            |b, p| [b[0].min(p[0]), b[1].max(p[0]), b[2].min(p[1]), b[3].max(p[1])],
        )
    }

    fn area(b: [f64; 4]) -> f64 {
        (b[1] - b[0]).max(0.0) * (b[3] - b[2]).max(0.0)
    }

    #[test]
    fn headings_of_the_patterns() {
        let h = |p: SitePattern, n: usize| (0..n).map(|k| p.heading_deg(30.0, k, n)).collect::<Vec<_>>();
        assert_eq!(h(SitePattern::Reciprocal, 3), [30.0, 210.0, 30.0]);
        assert_eq!(h(SitePattern::Cross, 5), [30.0, 120.0, 210.0, 300.0, 30.0]);
        assert_eq!(h(SitePattern::Star, 3), [30.0, 90.0, 150.0]);
        assert_eq!(SitePattern::Reciprocal.heading_deg(270.0, 1, 2), 90.0);
    }

    #[test]
    fn lines_overlap_share_the_seabed_and_follow_one_another() {
        for (pattern, n) in [
            (SitePattern::Reciprocal, 2),
            (SitePattern::Cross, 2),
            (SitePattern::Star, 3),
        ] {
            let site = simulate_site(&small(pattern, n)).expect("site");
            assert_eq!(site.lines.len(), n);
            let first = bounds(&site.lines[0]);
            for (k, line) in site.lines.iter().enumerate() {
                // The same seabed: each line's true soundings lie on the
                // site's seabed (noise aside) and on every other line's.
                assert_eq!(line.seabed, site.seabed);
                for p in line.true_soundings.iter().step_by(97) {
                    let noise_m = 5.0 * 0.0003 * 20.0;
                    assert!((p[2] - site.seabed.depth_at(p[0], p[1])).abs() < noise_m);
                    for other in &site.lines {
                        assert_eq!(other.seabed.depth_at(p[0], p[1]), site.seabed.depth_at(p[0], p[1]));
                    }
                }
                // Swaths overlap substantially: the bounding boxes' common
                // part is at least a third of each line's box.
                let b = bounds(line);
                let common = [
                    b[0].max(first[0]),
                    b[1].min(first[1]),
                    b[2].max(first[2]),
                    b[3].min(first[3]),
                ];
                assert!(
                    area(common) > area(b) / 3.0,
                    "{pattern:?} line {k}: {b:?} against {first:?}"
                );
                // Its own seed; the previous line's records end before its
                // begin.
                if k > 0 {
                    let previous = &site.lines[k - 1];
                    assert_ne!(site.line_configs[k].seed, site.line_configs[k - 1].seed);
                    assert!(previous.survey.attitude().span_s().1 < line.survey.attitude().span_s().0);
                    assert!(previous.survey.navigation().span_s().1 < line.survey.navigation().span_s().0);
                    assert_ne!(
                        previous.survey.attitude().roll_rad()[0],
                        line.survey.attitude().roll_rad()[0]
                    );
                }
                assert_eq!(line.truth.parameters, site.truth.parameters);
            }
            assert_eq!(site.truth.extra["lines"].as_array().map(Vec::len), Some(n));
            assert_eq!(site.truth.extra["site"]["pattern"], pattern.name());
        }
    }

    #[test]
    fn a_site_is_reproducible_and_its_seabed_follows_the_seabed_seed() {
        let config = small(SitePattern::Reciprocal, 2);
        let a = simulate_site(&config).expect("site");
        let b = simulate_site(&config).expect("site");
        assert_eq!(a.lines[1].survey, b.lines[1].survey);
        assert_eq!(a.truth, b.truth);
        // Another site seed with the same seabed seed: other motion, same seabed.
        let fixed = SiteConfig {
            seabed_seed: Some(77),
            ..config.clone()
        };
        let c = simulate_site(&fixed).expect("site");
        let d = simulate_site(&SiteConfig { seed: 6, ..fixed }).expect("site");
        assert_eq!(c.seabed, d.seabed);
        assert_ne!(c.lines[0].survey, d.lines[0].survey);
        assert_ne!(a.seabed, c.seabed);
    }

    #[test]
    fn bad_sites_are_typed_errors() {
        let bad = |c: SiteConfig| matches!(simulate_site(&c), Err(SimError::Config(_)));
        assert!(bad(SiteConfig {
            lines: 0,
            ..small(SitePattern::Star, 1)
        }));
        assert!(bad(SiteConfig {
            lines: SiteConfig::MAX_LINES + 1,
            ..small(SitePattern::Star, 1)
        }));
        assert!(bad(SiteConfig {
            centre_m: (f64::NAN, 0.0),
            ..small(SitePattern::Cross, 2)
        }));
        assert!(bad(SiteConfig {
            turn_s: f64::INFINITY,
            ..small(SitePattern::Cross, 2)
        }));
        let mut negative_wavelength = small(SitePattern::Reciprocal, 2);
        negative_wavelength.line.sand_waves = Some((0.3, -25.0));
        assert!(bad(negative_wavelength));
        let mut bank = small(SitePattern::Reciprocal, 2);
        bank.line.bank = Some(crate::BankConfig {
            height_m: f64::INFINITY,
            width_m: 60.0,
            crest_direction_rad: None,
        });
        assert!(bad(bank));
    }
}
