//! The relief check: whether a line's seabed has relief its fitted plane
//! or quadric cannot follow, measured against a flexible seabed surface.

use wobble_fitness::FitnessEvaluator;
use wobble_fitness::seabed::{SeabedSurfaceConfig, SiteLayout, SiteSurface};
use wobble_motion::ErrorParameters;

/// Whether one line's seabed has relief a plane cannot follow: the noise
/// about the calibration's own surface (plane or quadric) against the noise
/// about a flexible seabed surface of a few cells' smoothing length, both
/// at the estimate. On flat ground they agree; over relief (or with errors
/// the model does not hold) the plane's is larger, and the estimate's σ do
/// not include the bias the relief causes.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Relief {
    /// Noise estimate about the calibration's surface, m.
    pub plane_noise_m: f64,
    /// Noise estimate about the seabed surface, m.
    pub surface_noise_m: f64,
    /// Its smoothing length, m.
    pub smoothing_m: f64,
    /// RMS of that surface about its own best plane, m: the relief's size.
    pub relief_m: f64,
}

/// `plane_noise / surface_noise` above this is relief.
pub const RELIEF_RATIO: f64 = 1.2;

impl Relief {
    /// Whether relief was found.
    pub fn found(&self) -> bool {
        self.plane_noise_m > RELIEF_RATIO * self.surface_noise_m
    }
    /// The warning a user reads.
    pub fn warning(&self) -> String {
        format!(
            "relief: the residuals about the fitted surface (σ {:.4} m) are {:.1}× the noise about a {:.1} m \
             seabed surface ({:.4} m; relief {:.3} m RMS): over relief a plane turns the seabed into bias in \
             the estimates, which their σ do not include. Run a reciprocal or crossing line over the same \
             seabed and calibrate the lines together with --joint (one shared seabed surface)",
            self.plane_noise_m,
            self.plane_noise_m / self.surface_noise_m,
            self.smoothing_m,
            self.surface_noise_m,
            self.relief_m
        )
    }
}

/// The relief check of a single line at its estimate (`None` if the
/// surface cannot be built, e.g. too few soundings). With `hold_positions`
/// the soundings' horizontal positions are computed once and held while
/// the check's grid is laid out (16 B per sounding, [`SiteLayout::new`]):
/// for a line checked away from its calibration's peak memory (the lines
/// of a site alone); otherwise they are recomputed for each walk over them.
pub(crate) fn relief_on_one_line(
    full: &FitnessEvaluator,
    hold_positions: bool,
    parameters: &ErrorParameters,
    solved: usize,
    rms_after_m: f64,
    soundings_used: usize,
) -> Option<Relief> {
    // Cells of at least 4 m (a 16 m smoothing length): relief of 20 m and
    // more is what biases a plane most, and finer cells would cost the
    // line's calibration tens of bytes per sounding in the factorisation
    // (2 m cells: +40 B; 4 m: +12 B on a 5·10⁵-sounding line).
    let config = SeabedSurfaceConfig {
        min_cell_m: 4.0,
        ..SeabedSurfaceConfig::default()
    };
    let surface = if hold_positions {
        SiteLayout::new(&[full], parameters, &config).and_then(|layout| SiteSurface::on_layout(vec![full], layout))
    } else {
        SiteSurface::new(vec![full], parameters, &config)
    }
    .ok()?;
    let smoothing_m = 4.0 * surface.grid().cell_m();
    let estimate = surface.fit_surfaces(parameters, &[smoothing_m]).ok()?.remove(0);
    let n = soundings_used as f64;
    let fitted = (solved + full.surface().terms()) as f64;
    let plane_noise_m = rms_after_m * (n / (n - fitted).max(1.0)).sqrt();
    let surface_noise_m = estimate.noise_variance_m2(solved)?.sqrt();
    Some(Relief {
        plane_noise_m,
        surface_noise_m,
        smoothing_m,
        relief_m: relief_of(&surface, &estimate.surface),
    })
}

/// The RMS of the node values about their own least-squares plane, m.
pub(crate) fn relief_of(surface: &SiteSurface<'_>, nodes: &[f64]) -> f64 {
    let points: Vec<glam::DVec3> = (0..nodes.len())
        .map(|i| {
            let (n, e) = surface.grid().node_location(i);
            glam::DVec3::new(n, e, nodes[i])
        })
        .collect();
    wobble_fitness::fit_surface(&points, wobble_fitness::SurfaceKind::Plane).rms_m
}
