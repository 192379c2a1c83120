//! How a site's shared surface is set up.

/// How the shared surface is set up.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SeabedSurfaceConfig {
    /// Cell size, m (`None`: three times the mean sounding spacing, rounded
    /// up to a quarter metre, at least 0.25 m).
    pub cell_m: Option<f64>,
    /// Pad around the data, m: soundings moved by a trial correction must
    /// stay on the grid.
    pub pad_m: f64,
    /// Fit one vertical offset per line after the first.
    pub line_offsets: bool,
    /// Smallest automatic cell size, m (a floor on the memory the surface
    /// takes: its factorisation grows with the number of nodes).
    pub min_cell_m: f64,
}

impl Default for SeabedSurfaceConfig {
    fn default() -> Self {
        Self {
            cell_m: None,
            pad_m: 4.0,
            line_offsets: true,
            min_cell_m: 0.25,
        }
    }
}
