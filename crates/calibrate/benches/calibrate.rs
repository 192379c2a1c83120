//! A complete calibration (global search + refinement) of the combined case
//! at 10^5 and 5·10^5 soundings. Run: `cargo bench -p wobble-calibrate`.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::time::Duration;
use wobble_calibrate::{CalibrationConfig, calibrate};
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, simulate};

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("calibration");
    group.sample_size(10).measurement_time(Duration::from_secs(20));
    let truth = ErrorParameters {
        latency_s: 0.010,
        roll_scale: 1.02,
        yaw_misalignment_rad: 2f64.to_radians(),
        lever_arm_error_x_m: 0.5,
        lever_arm_error_y_m: 0.5,
    };
    for soundings in [100_000usize, 500_000] {
        let sim = simulate(&SimConfig {
            pings: soundings / 250,
            errors: truth,
            ..SimConfig::default()
        })
        .expect("sim");
        group.throughput(Throughput::Elements(sim.survey.beam_count() as u64));
        group.bench_with_input(BenchmarkId::new("combined_case", soundings), &sim.survey, |b, s| {
            b.iter(|| calibrate(s, &CalibrationConfig::default(), &mut |_| {}).expect("calibrates"))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
