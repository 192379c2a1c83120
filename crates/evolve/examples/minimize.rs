//! Minimise any cost with the engine: Himmelblau's function, four equal
//! minima in the box [-5, 5]², by differential evolution and by CMA-ES,
//! each seeded by the caller so the run repeats exactly.
//!
//! `cargo run --release -p wobble-evolve --example minimize`

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use wobble_evolve::{CmaEs, DifferentialEvolution, EvolveError, FnProblem, NoObserver, Strategy, Termination};

fn himmelblau(x: &[f64]) -> f64 {
    (x[0] * x[0] + x[1] - 11.0).powi(2) + (x[0] + x[1] * x[1] - 7.0).powi(2)
}

fn main() -> Result<(), EvolveError> {
    let problem = FnProblem::new(vec![(-5.0, 5.0); 2], himmelblau);
    let termination = Termination::new(500).with_cost_threshold(1e-12);
    for seed in 0..3 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let de = DifferentialEvolution::default().minimize(&problem, &mut rng, &termination, &mut NoObserver)?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let cma = CmaEs::default().minimize(&problem, &mut rng, &termination, &mut NoObserver)?;
        for (name, result) in [("DE", de), ("CMA-ES", cma)] {
            println!(
                "{name:<6} seed {seed}: x = ({:+.6}, {:+.6}), cost {:.1e}, {} evaluations, stopped: {:?}",
                result.best_x[0], result.best_x[1], result.best_cost, result.evaluations, result.stopped_because
            );
        }
    }
    Ok(())
}
