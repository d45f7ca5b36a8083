//! Campaign GA and local search: both search over priority orders of all candidates, decoded
//! into a subset and an order by [`decode`].

use std::collections::HashMap;

use serde::{Deserialize, Serialize};

use super::greedy::greedy_from;
use super::{Campaign, CampaignPlan, CampaignState, Dest, trim_depot};
use crate::objective::Objective;
use crate::plan::{
    Limit, PlanContext, PlanError, Planner, SUBSET_OBJECTIVES, bad_option, check_time_limit,
};
use crate::rng::{below, chance, rng, shuffle};

/// A priority order of all candidates as a campaign: walk it, visiting each object whose leg
/// fits; when one does not fit for lack of budget and refuelling is on, a depot stop is tried
/// before it. Objects that do not fit are skipped (a later one may). Every subset and order is
/// the decoding of some priority order (the order itself, then the rest).
pub(crate) fn decode(
    campaign: &Campaign,
    ctx: &PlanContext,
    order: &[usize],
) -> Result<CampaignState, PlanError> {
    ctx.count_tour();
    let mut state = campaign.start();
    for &j in order {
        if let Some(next) = campaign.step(ctx, &state, Dest::Object(j))? {
            state = next;
            continue;
        }
        if campaign.refuels()
            && state.dv_since_refuel_km_s > 0.0
            && let Some(refuelled) = campaign.step(ctx, &state, Dest::Depot)?
            && let Some(next) = campaign.step(ctx, &refuelled, Dest::Object(j))?
        {
            state = next;
        }
    }
    Ok(state)
}

/// A priority order that decodes to `state`'s stops first, then the other objects by index.
fn order_of(campaign: &Campaign, state: &CampaignState) -> Vec<usize> {
    let mut order = state.sequence();
    order.extend((0..campaign.len()).filter(|j| !state.visited[*j]));
    order
}

/// Options of [`CampaignGa`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CampaignGaOptions {
    pub population: usize,
    pub generations: usize,
    /// Probability of a mutation (one insertion move) per child.
    pub mutation_rate: f64,
    /// Tournament size of parent selection.
    pub tournament: usize,
    /// Wall-clock limit, s (`null`: none); the plan says when it stopped the search.
    pub time_limit_s: Option<f64>,
}

impl Default for CampaignGaOptions {
    fn default() -> Self {
        Self {
            population: 24,
            generations: 40,
            mutation_rate: 0.5,
            tournament: 3,
            time_limit_s: None,
        }
    }
}

impl CampaignGaOptions {
    pub fn validate(&self) -> Result<(), PlanError> {
        if !(2..=10_000).contains(&self.population) {
            return Err(bad_option(
                "ga",
                "population",
                format!("{} must be in 2..=10000", self.population),
            ));
        }
        if self.generations > 100_000 {
            return Err(bad_option(
                "ga",
                "generations",
                format!("{} must be at most 100000", self.generations),
            ));
        }
        if !(0.0..=1.0).contains(&self.mutation_rate) {
            return Err(bad_option(
                "ga",
                "mutation_rate",
                format!("{} must be in [0, 1]", self.mutation_rate),
            ));
        }
        if !(1..=self.population).contains(&self.tournament) {
            return Err(bad_option(
                "ga",
                "tournament",
                format!("{} must be in 1..=population", self.tournament),
            ));
        }
        check_time_limit("ga", self.time_limit_s)
    }
}

/// A genetic algorithm over priority orders ([`decode`]): the population starts with greedy's
/// plan and shuffles of it; children come from order crossover (OX1) of two tournament
/// winners and, at `mutation_rate`, an insertion move; the best half of parents and children
/// survive (elitist). Decodings are memoised by order. Deterministic for a seed.
#[derive(Debug, Clone, Copy, Default)]
pub struct CampaignGa {
    pub options: CampaignGaOptions,
}

struct Scored {
    order: Vec<usize>,
    state: CampaignState,
}

fn better(objective: Objective, a: &CampaignState, b: &CampaignState) -> std::cmp::Ordering {
    if objective.beats(&a.outcome(), &b.outcome()) {
        std::cmp::Ordering::Less
    } else if objective.beats(&b.outcome(), &a.outcome()) {
        std::cmp::Ordering::Greater
    } else {
        std::cmp::Ordering::Equal
    }
}

/// OX1 crossover: a slice of `a` in place, the rest in `b`'s order.
fn order_crossover(a: &[usize], b: &[usize], lo: usize, hi: usize) -> Vec<usize> {
    let n = a.len();
    let mut taken = vec![false; n.max(a.iter().copied().max().map_or(0, |m| m + 1))];
    let mut child = vec![usize::MAX; n];
    for k in lo..hi {
        child[k] = a[k];
        taken[a[k]] = true;
    }
    let mut fill = b.iter().filter(|x| !taken[**x]);
    for slot in child.iter_mut() {
        if *slot == usize::MAX
            && let Some(&x) = fill.next()
        {
            *slot = x;
        }
    }
    child
}

/// Moves the element at `from` to position `to`.
fn insertion_move(order: &mut Vec<usize>, from: usize, to: usize) {
    let x = order.remove(from);
    order.insert(to.min(order.len()), x);
}

impl Planner for CampaignGa {
    fn name(&self) -> String {
        "ga".into()
    }

    fn objectives(&self) -> &'static [Objective] {
        SUBSET_OBJECTIVES
    }

    fn plan(&self, campaign: &Campaign, seed: u64) -> Result<CampaignPlan, PlanError> {
        let o = self.options;
        let ctx = PlanContext::new(campaign, o.time_limit_s);
        let n = campaign.len();
        let mut r = rng(seed, 0x6761);
        let mut memo: HashMap<Vec<usize>, CampaignState> = HashMap::new();
        let mut score = |order: Vec<usize>, ctx: &PlanContext| -> Result<Scored, PlanError> {
            if let Some(s) = memo.get(&order) {
                return Ok(Scored {
                    order,
                    state: s.clone(),
                });
            }
            let state = decode(campaign, ctx, &order)?;
            memo.insert(order.clone(), state.clone());
            Ok(Scored { order, state })
        };
        let (greedy, _) = greedy_from(campaign, &ctx, campaign.start())?;
        let seed_order = order_of(campaign, &greedy);
        let mut population = vec![score(seed_order.clone(), &ctx)?];
        let mut stopped = None;
        while population.len() < o.population && n > 0 {
            if ctx.out_of_time() {
                stopped = Some(Limit::TimeLimit);
                break;
            }
            let mut order = seed_order.clone();
            // Half the starts keep greedy's first stops and shuffle the rest.
            let keep = if chance(&mut r, 0.5) {
                below(&mut r, greedy.visits.max(1))
            } else {
                0
            };
            shuffle(&mut r, &mut order[keep.min(n)..]);
            population.push(score(order, &ctx)?);
        }
        'generations: for _ in 0..o.generations {
            if n < 2 {
                break;
            }
            let mut children = Vec::with_capacity(population.len());
            for _ in 0..population.len() {
                if ctx.out_of_time() {
                    stopped = Some(Limit::TimeLimit);
                    break 'generations;
                }
                let child = offspring(&mut r, &population, &o, campaign);
                children.push(score(child, &ctx)?);
            }
            population.extend(children);
            population.sort_by(|a, b| {
                better(campaign.objective(), &a.state, &b.state).then_with(|| a.order.cmp(&b.order))
            });
            population.truncate(o.population);
        }
        let best = best_or_greedy(campaign, &population, greedy);
        ctx.finish_stops(self.name(), &trim_depot(best.dests()), None, stopped)
    }
}

/// A tournament of `tournament` entrants drawn by `r`: the index of the best.
fn tournament_winner(
    r: &mut rand_chacha::ChaCha8Rng,
    population: &[Scored],
    tournament: usize,
    objective: Objective,
) -> usize {
    let mut best = below(r, population.len());
    for _ in 1..tournament {
        let c = below(r, population.len());
        if better(objective, &population[c].state, &population[best].state).is_lt() {
            best = c;
        }
    }
    best
}

/// A child's order: OX1 crossover of two tournament winners over a slice drawn by `r`, then
/// at the mutation rate an insertion move.
fn offspring(
    r: &mut rand_chacha::ChaCha8Rng,
    population: &[Scored],
    o: &CampaignGaOptions,
    campaign: &Campaign,
) -> Vec<usize> {
    let (n, objective) = (campaign.len(), campaign.objective());
    let a = tournament_winner(r, population, o.tournament, objective);
    let b = tournament_winner(r, population, o.tournament, objective);
    let (mut lo, mut hi) = (below(r, n), below(r, n));
    if lo > hi {
        std::mem::swap(&mut lo, &mut hi);
    }
    let mut child = order_crossover(&population[a].order, &population[b].order, lo, hi + 1);
    if chance(r, o.mutation_rate) {
        let (from, to) = (below(r, n), below(r, n));
        insertion_move(&mut child, from, to);
    }
    child
}

/// The population's best (ties to the lesser order), or greedy's plan where it beats that.
fn best_or_greedy(
    campaign: &Campaign,
    population: &[Scored],
    greedy: CampaignState,
) -> CampaignState {
    let best = population
        .iter()
        .min_by(|a, b| {
            better(campaign.objective(), &a.state, &b.state).then_with(|| a.order.cmp(&b.order))
        })
        .map_or_else(|| campaign.start(), |s| s.state.clone());
    if campaign
        .objective()
        .beats(&greedy.outcome(), &best.outcome())
    {
        greedy
    } else {
        best
    }
}

/// Options of [`CampaignLocal`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CampaignLocalOptions {
    /// Improvement rounds at most.
    pub max_rounds: usize,
    /// Wall-clock limit, s (`null`: none); the plan says when it stopped the search.
    pub time_limit_s: Option<f64>,
}

impl Default for CampaignLocalOptions {
    fn default() -> Self {
        Self {
            max_rounds: 20,
            time_limit_s: Some(20.0),
        }
    }
}

impl CampaignLocalOptions {
    pub fn validate(&self) -> Result<(), PlanError> {
        if self.max_rounds > 100_000 {
            return Err(bad_option(
                "local",
                "max_rounds",
                format!("{} must be at most 100000", self.max_rounds),
            ));
        }
        check_time_limit("local", self.time_limit_s)
    }
}

/// Local search from greedy's plan over priority orders ([`decode`]): each round tries moving
/// every object (visited or not) to every position up to one past the visited ones, and takes
/// the best move if it beats the current plan; it stops at a local optimum, after
/// `max_rounds`, or at the time limit. Deterministic.
#[derive(Debug, Clone, Copy, Default)]
pub struct CampaignLocal {
    pub options: CampaignLocalOptions,
}

impl Planner for CampaignLocal {
    fn name(&self) -> String {
        "local".into()
    }

    fn objectives(&self) -> &'static [Objective] {
        SUBSET_OBJECTIVES
    }

    fn plan(&self, campaign: &Campaign, _seed: u64) -> Result<CampaignPlan, PlanError> {
        let ctx = PlanContext::new(campaign, self.options.time_limit_s);
        let (greedy, _) = greedy_from(campaign, &ctx, campaign.start())?;
        let mut order = order_of(campaign, &greedy);
        let mut current = decode(campaign, &ctx, &order)?;
        if campaign
            .objective()
            .beats(&greedy.outcome(), &current.outcome())
        {
            current = greedy;
        }
        let mut stopped = None;
        'rounds: for _ in 0..self.options.max_rounds {
            let positions = current.visits + 1;
            let mut best: Option<(Vec<usize>, CampaignState)> = None;
            for from in 0..order.len() {
                for to in 0..positions.min(order.len()) {
                    if to == from {
                        continue;
                    }
                    if ctx.out_of_time() {
                        stopped = Some(Limit::TimeLimit);
                        break 'rounds;
                    }
                    let mut trial = order.clone();
                    insertion_move(&mut trial, from, to);
                    let state = decode(campaign, &ctx, &trial)?;
                    let reference = best.as_ref().map_or(&current, |b| &b.1);
                    if campaign
                        .objective()
                        .beats(&state.outcome(), &reference.outcome())
                    {
                        best = Some((trial, state));
                    }
                }
            }
            match best {
                Some((o, s)) => {
                    order = o;
                    current = s;
                }
                None => break,
            }
        }
        ctx.finish_stops(self.name(), &trim_depot(current.dests()), None, stopped)
    }
}
