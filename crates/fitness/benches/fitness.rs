//! One fitness evaluation of the full five-parameter model over 10^4 … 10^7
//! soundings (set WOBBLE_BENCH_MAX to cap), prepared path beside the
//! reference path. Throughput is reported in soundings (= sounding·evaluations
//! per second). Run: `cargo bench -p wobble-fitness --bench fitness`.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::time::Duration;
use wobble_fitness::{FitnessEvaluator, SelectionConfig, SurfaceKind, reference, select_soundings};
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, simulate};

fn candidate() -> ErrorParameters {
    ErrorParameters {
        latency_s: 0.01,
        roll_scale: 1.02,
        yaw_misalignment_rad: 0.035,
        lever_arm_error_x_m: 0.5,
        lever_arm_error_y_m: 0.5,
        ..Default::default()
    }
}

fn bench(c: &mut Criterion) {
    let max: usize = std::env::var("WOBBLE_BENCH_MAX")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10_000_000);
    let mut group = c.benchmark_group("fitness_eval");
    group.sample_size(10).measurement_time(Duration::from_secs(5));
    for soundings in [10_000usize, 100_000, 1_000_000, 10_000_000] {
        if soundings > max {
            continue;
        }
        let pings = soundings.div_ceil(256);
        let sim = simulate(&SimConfig {
            pings,
            dropout_fraction: 0.0,
            ..SimConfig::default()
        })
        .expect("sim");
        let (selected, _) = select_soundings(&sim.survey, &SelectionConfig::default());
        let selected = &selected[..soundings.min(selected.len())];
        let eval = FitnessEvaluator::from_soundings(&sim.survey, selected, SurfaceKind::Plane, 0.06).expect("prep");
        group.throughput(Throughput::Elements(eval.len() as u64));
        group.bench_with_input(BenchmarkId::new("prepared", soundings), &eval, |b, e| {
            b.iter(|| e.rms_m(&candidate()))
        });
        if soundings <= 100_000 {
            group.bench_with_input(BenchmarkId::new("reference", soundings), &selected, |b, s| {
                b.iter(|| {
                    reference::residuals(&sim.survey, &candidate(), s, SurfaceKind::Plane)
                        .expect("solves")
                        .rms_m
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
