//! # wobble-sim
//!
//! Synthetic multibeam survey lines with known, injected wobble errors — the
//! experiments of Yun et al. (2022) §4.1, reproducible from a seed. It builds
//! a seabed (flat, planar slope, bi-quadratic, random roughness, sand waves
//! with a crest direction, banks; its random parts from their own seed if
//! asked), vessel motion (roll, pitch, heave, slowly varying heading), and a sonar
//! (EM2040-like or EM1002-like); runs the forward geometry of
//! `interchange.md` §4 (tx axis at transmit time, rx axis at receive time,
//! receive time iterated, straight rays or a sound-speed profile); then
//! injects the errors of §3 into the recorded attitude and installation.
//! [`simulate_site`] makes a calibration site: several lines (reciprocal,
//! crossing or a star) through one centre over one seabed, in one local
//! frame, one after another in time.
//!
//! May depend on: `wobble-frames`, `wobble-beam`, `wobble-motion`,
//! `wobble-survey`, `rand` (+ `rand_chacha`, `rand_distr`), `serde`, `rayon`
//! (pings and lines in parallel, the random numbers drawn serially first).
//!
//! ```
//! use wobble_sim::{SimConfig, simulate};
//! let config = SimConfig { pings: 5, beams: Some(32), ..SimConfig::default() };
//! let sim = simulate(&config).unwrap();
//! assert_eq!(sim.survey.pings().len(), 5);
//! ```

mod error;
mod intersect;
mod motion;
mod seabed;
mod simulate;
mod site;
mod site_files;
mod sonar;

pub use error::SimError;
pub use motion::VesselMotion;
pub use seabed::{Bank, Seabed, Undulation};
pub use simulate::{BankConfig, SimConfig, Simulation, simulate};
pub use site::{Site, SiteConfig, SitePattern, line_name, simulate_site};
pub use site_files::{SiteWriteError, write_site};
pub use sonar::{SonarKind, SonarModel};
