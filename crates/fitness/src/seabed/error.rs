//! Why a site's shared surface cannot be built or evaluated.

use super::system::SystemError;
use crate::evaluator::MAX_LINEARIZED;

/// Why the site surface cannot be built or evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SiteError {
    /// No line, or a line without soundings.
    #[error("a site needs at least one line with soundings")]
    NoSoundings,
    /// A sounding has no geometric solution under the candidate.
    #[error("a sounding has no solution under the candidate")]
    Unsolvable,
    /// A sounding left the grid under the candidate.
    #[error("a sounding left the seabed grid under the candidate")]
    OffGrid,
    /// The area is too large for the grid at this cell size.
    #[error("the site's area needs more than {max} grid nodes at {cell_m} m cells")]
    TooLarge {
        /// Cell size, m.
        cell_m: f64,
        /// Largest number of nodes.
        max: usize,
    },
    /// More parameters than the evaluator linearises at once.
    #[error("at most {MAX_LINEARIZED} parameters can be solved with a seabed surface")]
    TooManyParameters,
    /// Sparse algebra failure.
    #[error(transparent)]
    System(#[from] SystemError),
    /// A layout made from other lines.
    #[error("the site's layout was made from other lines")]
    LayoutMismatch,
}
