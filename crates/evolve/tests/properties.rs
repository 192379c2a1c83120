//! Property tests of both strategies on random boxes and a nasty cost
//! (multimodal, with a NaN region): results stay in bounds, are
//! reproducible, independent of parallelism, and the reported best cost
//! never increases.

use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use wobble_evolve::{
    Algorithm, CmaEs, DifferentialEvolution, FnProblem, GenerationReport, GeneticAlgorithm, NoObserver, Parallelism,
    SearchResult, Strategy as _, Termination, observer_fn,
};

/// A bumpy cost, NaN on part of the box, on the given bounds.
fn problem(bounds: Vec<(f64, f64)>) -> FnProblem<impl Fn(&[f64]) -> f64 + Sync> {
    let centre: Vec<f64> = bounds.iter().map(|(lo, hi)| lo + 0.3 * (hi - lo)).collect();
    let nan_above = bounds[0].0 + 0.9 * (bounds[0].1 - bounds[0].0);
    FnProblem::new(bounds, move |x: &[f64]| {
        if x[0] > nan_above {
            return f64::NAN;
        }
        x.iter()
            .zip(&centre)
            .map(|(v, c)| (v - c).powi(2) + 0.1 * (1.0 - (5.0 * (v - c)).cos()))
            .sum()
    })
}

fn bounds_strategy() -> impl Strategy<Value = Vec<(f64, f64)>> {
    prop::collection::vec((-100.0..100.0f64, 0.0..50.0f64), 1..5).prop_map(|v| {
        v.into_iter()
            .enumerate()
            // Every third parameter with zero width: fixed parameters.
            .map(|(i, (lo, w))| if i % 3 == 2 { (lo, lo) } else { (lo, lo + w) })
            .collect()
    })
}

/// Strategy `which` (0 = GA, 1 = DE, 2 = CMA-ES) with a small population.
fn algorithm(which: usize, parallelism: Parallelism) -> Algorithm {
    match which {
        0 => GeneticAlgorithm::default()
            .with_population_size(12)
            .with_parallelism(parallelism)
            .into(),
        1 => DifferentialEvolution::default()
            .with_population_size(12)
            .with_parallelism(parallelism)
            .into(),
        _ => CmaEs::default()
            .with_population_size(12)
            .with_parallelism(parallelism)
            .into(),
    }
}

fn run(alg: &Algorithm, bounds: &[(f64, f64)], seed: u64) -> SearchResult {
    let termination = Termination::new(15);
    alg.minimize(
        &problem(bounds.to_vec()),
        &mut ChaCha8Rng::seed_from_u64(seed),
        &termination,
        &mut NoObserver,
    )
    .expect("valid problem")
}

fn same(a: &SearchResult, b: &SearchResult) -> bool {
    a.best_cost.to_bits() == b.best_cost.to_bits()
        && a.best_x.len() == b.best_x.len()
        && a.best_x.iter().zip(&b.best_x).all(|(x, y)| x.to_bits() == y.to_bits())
        && a.evaluations == b.evaluations
        && a.generations == b.generations
        && a.stopped_because == b.stopped_because
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]

    #[test]
    fn result_within_bounds(bounds in bounds_strategy(), seed in any::<u64>(), which in 0..3usize) {
        let r = run(&algorithm(which, Parallelism::Serial), &bounds, seed);
        prop_assert_eq!(r.best_x.len(), bounds.len());
        for (x, (lo, hi)) in r.best_x.iter().zip(&bounds) {
            prop_assert!(lo <= x && x <= hi, "{} not in [{}, {}]", x, lo, hi);
        }
        prop_assert!(!r.best_cost.is_nan());
    }

    #[test]
    fn same_seed_same_result(bounds in bounds_strategy(), seed in any::<u64>(), which in 0..3usize) {
        let alg = algorithm(which, Parallelism::Serial);
        prop_assert!(same(&run(&alg, &bounds, seed), &run(&alg, &bounds, seed)));
    }

    #[test]
    fn serial_equals_rayon(bounds in bounds_strategy(), seed in any::<u64>(), which in 0..3usize) {
        let serial = run(&algorithm(which, Parallelism::Serial), &bounds, seed);
        let rayon = run(&algorithm(which, Parallelism::Rayon), &bounds, seed);
        prop_assert!(same(&serial, &rayon), "{:?} vs {:?}", serial, rayon);
    }

    #[test]
    fn best_cost_never_increases(bounds in bounds_strategy(), seed in any::<u64>(), which in 0..3usize) {
        let mut reports = Vec::new();
        let mut obs = observer_fn(|r: &GenerationReport<'_>| {
            reports.push((r.generation, r.evaluations, r.best_cost, r.best_x.to_vec()));
        });
        let result = algorithm(which, Parallelism::Serial)
            .minimize(
                &problem(bounds.clone()),
                &mut ChaCha8Rng::seed_from_u64(seed),
                &Termination::new(15),
                &mut obs,
            )
            .expect("valid problem");
        prop_assert_eq!(reports.len(), 16);
        for (g, w) in reports.windows(2).enumerate() {
            prop_assert_eq!(w[0].0, g);
            prop_assert!(w[1].1 > w[0].1);
            prop_assert!(w[1].2 <= w[0].2);
        }
        let last = reports.last().expect("16 reports");
        prop_assert_eq!(last.2.to_bits(), result.best_cost.to_bits());
        prop_assert_eq!(&last.3, &result.best_x);
        prop_assert_eq!(last.1, result.evaluations);
    }
}

#[test]
fn serial_equals_rayon_on_a_long_run() {
    // A longer deterministic check with the default population sizes.
    let bounds = vec![(-3.0, 4.0); 6];
    for which in 0..3 {
        let make = |p| -> Algorithm {
            match which {
                0 => GeneticAlgorithm::default().with_parallelism(p).into(),
                1 => DifferentialEvolution::default().with_parallelism(p).into(),
                _ => CmaEs::default().with_population_size(24).with_parallelism(p).into(),
            }
        };
        let t = Termination::new(60);
        let p = problem(bounds.clone());
        let a = make(Parallelism::Serial)
            .minimize(&p, &mut ChaCha8Rng::seed_from_u64(99), &t, &mut NoObserver)
            .expect("valid");
        let b = make(Parallelism::Rayon)
            .minimize(&p, &mut ChaCha8Rng::seed_from_u64(99), &t, &mut NoObserver)
            .expect("valid");
        assert!(same(&a, &b), "strategy {which}: {a:?} vs {b:?}");
    }
}
