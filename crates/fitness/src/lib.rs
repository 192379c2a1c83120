//! # wobble-fitness
//!
//! How flat is the seabed under a candidate correction? Re-georeferences the
//! selected soundings of a survey under candidate error parameters (the
//! inverse error model of `interchange.md` §3 and the geometry of §4), fits a
//! least-squares surface (a plane as in Yun et al. 2022, or the bi-quadratic
//! surface its §5.3 proposes) and returns the RMS of the residuals; fitness
//! is its inverse (Eq 14). Also: sounding selection (ping and across-track
//! ranges, symmetric port/starboard beams, automatic flat-area selection,
//! §5.1) and quality statistics (Table 1 indices, gridded depth standard
//! deviation of §4.2).
//!
//! Two paths compute the same thing: [`reference`](mod@reference) is plain per-beam code
//! written for clarity; [`FitnessEvaluator`] precomputes everything that
//! does not depend on the parameters and is the one to use in loops. Tests
//! hold them equal.
//!
//! May depend on: `wobble-frames`, `wobble-beam`, `wobble-motion`,
//! `wobble-survey`, `glam`, `rayon`, `pulp` (run-time choice of the vector
//! instruction set), `serde`, `thiserror`. Knows nothing of optimisation.
//!
//! ```
//! use wobble_fitness::{FitnessEvaluator, SelectionConfig, SurfaceKind};
//! use wobble_motion::ErrorParameters;
//! # let survey = wobble_fitness::doc_support::tiny_survey();
//! let evaluator = FitnessEvaluator::new(&survey, &SelectionConfig::default(), SurfaceKind::Plane).unwrap();
//! let rms_m = evaluator.rms_m(&ErrorParameters::NONE);
//! assert!(rms_m.is_finite() && rms_m >= 0.0);
//! ```

mod attitude_table;
mod evaluator;
mod profile_lanes;
pub mod quality;
pub mod reference;
pub mod seabed;
mod selection;
mod series;
mod soundings;
mod straight_lanes;
mod surface;

pub use evaluator::{FitnessError, FitnessEvaluator, Linearization, MAX_LINEARIZED, SoundingJacobian, Unsolvable};
pub use selection::{FlatAreaConfig, FlatAreaReport, FlatCell, SelectionConfig, select_soundings};
pub use soundings::{SoundingIndex, SoundingRuns};
pub use surface::{SurfaceFit, SurfaceKind, fit_surface, fit_surface_coefficients};

#[doc(hidden)]
pub mod doc_support {
    //! A tiny hand-made survey for doc examples (no simulator dependency).
    use wobble_motion::{AttitudeSample, AttitudeSeries};
    use wobble_survey::{BeamRecord, Installation, Navigation, NavigationSample, Ping, Survey};

    /// Ten pings of eleven beams over a flat 20 m seabed, level vessel.
    pub fn tiny_survey() -> Survey {
        let attitude = AttitudeSeries::new(
            (0..200)
                .map(|i| AttitudeSample::new(i as f64 * 0.01, 0.01 * (i as f64 * 0.05).sin(), 0.0, 0.0, 0.0))
                .collect(),
        )
        .expect("valid");
        let navigation = Navigation::new(vec![
            NavigationSample {
                time_s: 0.0,
                north_m: 0.0,
                east_m: 0.0,
            },
            NavigationSample {
                time_s: 2.0,
                north_m: 8.0,
                east_m: 0.0,
            },
        ])
        .expect("valid");
        let pings = (0..10)
            .map(|p| {
                Ping::from_records(
                    p,
                    (0..11).map(|b| {
                        let angle = (b as f64 - 5.0) * 0.1;
                        BeamRecord {
                            beam: b,
                            tx_time_s: 0.2 + p as f64 * 0.1,
                            twtt_s: 2.0 * 20.0 / angle.cos() / 1500.0,
                            tx_steer_rad: 0.0,
                            rx_steer_rad: angle,
                            sector: 0,
                        }
                    }),
                )
                .expect("valid")
            })
            .collect();
        Survey::new(Installation::default(), attitude, navigation, pings, None).expect("valid")
    }
}
