//! The subcommands that simulate (a line or a site), calibrate and apply, one file each
//! (`inspect`, `report` and `batch` have modules of their own).

mod apply;
mod calibrate;
mod demo;
mod grid;
mod installation_values;
mod plan_site;
mod simulate;
mod simulate_site;
mod summary;

pub use apply::{ApplyArgs, apply};
pub use calibrate::{CalibrateArgs, calibrate};
pub use demo::{DemoArgs, demo};
pub use grid::{GridArgs, grid};
pub use plan_site::{PlanSiteArgs, plan_site};
pub use simulate::{SimulateArgs, simulate};
pub use simulate_site::{SimulateSiteArgs, simulate_site};
