//! What a search returns: [`SearchResult`].

use crate::StopReason;

/// The outcome of a search.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchResult {
    /// Best candidate found (always inside the problem's bounds).
    pub best_x: Vec<f64>,
    /// Its cost (`+∞` if no candidate ever had a finite cost).
    pub best_cost: f64,
    /// Number of cost evaluations performed.
    pub evaluations: usize,
    /// Number of generations run after the initial population.
    pub generations: usize,
    /// Which criterion ended the search.
    pub stopped_because: StopReason,
}
