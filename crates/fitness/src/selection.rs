//! Which soundings the fitness uses: ping and across-track ranges, the
//! paper's symmetric port/starboard beams, and automatic flat-area
//! selection (paper §5.1) that a user can inspect.

use crate::reference::georeference_record;
use crate::soundings::SoundingIndex;
use crate::surface::{SurfaceKind, fit_surface};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use wobble_motion::ErrorParameters;
use wobble_survey::Survey;

/// Automatic flat-area selection: the seabed is cut into square cells; a
/// bi-quadratic surface is fitted to each cell's (uncorrected) soundings;
/// cells whose curvature exceeds the threshold are dropped. Wobble tilts
/// whole swaths (first order), so it barely changes a cell's curvature,
/// while sand waves and rough patches do.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlatAreaConfig {
    /// Cell size, m (`None`: the median depth, at least 5 m).
    pub cell_size_m: Option<f64>,
    /// Largest second derivative of depth kept, 1/m.
    pub max_curvature_per_m: f64,
    /// Fewest soundings in a cell for it to be judged (others are dropped).
    pub min_soundings_per_cell: usize,
}

impl Default for FlatAreaConfig {
    fn default() -> Self {
        Self {
            cell_size_m: None,
            max_curvature_per_m: 0.002,
            min_soundings_per_cell: 20,
        }
    }
}

/// One judged cell of the flat-area selection.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlatCell {
    /// Cell centre north, m.
    pub north_m: f64,
    /// Cell centre east, m.
    pub east_m: f64,
    /// Soundings in the cell.
    pub soundings: usize,
    /// Largest |second derivative| of the fitted quadric, 1/m.
    pub curvature_per_m: f64,
    /// RMS about the cell's quadric, m.
    pub roughness_m: f64,
    /// Whether the cell was kept.
    pub kept: bool,
}

/// What the flat-area selection did, for inspection.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlatAreaReport {
    /// Cell size used, m.
    pub cell_size_m: f64,
    /// Every judged cell.
    pub cells: Vec<FlatCell>,
    /// Soundings before and after.
    pub soundings_before: usize,
    /// Soundings kept.
    pub soundings_kept: usize,
}

/// Which soundings to use.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SelectionConfig {
    /// Ping positions `start..end` (`None`: all).
    pub ping_range: Option<(usize, usize)>,
    /// Smallest |rx steering| kept, degrees.
    pub min_abs_beam_angle_deg: f64,
    /// Largest |rx steering| kept, degrees.
    pub max_abs_beam_angle_deg: f64,
    /// Largest |across-track distance| kept, m (`None`: no limit).
    pub max_across_track_m: Option<f64>,
    /// Keep the same number of port and starboard beams per ping (the
    /// paper's symmetric soundings).
    pub symmetric: bool,
    /// Automatic flat-area selection (`None`: off).
    pub flat_area: Option<FlatAreaConfig>,
    /// At most this many soundings, decimated evenly (`None`: all).
    pub max_soundings: Option<usize>,
}

impl Default for SelectionConfig {
    fn default() -> Self {
        Self {
            ping_range: None,
            min_abs_beam_angle_deg: 0.0,
            max_abs_beam_angle_deg: 90.0,
            max_across_track_m: None,
            symmetric: false,
            flat_area: None,
            max_soundings: None,
        }
    }
}

/// Applies a selection. Returns the soundings in survey order and, when
/// flat-area selection ran, its report.
pub fn select_soundings(survey: &Survey, config: &SelectionConfig) -> (Vec<SoundingIndex>, Option<FlatAreaReport>) {
    let pings = survey.pings();
    let (start, end) = config.ping_range.unwrap_or((0, pings.len()));
    let end = end.min(pings.len());
    let min_angle = config.min_abs_beam_angle_deg.to_radians();
    let max_angle = config.max_abs_beam_angle_deg.to_radians();
    let mut selected = Vec::new();
    for ping_index in start.min(end)..end {
        let ping = &pings[ping_index];
        let mut port = Vec::new();
        let mut starboard = Vec::new();
        let sectors = ping.sector_count();
        for (beam_index, beam) in ping.beams.iter().enumerate() {
            let a = beam.rx_steer_rad.abs();
            if a < min_angle || a > max_angle {
                continue;
            }
            if let Some(limit) = config.max_across_track_m {
                let record = ping.record(beam);
                let Ok(p) = georeference_record(survey, &ErrorParameters::NONE, &record, sectors) else {
                    continue;
                };
                let Some((n, e)) = survey.navigation().position_at(record.tx_time_s) else {
                    continue;
                };
                let heading = survey
                    .attitude()
                    .sample_at(record.tx_time_s)
                    .map(|s| s.heading_rad)
                    .unwrap_or(0.0);
                let across = -(p.x - n) * heading.sin() + (p.y - e) * heading.cos();
                if across.abs() > limit {
                    continue;
                }
            }
            let index = SoundingIndex {
                ping: ping_index as u32,
                beam: beam_index as u32,
            };
            if beam.rx_steer_rad < 0.0 {
                port.push((a, index));
            } else {
                starboard.push((a, index));
            }
        }
        if config.symmetric {
            let k = port.len().min(starboard.len());
            port.sort_by(|x, y| x.0.total_cmp(&y.0));
            starboard.sort_by(|x, y| x.0.total_cmp(&y.0));
            port.truncate(k);
            starboard.truncate(k);
        }
        let mut both: Vec<SoundingIndex> = port.into_iter().chain(starboard).map(|(_, i)| i).collect();
        both.sort();
        selected.extend(both);
    }
    let report = config.flat_area.as_ref().map(|flat| {
        let (kept, report) = flat_area(survey, &selected, flat);
        selected = kept;
        report
    });
    if let Some(max) = config.max_soundings {
        if max > 0 && selected.len() > max {
            let n = selected.len();
            selected = (0..max).map(|i| selected[i * n / max]).collect();
        }
    }
    (selected, report)
}

fn flat_area(
    survey: &Survey,
    soundings: &[SoundingIndex],
    config: &FlatAreaConfig,
) -> (Vec<SoundingIndex>, FlatAreaReport) {
    let sector_counts: Vec<u16> = survey.pings().iter().map(|p| p.sector_count()).collect();
    let located: Vec<(SoundingIndex, DVec3)> = soundings
        .iter()
        .filter_map(|s| {
            let ping = &survey.pings()[s.ping as usize];
            let record = ping.record(&ping.beams[s.beam as usize]);
            georeference_record(survey, &ErrorParameters::NONE, &record, sector_counts[s.ping as usize])
                .ok()
                .map(|p| (*s, p))
        })
        .collect();
    let mut depths: Vec<f64> = located.iter().map(|(_, p)| p.z).collect();
    depths.sort_by(f64::total_cmp);
    let median_depth = depths.get(depths.len() / 2).copied().unwrap_or(10.0);
    let cell = config.cell_size_m.unwrap_or(median_depth.max(5.0));
    let mut cells: BTreeMap<(i64, i64), Vec<usize>> = BTreeMap::new();
    for (i, (_, p)) in located.iter().enumerate() {
        cells
            .entry(((p.x / cell).floor() as i64, (p.y / cell).floor() as i64))
            .or_default()
            .push(i);
    }
    let mut kept = Vec::new();
    let mut report_cells = Vec::new();
    for ((ci, cj), members) in &cells {
        let points: Vec<DVec3> = members.iter().map(|&i| located[i].1).collect();
        let enough = members.len() >= config.min_soundings_per_cell.max(6);
        let (curvature, roughness) = if enough {
            let fit = fit_surface(&points, SurfaceKind::Quadric);
            let l = fit.centre_scale.2;
            // Coefficients are for coordinates scaled by L: second
            // derivatives are 2·d/L², f/L², 2·g/L².
            let c = &fit.coefficients;
            let curvature = (2.0 * c[3] / (l * l))
                .abs()
                .max((c[4] / (l * l)).abs())
                .max((2.0 * c[5] / (l * l)).abs());
            (curvature, fit.rms_m)
        } else {
            (f64::INFINITY, f64::NAN)
        };
        let keep = enough && curvature <= config.max_curvature_per_m;
        if keep {
            kept.extend(members.iter().map(|&i| located[i].0));
        }
        report_cells.push(FlatCell {
            north_m: (*ci as f64 + 0.5) * cell,
            east_m: (*cj as f64 + 0.5) * cell,
            soundings: members.len(),
            curvature_per_m: curvature,
            roughness_m: roughness,
            kept: keep,
        });
    }
    kept.sort();
    let report = FlatAreaReport {
        cell_size_m: cell,
        cells: report_cells,
        soundings_before: soundings.len(),
        soundings_kept: kept.len(),
    };
    (kept, report)
}
