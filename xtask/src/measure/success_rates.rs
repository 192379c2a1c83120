//! Measures success rates of the strategies of `wobble-evolve` on the
//! standard functions over many seeds (the numbers quoted in its README).
//!
//! ```text
//! cargo xtask measure success-rates [SEEDS]
//! ```
//!
//! Seeds are `0..seeds` (default 100) for `ChaCha8Rng::seed_from_u64`;
//! `wobble-evolve`'s tests use seeds `0..20` with the same settings.

use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use wobble_evolve::standard_functions::{Rastrigin, Rosenbrock, Sphere};
use wobble_evolve::{
    CmaEs, DeVariant, DifferentialEvolution, GeneticAlgorithm, NoObserver, Parallelism, Problem, Strategy, Termination,
};

fn measure<S: Strategy, P: Problem>(
    name: &str,
    strategy: &S,
    problem: &P,
    termination: &Termination,
    target: f64,
    seeds: u64,
) {
    let start = Instant::now();
    let mut successes = 0;
    let mut evaluations = 0usize;
    let mut worst = 0.0f64;
    for seed in 0..seeds {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        match strategy.minimize(problem, &mut rng, termination, &mut NoObserver) {
            Ok(r) => {
                if r.best_cost < target {
                    successes += 1;
                }
                evaluations += r.evaluations;
                worst = worst.max(r.best_cost);
            }
            Err(e) => {
                eprintln!("{name}: {e}");
                return;
            }
        }
    }
    println!(
        "{name:<44} {successes:>4}/{seeds:<4} mean evals {:>8}  worst {worst:9.2e}  {:6.1} ms",
        evaluations / seeds.max(1) as usize,
        start.elapsed().as_secs_f64() * 1e3
    );
}

/// Runs every strategy on every standard function over seeds `0..seeds`.
pub fn run(seeds: u64) {
    for (vname, variant) in [
        ("rand/1/bin", DeVariant::Rand1Bin),
        ("best/1/bin", DeVariant::Best1Bin),
        ("current-to-best/1/bin", DeVariant::CurrentToBest1Bin),
    ] {
        let de = DifferentialEvolution::default()
            .with_variant(variant)
            .with_parallelism(Parallelism::Serial);
        measure(
            &format!("DE {vname} sphere 5-D < 1e-8"),
            &de,
            &Sphere::new(5),
            &Termination::new(1000).with_cost_threshold(1e-9),
            1e-8,
            seeds,
        );
        measure(
            &format!("DE {vname} rosenbrock 2-D < 1e-6"),
            &de,
            &Rosenbrock::new(2),
            &Termination::new(1000).with_cost_threshold(1e-7),
            1e-6,
            seeds,
        );
        measure(
            &format!("DE {vname} rosenbrock 5-D < 1e-6"),
            &de,
            &Rosenbrock::new(5),
            &Termination::new(4000).with_cost_threshold(1e-7),
            1e-6,
            seeds,
        );
        measure(
            &format!("DE {vname} rastrigin 2-D < 1e-6"),
            &de,
            &Rastrigin::new(2),
            &Termination::new(1000).with_cost_threshold(1e-7),
            1e-6,
            seeds,
        );
    }
    let cma = CmaEs::default().with_parallelism(Parallelism::Serial);
    measure(
        "CMA-ES sphere 5-D < 1e-8",
        &cma,
        &Sphere::new(5),
        &Termination::new(1000).with_cost_threshold(1e-9),
        1e-8,
        seeds,
    );
    measure(
        "CMA-ES rosenbrock 2-D < 1e-6",
        &cma,
        &Rosenbrock::new(2),
        &Termination::new(1000).with_cost_threshold(1e-7),
        1e-6,
        seeds,
    );
    measure(
        "CMA-ES rosenbrock 5-D < 1e-6",
        &cma,
        &Rosenbrock::new(5),
        &Termination::new(4000).with_cost_threshold(1e-7),
        1e-6,
        seeds,
    );
    measure(
        "CMA-ES rastrigin 2-D < 1e-6",
        &cma,
        &Rastrigin::new(2),
        &Termination::new(1000).with_cost_threshold(1e-7),
        1e-6,
        seeds,
    );
    let ga = GeneticAlgorithm::default().with_parallelism(Parallelism::Serial);
    measure(
        "GA default sphere 5-D < 1e-3 (100 gens)",
        &ga,
        &Sphere::new(5),
        &Termination::default(),
        1e-3,
        seeds,
    );
}
