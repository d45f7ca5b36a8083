//! The seed's genetic algorithm (SPEC §7) with DEAP's operators.

use std::cmp::Ordering;
use std::collections::HashMap;

use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::objective::Objective;
use crate::plan::{
    Limit, Plan, PlanContext, PlanError, Planner, Stop, TOUR_OBJECTIVES, bad_option,
    check_time_limit,
};
use crate::planners::greedy::complete_greedily;
use crate::problem::Problem;
use crate::rng;

/// Default population size (SPEC §7: 100 × 100 generations ≈ the seed's budget).
pub const DEFAULT_GA_POPULATION: usize = 100;
/// Default number of generations (SPEC §7).
pub const DEFAULT_GA_GENERATIONS: usize = 100;
/// Default probability that a pair of offspring is mated with `cxOrdered` (`cxpb` of DEAP's
/// `eaSimple`; 0.7 as in DEAP's TSP example, `examples/ga/tsp.py`).
pub const DEFAULT_GA_CROSSOVER_PROB: f64 = 0.7;
/// Default probability that an offspring is mutated with `mutShuffleIndexes` (`mutpb`; 0.2 as
/// in DEAP's TSP example).
pub const DEFAULT_GA_MUTATION_PROB: f64 = 0.2;
/// Default per-gene swap probability of `mutShuffleIndexes` (`indpb`; 0.05 as in DEAP's TSP
/// example).
pub const DEFAULT_GA_SHUFFLE_INDPB: f64 = 0.05;
/// Default probability that an offspring is reversed (the flip mutation). DEAP has no such
/// operator and the seed's value is not known: 0.05 makes it a rare, large move.
pub const DEFAULT_GA_FLIP_PROB: f64 = 0.05;
/// Default tournament size of `selTournament` (3 as in DEAP's TSP example).
pub const DEFAULT_GA_TOURNAMENT: usize = 3;
/// Default number of elites copied unchanged into the next generation (DEAP's `eaSimple` has
/// none; SPEC §7 allows elitism, and one elite keeps the best order in the population).
pub const DEFAULT_GA_ELITE: usize = 1;

/// Permutation GA, DEAP `eaSimple` style with elitism. Each generation: the `elite` best
/// individuals pass unchanged; the rest of the next population is chosen by tournament
/// (`selTournament`, with replacement), cloned, mated in consecutive pairs with ordered
/// crossover (`cxOrdered`) with probability `crossover_prob`, then each offspring is mutated
/// with `mutShuffleIndexes(indpb = shuffle_indpb)` with probability `mutation_prob` and
/// reversed with probability `flip_prob`.
///
/// Fitness is the TTR of the order flown by the model (lower is better); an order with an
/// infeasible leg ranks below every feasible one, by fewer legs missing and then by earlier
/// arrival, so the search can climb out of infeasible regions. Scores are memoised by
/// chromosome and computed in parallel; all random draws are made in one thread from one
/// seeded stream, so a seed gives the same plan whatever the number of threads (unless
/// `time_limit_s` stops it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaPlanner {
    /// Individuals per generation, ≥ 2 (default [`DEFAULT_GA_POPULATION`]).
    pub population: usize,
    /// Generations after the initial population (default [`DEFAULT_GA_GENERATIONS`]).
    pub generations: usize,
    /// Pair mating probability, in [0, 1] (default [`DEFAULT_GA_CROSSOVER_PROB`]).
    pub crossover_prob: f64,
    /// Shuffle-mutation probability per offspring, in [0, 1] (default
    /// [`DEFAULT_GA_MUTATION_PROB`]).
    pub mutation_prob: f64,
    /// Per-gene swap probability of the shuffle mutation, in [0, 1] (default
    /// [`DEFAULT_GA_SHUFFLE_INDPB`]).
    pub shuffle_indpb: f64,
    /// Reversal probability per offspring, in [0, 1] (default [`DEFAULT_GA_FLIP_PROB`]).
    pub flip_prob: f64,
    /// Tournament size, ≥ 1 (default [`DEFAULT_GA_TOURNAMENT`]).
    pub tournament_size: usize,
    /// Elites per generation, < population (default [`DEFAULT_GA_ELITE`]).
    pub elite: usize,
    /// Put the greedy tour into the initial population (default false: all random, as the
    /// seed's GA).
    pub seed_with_greedy: bool,
    /// Stop after the generation in which the oracle has computed this many new legs
    /// (deterministic: an equal-work budget; default none).
    pub max_new_legs: Option<u64>,
    /// Stop after the generation in which this much wall-clock time has passed, s (an
    /// equal-wall-clock budget; makes the result depend on the machine; default none).
    pub time_limit_s: Option<f64>,
}

impl Default for GaPlanner {
    fn default() -> Self {
        Self {
            population: DEFAULT_GA_POPULATION,
            generations: DEFAULT_GA_GENERATIONS,
            crossover_prob: DEFAULT_GA_CROSSOVER_PROB,
            mutation_prob: DEFAULT_GA_MUTATION_PROB,
            shuffle_indpb: DEFAULT_GA_SHUFFLE_INDPB,
            flip_prob: DEFAULT_GA_FLIP_PROB,
            tournament_size: DEFAULT_GA_TOURNAMENT,
            elite: DEFAULT_GA_ELITE,
            seed_with_greedy: false,
            max_new_legs: None,
            time_limit_s: None,
        }
    }
}

/// Lower is better: legs that could not be flown, then arrival at the last flown object.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Fitness {
    missing: usize,
    time_s: f64,
}

impl Fitness {
    fn cmp(&self, other: &Self) -> Ordering {
        self.missing
            .cmp(&other.missing)
            .then(self.time_s.total_cmp(&other.time_s))
    }
}

type Individual = (Vec<usize>, Fitness);

/// DEAP's `cxOrdered` for one child: `p2`'s genes at positions `a..=b`, the other positions
/// filled from `b + 1` on (wrapping) with `p1`'s remaining genes in `p1`'s order from `b + 1`.
pub(crate) fn ordered_crossover(p1: &[usize], p2: &[usize], a: usize, b: usize) -> Vec<usize> {
    let n = p1.len();
    let mut in_segment = vec![false; n];
    for &g in &p2[a..=b] {
        in_segment[g] = true;
    }
    let mut child = p1.to_vec();
    child[a..=b].copy_from_slice(&p2[a..=b]);
    let mut k = (b + 1) % n;
    for i in 0..n {
        let g = p1[(b + 1 + i) % n];
        if !in_segment[g] {
            child[k] = g;
            k = (k + 1) % n;
        }
    }
    child
}

/// DEAP's `mutShuffleIndexes`: each position, with probability `indpb`, swaps with another
/// uniformly chosen position.
fn shuffle_indexes(r: &mut ChaCha8Rng, ind: &mut [usize], indpb: f64) {
    let n = ind.len();
    for i in 0..n {
        if rng::chance(r, indpb) {
            let mut j = rng::below(r, n - 1);
            if j >= i {
                j += 1;
            }
            ind.swap(i, j);
        }
    }
}

fn check_prob(name: &'static str, p: f64) -> Result<(), PlanError> {
    if (0.0..=1.0).contains(&p) {
        Ok(())
    } else {
        Err(bad_option(
            "ga",
            name,
            format!("{p} is not a probability in [0, 1]"),
        ))
    }
}

impl GaPlanner {
    /// Rejects option values it cannot run with.
    pub fn validate(&self) -> Result<(), PlanError> {
        if self.population < 2 {
            return Err(bad_option("ga", "population", "must be at least 2".into()));
        }
        if self.tournament_size == 0 {
            return Err(bad_option(
                "ga",
                "tournament_size",
                "must be at least 1".into(),
            ));
        }
        if self.elite >= self.population {
            return Err(bad_option(
                "ga",
                "elite",
                format!("must be below the population ({})", self.population),
            ));
        }
        check_prob("crossover_prob", self.crossover_prob)?;
        check_prob("mutation_prob", self.mutation_prob)?;
        check_prob("shuffle_indpb", self.shuffle_indpb)?;
        check_prob("flip_prob", self.flip_prob)?;
        check_time_limit("ga", self.time_limit_s)
    }

    fn select(&self, r: &mut ChaCha8Rng, pop: &[Individual]) -> usize {
        let mut best = rng::below(r, pop.len());
        for _ in 1..self.tournament_size {
            let i = rng::below(r, pop.len());
            if pop[i].1.cmp(&pop[best].1) == Ordering::Less {
                best = i;
            }
        }
        best
    }
}

/// Scores chromosomes not seen before (in parallel), then returns every chromosome's fitness.
fn evaluate(
    ctx: &PlanContext<'_>,
    memo: &mut HashMap<Vec<usize>, Fitness>,
    chromosomes: Vec<Vec<usize>>,
) -> Result<Vec<Individual>, PlanError> {
    let mut fresh: Vec<&Vec<usize>> = Vec::new();
    let mut queued = std::collections::HashSet::new();
    for c in &chromosomes {
        if !memo.contains_key(c) && queued.insert(c) {
            fresh.push(c);
        }
    }
    // Past the time limit, the chromosomes not yet scored are left out (the limit bounds the
    // whole planner, not only the start of each generation).
    let scores = fresh
        .par_iter()
        .map(|c| {
            if ctx.out_of_time() {
                return Ok(None);
            }
            let w = ctx.walk(Stop::START, c, 0, f64::INFINITY)?;
            Ok(Some(Fitness {
                missing: c.len() - w.done,
                time_s: w.stop.arrive_s,
            }))
        })
        .collect::<Result<Vec<_>, PlanError>>()?;
    for (c, f) in fresh.into_iter().zip(scores) {
        if let Some(f) = f {
            memo.insert(c.clone(), f);
        }
    }
    Ok(chromosomes
        .into_iter()
        .filter_map(|c| {
            let f = *memo.get(&c)?;
            Some((c, f))
        })
        .collect())
}

/// The fittest individual (the first of equals).
fn best_of(pop: &[Individual]) -> Individual {
    let mut b = 0;
    for i in 1..pop.len() {
        if pop[i].1.cmp(&pop[b].1) == Ordering::Less {
            b = i;
        }
    }
    pop[b].clone()
}

impl GaPlanner {
    /// Greedy's tour (with `seed_with_greedy`, when it has one in time) and random
    /// permutations.
    fn initial_population(
        &self,
        ctx: &PlanContext<'_>,
        r: &mut ChaCha8Rng,
    ) -> Result<Vec<Vec<usize>>, PlanError> {
        let n = ctx.n;
        let mut initial = Vec::with_capacity(self.population);
        if self.seed_with_greedy {
            let mut order = Vec::with_capacity(n);
            let mut unvisited: Vec<usize> = (0..n).collect();
            match complete_greedily(ctx, Stop::START, &mut order, &mut unvisited) {
                Ok(true) => initial.push(order),
                // No time for the greedy seed: the population starts random.
                Ok(false) | Err(PlanError::TimeLimit { .. }) => {}
                Err(e) => return Err(e),
            }
        }
        while initial.len() < self.population {
            initial.push(rng::permutation(r, n));
        }
        Ok(initial)
    }

    /// One generation's offspring (DEAP's eaSimple order): tournament selection, then ordered
    /// crossover of pairs, then shuffle and flip mutations.
    fn breed(&self, r: &mut ChaCha8Rng, pop: &[Individual], n: usize) -> Vec<Vec<usize>> {
        let mut offspring: Vec<Vec<usize>> = (0..self.population - self.elite)
            .map(|_| pop[self.select(r, pop)].0.clone())
            .collect();
        for i in (1..offspring.len()).step_by(2) {
            if rng::chance(r, self.crossover_prob) {
                let mut a = rng::below(r, n);
                let mut b = rng::below(r, n - 1);
                if b >= a {
                    b += 1;
                }
                if a > b {
                    std::mem::swap(&mut a, &mut b);
                }
                let c1 = ordered_crossover(&offspring[i - 1], &offspring[i], a, b);
                let c2 = ordered_crossover(&offspring[i], &offspring[i - 1], a, b);
                offspring[i - 1] = c1;
                offspring[i] = c2;
            }
        }
        for ind in &mut offspring {
            if rng::chance(r, self.mutation_prob) {
                shuffle_indexes(r, ind, self.shuffle_indpb);
            }
            if rng::chance(r, self.flip_prob) {
                ind.reverse();
            }
        }
        offspring
    }
}

impl Planner for GaPlanner {
    fn name(&self) -> String {
        "ga".into()
    }

    fn objectives(&self) -> &'static [Objective] {
        TOUR_OBJECTIVES
    }

    fn plan(&self, problem: &Problem, seed: u64) -> Result<Plan, PlanError> {
        self.validate()?;
        let ctx = PlanContext::new(problem, self.time_limit_s);
        let n = ctx.n;
        if n < 2 {
            // One order only; nothing to evolve.
            let order: Vec<usize> = (0..n).collect();
            let w = ctx.walk(Stop::START, &order, 0, f64::INFINITY)?;
            if !w.complete(n) {
                return Err(ctx.infeasible("ga", "the only order has an infeasible leg"));
            }
            return ctx.finish(self.name(), order, None, None);
        }
        let mut r = rng::rng(seed, 0);
        let mut memo: HashMap<Vec<usize>, Fitness> = HashMap::new();
        let initial = self.initial_population(&ctx, &mut r)?;
        let mut pop = evaluate(&ctx, &mut memo, initial)?;
        if pop.is_empty() {
            // The time limit struck before any tour was scored.
            return Err(ctx.time_limit_error("ga"));
        }
        let mut best = best_of(&pop);
        let mut stopped_by = None;

        for _ in 0..self.generations {
            if ctx.out_of_time() {
                stopped_by = Some(Limit::TimeLimit);
                break;
            }
            if self.max_new_legs.is_some_and(|m| ctx.new_legs() >= m) {
                stopped_by = Some(Limit::LegBudget);
                break;
            }
            // Elites: the best individuals, ties by position (a stable sort).
            let mut ranked: Vec<usize> = (0..pop.len()).collect();
            ranked.sort_by(|&a, &b| pop[a].1.cmp(&pop[b].1));
            let elites: Vec<Individual> = ranked[..self.elite.min(ranked.len())]
                .iter()
                .map(|&i| pop[i].clone())
                .collect();

            let offspring = self.breed(&mut r, &pop, n);
            let mut next = elites;
            next.extend(evaluate(&ctx, &mut memo, offspring)?);
            if next.len() < self.population {
                // Part of the generation was left out at the time limit.
                stopped_by = Some(Limit::TimeLimit);
            }
            pop = next;
            let gen_best = best_of(&pop);
            if gen_best.1.cmp(&best.1) == Ordering::Less {
                best = gen_best;
            }
            if stopped_by.is_some() {
                break;
            }
        }
        if best.1.missing > 0 {
            return Err(ctx.infeasible(
                "ga",
                format!(
                    "no individual flew every leg (the best missed {} of {n})",
                    best.1.missing
                ),
            ));
        }
        ctx.finish(self.name(), best.0, None, stopped_by)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ordered_crossover_matches_deap() {
        // DEAP: cxOrdered([0..8], [7,6,...,0]) with a=2, b=4 (inclusive).
        let p1: Vec<usize> = (0..8).collect();
        let p2: Vec<usize> = (0..8).rev().collect();
        let c1 = ordered_crossover(&p1, &p2, 2, 4);
        // Segment of p2 at 2..=4 is [5, 4, 3]; p1's other genes from position 5 on, wrapping:
        // 5,6,7,0,1,2,3,4 minus {5,4,3} = 6,7,0,1,2 written at positions 5,6,7,0,1.
        assert_eq!(c1, vec![1, 2, 5, 4, 3, 6, 7, 0]);
        let c2 = ordered_crossover(&p2, &p1, 2, 4);
        assert_eq!(c2, vec![6, 5, 2, 3, 4, 1, 0, 7]);
    }

    #[test]
    fn mutation_keeps_a_permutation() {
        let mut r = rng::rng(1, 0);
        let mut ind: Vec<usize> = (0..10).collect();
        for _ in 0..200 {
            shuffle_indexes(&mut r, &mut ind, 0.3);
        }
        let mut s = ind.clone();
        s.sort_unstable();
        assert_eq!(s, (0..10).collect::<Vec<_>>());
        assert_ne!(ind, (0..10).collect::<Vec<_>>());
    }
}
