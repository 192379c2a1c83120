//! A seabed surface for relief: a regularised bilinear grid (nodes only near
//! data) solved by sparse least squares, shared by the lines of a
//! calibration site. `grid` is the geometry, `system` the sparse normal
//! equations with the curvature penalty (faer's sparse Cholesky, symbolic
//! factorisation reused), `layout` where a site's surface lies (its grid
//! and system, without the lines), `site` the soundings of several lines
//! against one surface: what a Gauss–Newton step with the surface
//! eliminated needs; `config` how the surface is set up and `error` why
//! it cannot be.

mod config;
mod error;
mod grid;
mod layout;
mod site;
mod system;

pub use config::SeabedSurfaceConfig;
pub use error::SiteError;
pub use grid::{GridPoint, MAX_GRID_NODES, SeabedGrid};
pub use layout::SiteLayout;
pub use site::{SiteLinearization, SiteSurface, SurfaceEquations, SurfaceEstimate};
pub use system::{HatTraces, SystemError};
