//! The single error type of the crate.

use thiserror::Error;

/// Everything that can make a search refuse to start.
///
/// All checks happen before the first cost evaluation, so an `Err` never
/// comes with a partially consumed budget; a search that starts always ends
/// with a [`SearchResult`](crate::SearchResult).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum EvolveError {
    /// The problem has no parameters (`bounds()` is empty).
    #[error("the problem has no parameters (empty bounds)")]
    EmptyBounds,
    /// `Problem::dimension()` disagrees with `Problem::bounds().len()`.
    #[error("problem dimension {dimension} differs from the number of bounds {bounds}")]
    DimensionMismatch {
        /// What `Problem::dimension()` returned.
        dimension: usize,
        /// What `Problem::bounds().len()` returned.
        bounds: usize,
    },
    /// A bound is NaN or infinite.
    #[error("bound {index} is not finite: [{lower}, {upper}]")]
    NonFiniteBound {
        /// Index of the parameter.
        index: usize,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },
    /// A lower bound exceeds its upper bound.
    #[error("bound {index} has lower > upper: [{lower}, {upper}]")]
    InvertedBound {
        /// Index of the parameter.
        index: usize,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },
    /// The population is too small for the strategy's operators.
    #[error("population of {got} is too small; this strategy needs at least {min}")]
    PopulationTooSmall {
        /// The population size asked for.
        got: usize,
        /// The smallest size the strategy accepts.
        min: usize,
    },
    /// A numeric setting of a strategy or of the termination criteria is out
    /// of its valid range.
    #[error("invalid parameter `{name}` = {value}: {expected}")]
    InvalidParameter {
        /// Name of the setting (the struct field).
        name: &'static str,
        /// The offending value (counts are converted to `f64`).
        value: f64,
        /// What would have been valid.
        expected: &'static str,
    },
}
