//! The simulator: forward geometry of interchange §4, then error injection
//! (§3).
//!
//! The configuration and its checks are in `config`; what a checked
//! configuration fixes before the motion is drawn (sonar, depth, seabed) in
//! `setup`; the forward geometry of one ping's beams in `geometry`; a line's
//! records, its pings block by block, the injected errors and the truth in
//! `line`.

mod config;
mod geometry;
mod line;
mod setup;

pub use config::{BankConfig, SimConfig};
pub(crate) use line::{PreparedLine, prepare};

use crate::SimError;
use crate::motion::VesselMotion;
use crate::seabed::Seabed;
use wobble_motion::AttitudeSeries;
use wobble_survey::{Installation, Survey, TruthDocument};

/// A simulated line.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// The survey as the sonar recorded it (errors injected).
    pub survey: Survey,
    /// The injected errors and the seabed, for `truth.json`.
    pub truth: TruthDocument,
    /// The true attitude (before injection).
    pub true_attitude: AttitudeSeries,
    /// The true installation: before the lever-arm errors and with the true
    /// sound speed at the arrays; its mounts are the ones written (the true
    /// mount of each array is the boresight rotation times it, §3b).
    pub true_installation: Installation,
    /// The true sounding positions (north, east, depth), in the order of the
    /// survey's pings and beams.
    pub true_soundings: Vec<[f64; 3]>,
    /// The seabed.
    pub seabed: Seabed,
    /// The true vessel motion.
    pub motion: VesselMotion,
}

/// Simulates one line. The pings' geometry runs in parallel (rayon); the
/// survey is the same, bit for bit, whatever the number of threads.
pub fn simulate(config: &SimConfig) -> Result<Simulation, SimError> {
    prepare(config)?.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seabed::Undulation;

    #[test]
    fn same_seed_same_survey() {
        let c = SimConfig {
            pings: 10,
            beams: Some(40),
            ..SimConfig::default()
        };
        let a = simulate(&c).expect("sim");
        let b = simulate(&c).expect("sim");
        assert_eq!(a.survey, b.survey);
        let d = simulate(&SimConfig { seed: 2, ..c }).expect("sim");
        assert_ne!(a.survey, d.survey);
    }

    #[test]
    fn soundings_lie_on_the_seabed_with_noise() {
        let c = SimConfig {
            pings: 20,
            beams: Some(64),
            depth_noise_fraction: 0.0,
            dropout_fraction: 0.0,
            ..SimConfig::default()
        };
        let s = simulate(&c).expect("sim");
        assert_eq!(s.true_soundings.len(), 20 * 64);
        for p in &s.true_soundings {
            assert!((p[2] - s.seabed.depth_at(p[0], p[1])).abs() < 1e-6);
        }
    }

    #[test]
    fn svp_line_simulates() {
        let c = SimConfig {
            pings: 4,
            beams: Some(32),
            svp: true,
            ..SimConfig::default()
        };
        let s = simulate(&c).expect("sim");
        assert!(s.survey.svp().is_some());
        assert!(s.survey.beam_count() > 100);
    }

    fn sand_waves(config: &SimConfig) -> Undulation {
        match config.seabed().expect("seabed") {
            Seabed::Undulating { components, .. } => *components.last().expect("a component"),
            other => panic!("not undulating: {other:?}"),
        }
    }

    #[test]
    fn sand_wave_crests_are_absolute_and_default_to_today() {
        let base = SimConfig {
            sand_waves: Some((0.3, 25.0)),
            heading_deg: 40.0,
            ..SimConfig::default()
        };
        let default = sand_waves(&base);
        assert_eq!(default.direction_rad, 40f64.to_radians() + 0.3);
        // The default's crests given explicitly: the same waves.
        let explicit = sand_waves(&SimConfig {
            sand_wave_crest_direction_rad: Some(40f64.to_radians() + 0.3 + std::f64::consts::FRAC_PI_2),
            ..base.clone()
        });
        assert!((explicit.direction_rad - default.direction_rad).abs() < 1e-12);
        assert_eq!(explicit.phase_rad, default.phase_rad);
        // Given crests do not turn with the line.
        let crests = Some(100f64.to_radians());
        let a = sand_waves(&SimConfig {
            sand_wave_crest_direction_rad: crests,
            ..base.clone()
        });
        let b = sand_waves(&SimConfig {
            sand_wave_crest_direction_rad: crests,
            heading_deg: 220.0,
            ..base
        });
        assert_eq!(a.direction_rad, b.direction_rad);
        assert!((a.direction_rad - 10f64.to_radians()).abs() < 1e-12);
    }

    #[test]
    fn a_seabed_seed_gives_lines_of_other_seeds_one_seabed() {
        let base = SimConfig {
            pings: 10,
            beams: Some(32),
            roughness_m: 0.1,
            sand_waves: Some((0.3, 25.0)),
            sand_wave_crest_direction_rad: Some(1.0),
            line_centre_m: Some((50.0, 50.0)),
            ..SimConfig::default()
        };
        // Without a seabed seed every seed has its own seabed, as always.
        let a = simulate(&base).expect("sim");
        let b = simulate(&SimConfig {
            seed: 2,
            ..base.clone()
        })
        .expect("sim");
        assert_ne!(a.seabed, b.seabed);
        let shared = SimConfig {
            seabed_seed: Some(9),
            ..base
        };
        let c = simulate(&shared).expect("sim");
        let d = simulate(&SimConfig {
            seed: 2,
            heading_deg: 210.0,
            ..shared.clone()
        })
        .expect("sim");
        assert_eq!(c.seabed, d.seabed);
        assert_ne!(c.survey, d.survey);
        assert_eq!(c.truth.extra["seabed_seed"], 9);
        assert!(!a.truth.extra.contains_key("seabed_seed"));
        assert_eq!(shared.seabed().expect("seabed"), c.seabed);
    }

    #[test]
    fn a_bank_under_the_middle_of_the_line_makes_it_shallower() {
        let config = SimConfig {
            pings: 200,
            beams: Some(64),
            depth_noise_fraction: 0.0,
            bank: Some(BankConfig {
                height_m: 1.0,
                width_m: 60.0,
                crest_direction_rad: None,
            }),
            ..SimConfig::default()
        };
        let sim = simulate(&config).expect("sim");
        let Seabed::Relief { banks, .. } = &sim.seabed else {
            panic!("a bank makes a relief seabed: {:?}", sim.seabed);
        };
        // Through the middle ping's position, the crest oblique to the line.
        let half_m = 0.5 * 199.0 * 0.125 * 4.0;
        let heading = 30f64.to_radians();
        assert!((banks[0].crest_north_m - half_m * heading.cos()).abs() < 1e-9);
        assert!((banks[0].crest_east_m - half_m * heading.sin()).abs() < 1e-9);
        assert!((banks[0].crest_direction_rad - (heading + 0.3 + std::f64::consts::FRAC_PI_2)).abs() < 1e-12);
        let shallowest = sim.true_soundings.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min);
        let deepest = sim
            .true_soundings
            .iter()
            .map(|p| p[2])
            .fold(f64::NEG_INFINITY, f64::max);
        assert!((shallowest - 19.0).abs() < 0.02, "{shallowest}");
        assert!((deepest - 20.0).abs() < 1e-9, "{deepest}");
        assert_eq!(sim.truth.seabed["kind"], "relief");
    }

    #[test]
    fn bad_seabed_options_are_typed_errors() {
        let bad = |c: SimConfig| matches!(simulate(&c), Err(SimError::Config(_)));
        let base = SimConfig {
            pings: 4,
            beams: Some(16),
            ..SimConfig::default()
        };
        let bank = BankConfig {
            height_m: 1.0,
            width_m: 60.0,
            crest_direction_rad: None,
        };
        for config in [
            SimConfig {
                sand_waves: Some((0.3, -25.0)),
                ..base.clone()
            },
            SimConfig {
                sand_waves: Some((f64::NAN, 25.0)),
                ..base.clone()
            },
            SimConfig {
                sand_waves: Some((0.3, 25.0)),
                sand_wave_crest_direction_rad: Some(f64::INFINITY),
                ..base.clone()
            },
            SimConfig {
                bank: Some(BankConfig {
                    height_m: f64::NAN,
                    ..bank
                }),
                ..base.clone()
            },
            SimConfig {
                bank: Some(BankConfig { width_m: 0.0, ..bank }),
                ..base.clone()
            },
            SimConfig {
                bank: Some(BankConfig {
                    crest_direction_rad: Some(f64::NEG_INFINITY),
                    ..bank
                }),
                ..base.clone()
            },
            SimConfig {
                bank: Some(BankConfig { height_m: 15.0, ..bank }),
                ..base.clone()
            },
            SimConfig {
                line_centre_m: Some((f64::NAN, 0.0)),
                ..base.clone()
            },
            SimConfig {
                seabed: Some(Seabed::flat(f64::INFINITY)),
                ..base.clone()
            },
            SimConfig {
                heading_deg: f64::NAN,
                ..base.clone()
            },
        ] {
            assert!(bad(config.clone()), "{config:?}");
            assert!(config.seabed().is_err());
        }
    }

    #[test]
    fn bad_config_is_refused() {
        assert!(
            simulate(&SimConfig {
                pings: 0,
                ..SimConfig::default()
            })
            .is_err()
        );
        assert!(
            simulate(&SimConfig {
                depth_m: Some(-3.0),
                ..SimConfig::default()
            })
            .is_err()
        );
    }
}
