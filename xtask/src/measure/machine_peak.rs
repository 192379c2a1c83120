//! This machine's arithmetic peak for the fitness kernel's instructions:
//! `f64` vector multiplies, adds, square roots and divisions, in a `pulp`
//! dispatch (AVX-512, AVX2 or baseline, chosen at run time, as the kernel
//! is), with separate multiplies and adds (no fused multiply-add, as in the
//! kernel).
//!
//! Measures, per core and on all threads: lane operations per second for
//! independent multiply–add chains, and square roots and divisions per
//! second. `docs/performance.md` ("This machine's limit for the loop")
//! turns these into a ceiling for the exact model.
//!
//! `cargo xtask measure machine-peak [SECONDS]`

use std::hint::black_box;
use std::time::Instant;

/// Independent vector chains: enough to cover the latency of both ports.
const CHAINS: usize = 12;

#[derive(Clone, Copy)]
enum Work {
    /// `x = x·a + b` on every lane of every chain: two operations per lane.
    MulAdd,
    /// `x = sqrt(x + b)`: one square root (and an add) per lane.
    Sqrt,
    /// `x = a / (x + b)`: one division (and an add) per lane.
    Div,
}

struct Run {
    work: Work,
    steps: usize,
}

impl pulp::WithSimd for Run {
    /// (checksum, lanes per vector)
    type Output = (f64, usize);
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> (f64, usize) {
        let width = std::mem::size_of::<S::f64s>() / std::mem::size_of::<f64>();
        let mut x = [simd.splat_f64s(1.0); CHAINS];
        for (c, v) in x.iter_mut().enumerate() {
            *v = simd.splat_f64s(1.0 + c as f64 * 1e-3);
        }
        let a = simd.splat_f64s(black_box(0.999_999_9));
        let b = simd.splat_f64s(black_box(1e-7));
        match self.work {
            Work::MulAdd => {
                for _ in 0..self.steps {
                    for v in x.iter_mut() {
                        *v = simd.add_f64s(simd.mul_f64s(*v, a), b);
                    }
                }
            }
            Work::Sqrt => {
                for _ in 0..self.steps {
                    for v in x.iter_mut() {
                        *v = simd.sqrt_f64s(simd.add_f64s(*v, b));
                    }
                }
            }
            Work::Div => {
                for _ in 0..self.steps {
                    for v in x.iter_mut() {
                        *v = simd.div_f64s(a, simd.add_f64s(*v, b));
                    }
                }
            }
        }
        (x.iter().map(|v| simd.reduce_sum_f64s(*v)).sum(), width)
    }
}

/// Lane results per second of `work` on `threads` threads, each running
/// `steps` steps.
fn rate(work: Work, threads: usize, steps: usize) -> f64 {
    let start = Instant::now();
    let sums: Vec<(f64, usize)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|_| scope.spawn(move || pulp::Arch::new().dispatch(Run { work, steps })))
            .collect();
        handles.into_iter().map(|h| h.join().expect("thread")).collect()
    });
    let seconds = start.elapsed().as_secs_f64();
    let width = sums[0].1;
    black_box(sums);
    (threads * steps * CHAINS * width) as f64 / seconds
}

/// Measures each kind of work for about `seconds` per run.
pub fn run(seconds: f64) {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!(
        "instruction set: {:?}",
        if is_x86_feature_detected!("avx512f") {
            "AVX-512"
        } else if is_x86_feature_detected!("avx2") {
            "AVX2"
        } else {
            "baseline"
        }
    );
    for (name, work, per_lane) in [
        ("multiply-add chains", Work::MulAdd, 2.0),
        ("square roots", Work::Sqrt, 1.0),
        ("divisions", Work::Div, 1.0),
    ] {
        // Calibrate the step count to about `seconds` on one thread.
        let probe = 200_000;
        let one = rate(work, 1, probe);
        let steps = ((one * seconds) / CHAINS as f64).max(1.0) as usize;
        let best_one = (0..3).map(|_| rate(work, 1, steps)).fold(0.0, f64::max);
        let best_all = (0..3).map(|_| rate(work, threads, steps)).fold(0.0, f64::max);
        println!(
            "{name}: {:.1} G lane-ops/s on 1 thread, {:.1} G on {threads} threads",
            best_one * per_lane / 1e9,
            best_all * per_lane / 1e9
        );
    }
}
