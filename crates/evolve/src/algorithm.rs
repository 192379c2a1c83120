//! Choosing a strategy at run time: [`Algorithm`].

use rand::Rng;

use crate::{
    CmaEs, DifferentialEvolution, EvolveError, GeneticAlgorithm, Observer, Problem, SearchResult, Strategy, Termination,
};

/// Any of the crate's strategies, for configurations that pick one at run
/// time ([`Strategy`] itself is not object-safe). Defaults to
/// [`DifferentialEvolution`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Algorithm {
    /// The Yun et al. (2022) genetic algorithm.
    Genetic(GeneticAlgorithm),
    /// Differential evolution.
    Differential(DifferentialEvolution),
    /// CMA-ES.
    Cma(CmaEs),
}

impl Default for Algorithm {
    fn default() -> Self {
        Algorithm::Differential(DifferentialEvolution::default())
    }
}

impl From<GeneticAlgorithm> for Algorithm {
    fn from(ga: GeneticAlgorithm) -> Self {
        Algorithm::Genetic(ga)
    }
}

impl From<DifferentialEvolution> for Algorithm {
    fn from(de: DifferentialEvolution) -> Self {
        Algorithm::Differential(de)
    }
}

impl From<CmaEs> for Algorithm {
    fn from(cma: CmaEs) -> Self {
        Algorithm::Cma(cma)
    }
}

impl Strategy for Algorithm {
    fn minimize<P, R, O>(
        &self,
        problem: &P,
        rng: &mut R,
        termination: &Termination,
        observer: &mut O,
    ) -> Result<SearchResult, EvolveError>
    where
        P: Problem + ?Sized,
        R: Rng + ?Sized,
        O: Observer + ?Sized,
    {
        match self {
            Algorithm::Genetic(s) => s.minimize(problem, rng, termination, observer),
            Algorithm::Differential(s) => s.minimize(problem, rng, termination, observer),
            Algorithm::Cma(s) => s.minimize(problem, rng, termination, observer),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::NoObserver;
    use crate::standard_functions::Sphere;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn dispatches_like_the_inner_strategy() {
        let t = Termination::new(20);
        let p = Sphere::new(2);
        let ga = GeneticAlgorithm::default();
        let de = DifferentialEvolution::default();
        let direct_ga = ga.minimize(&p, &mut ChaCha8Rng::seed_from_u64(1), &t, &mut NoObserver);
        let direct_de = de.minimize(&p, &mut ChaCha8Rng::seed_from_u64(1), &t, &mut NoObserver);
        let via_ga = Algorithm::from(ga).minimize(&p, &mut ChaCha8Rng::seed_from_u64(1), &t, &mut NoObserver);
        let via_de = Algorithm::from(de).minimize(&p, &mut ChaCha8Rng::seed_from_u64(1), &t, &mut NoObserver);
        let cma = CmaEs::default();
        let direct_cma = cma.minimize(&p, &mut ChaCha8Rng::seed_from_u64(1), &t, &mut NoObserver);
        let via_cma = Algorithm::from(cma).minimize(&p, &mut ChaCha8Rng::seed_from_u64(1), &t, &mut NoObserver);
        assert_eq!(direct_cma, via_cma);
        assert_eq!(direct_ga, via_ga);
        assert_eq!(direct_de, via_de);
        assert!(matches!(Algorithm::default(), Algorithm::Differential(_)));
    }
}
