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
    let truth = ErrorParameters::PAPER_COMBINED;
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
