//! Success rates over seeds `0..20` (`ChaCha8Rng::seed_from_u64`). The
//! asserted thresholds sit slightly below the rates measured over 100 seeds
//! by `cargo xtask measure success-rates`
//! (see the crate README for the measured numbers).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use wobble_evolve::standard_functions::{Rastrigin, Rosenbrock, Sphere};
use wobble_evolve::{
    CmaEs, DifferentialEvolution, GeneticAlgorithm, NoObserver, Parallelism, Problem, Strategy, Termination,
};

const SEEDS: u64 = 20;

/// Number of seeds in `0..SEEDS` whose best cost is `< target`.
fn successes<S: Strategy, P: Problem>(strategy: &S, problem: &P, termination: &Termination, target: f64) -> u64 {
    (0..SEEDS)
        .filter(|&seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            strategy
                .minimize(problem, &mut rng, termination, &mut NoObserver)
                .expect("valid problem")
                .best_cost
                < target
        })
        .count() as u64
}

fn de() -> DifferentialEvolution {
    DifferentialEvolution::default().with_parallelism(Parallelism::Serial)
}

#[test]
fn de_sphere_5d() {
    let t = Termination::new(1000).with_cost_threshold(1e-9);
    let n = successes(&de(), &Sphere::new(5), &t, 1e-8);
    assert!(n >= 19, "{n}/{SEEDS}");
}

#[test]
fn de_rosenbrock_2d() {
    let t = Termination::new(1000).with_cost_threshold(1e-7);
    let n = successes(&de(), &Rosenbrock::new(2), &t, 1e-6);
    assert!(n >= 19, "{n}/{SEEDS}");
}

#[test]
fn de_rosenbrock_5d() {
    let t = Termination::new(4000).with_cost_threshold(1e-7);
    let n = successes(&de(), &Rosenbrock::new(5), &t, 1e-6);
    assert!(n >= 18, "{n}/{SEEDS}");
}

#[test]
fn de_rastrigin_2d_global_basin() {
    let t = Termination::new(1000).with_cost_threshold(1e-7);
    let n = successes(&de(), &Rastrigin::new(2), &t, 1e-6);
    assert!(n >= 18, "{n}/{SEEDS}");
}

#[test]
fn ga_sphere_5d_paper_budget() {
    let ga = GeneticAlgorithm::default().with_parallelism(Parallelism::Serial);
    let n = successes(&ga, &Sphere::new(5), &Termination::default(), 1e-3);
    assert!(n >= 18, "{n}/{SEEDS}");
}

fn cma() -> CmaEs {
    CmaEs::default().with_parallelism(Parallelism::Serial)
}

#[test]
fn cma_sphere_5d() {
    let t = Termination::new(1000).with_cost_threshold(1e-9);
    let n = successes(&cma(), &Sphere::new(5), &t, 1e-8);
    assert!(n >= 19, "{n}/{SEEDS}");
}

#[test]
fn cma_rosenbrock_2d_and_5d() {
    let t = Termination::new(1000).with_cost_threshold(1e-7);
    let n = successes(&cma(), &Rosenbrock::new(2), &t, 1e-6);
    assert!(n >= 19, "{n}/{SEEDS}");
    // Without restarts, CMA-ES with its small default population sometimes
    // settles in Rosenbrock-5-D's local minimum (cost ≈ 3.93).
    let t = Termination::new(4000).with_cost_threshold(1e-7);
    let n = successes(&cma(), &Rosenbrock::new(5), &t, 1e-6);
    assert!(n >= 15, "{n}/{SEEDS}");
}
