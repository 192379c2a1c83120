//! A calibration site: a reciprocal pair over sand waves with the combined
//! errors, calibrated with one shared seabed surface (planes first, then
//! the surface), at 2·10^5 and 10^6 soundings; and one linearisation of the
//! site surface alone (the hot loop: positions and exact derivatives of
//! every sounding, the sparse normal equations, one numeric Cholesky).
//! Run: `cargo bench -p wobble-calibrate --bench site`.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::time::Duration;
use wobble_calibrate::{CalibrationConfig, SiteOptions, calibrate_site};
use wobble_fitness::seabed::{SeabedSurfaceConfig, SiteSurface};
use wobble_fitness::{FitnessEvaluator, SelectionConfig, SurfaceKind};
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, SiteConfig, simulate_site};
use wobble_survey::Survey;

fn sand_wave_pair(pings: usize) -> Vec<Survey> {
    let line = SimConfig {
        pings,
        errors: ErrorParameters::PAPER_COMBINED,
        sand_waves: Some((0.3, 25.0)),
        sand_wave_crest_direction_rad: Some(100f64.to_radians()),
        roughness_m: 0.05,
        ..SimConfig::default()
    };
    simulate_site(&SiteConfig {
        line,
        ..SiteConfig::default()
    })
    .expect("simulates")
    .into_surveys()
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("site");
    group.sample_size(10).measurement_time(Duration::from_secs(30));
    for soundings in [200_000usize, 1_000_000] {
        let lines = sand_wave_pair(soundings / 500);
        let total: usize = lines.iter().map(|s| s.beam_count()).sum();
        group.throughput(Throughput::Elements(total as u64));
        group.bench_with_input(BenchmarkId::new("calibrate_site", soundings), &lines, |b, lines| {
            b.iter(|| {
                calibrate_site(
                    lines,
                    &CalibrationConfig::default(),
                    &SiteOptions::default(),
                    &mut |_| {},
                )
                .expect("calibrates")
            })
        });
        let evaluators: Vec<FitnessEvaluator> = lines
            .iter()
            .map(|s| FitnessEvaluator::new(s, &SelectionConfig::default(), SurfaceKind::Plane).expect("prepares"))
            .collect();
        let base = ErrorParameters::PAPER_COMBINED;
        let site = SiteSurface::new(evaluators.iter().collect(), &base, &SeabedSurfaceConfig::default()).expect("site");
        let smoothing_m = 2.0 * site.grid().cell_m();
        let fit = site.fit_surfaces(&base, &[smoothing_m]).expect("fits").remove(0);
        let steps = [1e-3, 1e-3, 1e-5, 1e-5, 1e-4];
        let mut perturbed = [base; 5];
        perturbed[0].lever_arm_error_x_m += steps[0];
        perturbed[1].lever_arm_error_y_m += steps[1];
        perturbed[2].yaw_misalignment_rad += steps[2];
        perturbed[3].roll_scale += steps[3];
        perturbed[4].latency_s += steps[4];
        group.bench_with_input(BenchmarkId::new("linearize", soundings), &site, |b, site| {
            b.iter(|| {
                site.linearize(&base, &perturbed, &steps, &fit.surface, &fit.offsets_m, smoothing_m)
                    .expect("linearises")
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
