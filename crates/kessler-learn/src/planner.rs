//! The trained policy as a planner (`ppo`), read from its policy file
//! ([`crate::policy_file`]).

use burn::tensor::Device;
use kessler_planners::{
    Objective, Plan, PlanContext, PlanError, Planner, Problem, Stop, TOUR_OBJECTIVES,
};
use kessler_transfers::LegOracle;

use kessler_planners::planners::{FixedOrder, LocalSearch};
use rayon::prelude::*;

use crate::env::action_mask;
use crate::features::{Observation, observe};
use crate::guided::{Guide, GuidedWidth, guided_next, guided_search};
use crate::policy::{
    Policy, PolicyInput, argmax_masked, masked_probabilities, sample_masked, to_f32_vec,
};
use crate::policy_file::{PolicyFile, PolicyFileError};

/// The default policy shipped with kessler: a `pointer` network trained on the train split of
/// the real Iridium 33 file, paper model (docs/ppo.md says how).
const SHIPPED_POLICY: &str = include_str!("../policies/ppo-pointer-iridium33.json");

/// The seed-faithful policy shipped with kessler (`seed-mlp`, trained with the seed's budget
/// on the same split; docs/ppo.md says how).
const SHIPPED_SEED_POLICY: &str = include_str!("../policies/ppo-paper-iridium33.json");

/// The shipped default policy (`pointer`), parsed and checked.
pub fn shipped_policy() -> Result<PolicyFile, PolicyFileError> {
    PolicyFile::from_json(SHIPPED_POLICY, "the shipped policy")
}

/// The shipped seed-faithful policy (`seed-mlp`, 10 objects), parsed and checked.
pub fn shipped_seed_policy() -> Result<PolicyFile, PolicyFileError> {
    PolicyFile::from_json(SHIPPED_SEED_POLICY, "the shipped seed-mlp policy")
}

/// How the `ppo` planner turns the policy into a tour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Decode {
    /// At each stop, the most probable valid object (one rollout, greedy's own cost).
    Greedy,
    /// `samples` rollouts drawn from the policy (the first of them the greedy one, so it is
    /// never worse than [`Decode::Greedy`]); the shortest tour wins.
    Sample { samples: usize },
    /// Beam search over the policy (Kool et al.): at each depth, the `width` partial tours of
    /// highest log-probability; the shortest complete tour wins.
    Beam { width: usize },
    /// The learned leg-time guide steering a search of `width` prefixes and `expand` exact
    /// legs a step (for 10 objects, in proportion to the size when `scale`), with greedy's
    /// tour as the incumbent when `incumbent` ([`crate::guided`]); the policy is not consulted.
    Guided(GuidedWidth),
}

/// A partial tour while decoding.
#[derive(Debug, Clone)]
struct Partial {
    stop: Stop,
    visited: Vec<bool>,
    order: Vec<usize>,
    log_prob: f64,
}

impl Partial {
    fn start(n: usize) -> Self {
        Self {
            stop: Stop::START,
            visited: vec![false; n],
            order: Vec::with_capacity(n),
            log_prob: 0.0,
        }
    }
}

/// Plans by following the policy (of any architecture), decoded as [`Decode`] says, and
/// optionally polished by the local search (`polish`).
pub struct PpoPlanner {
    policy: Box<dyn Policy>,
    device: Device,
    /// SHA-256 of the policy file's contents (empty for a policy built in memory).
    policy_digest: String,
    /// One rollout drawn from the policy instead of its most probable actions (seeded).
    pub stochastic: bool,
    pub decode: Decode,
    /// Runs the local search (swap, 2-opt, or-opt) from the decoded tour.
    pub polish: bool,
    /// Divides the logits of the sampled rollouts of [`Decode::Sample`] (> 1: more diverse
    /// samples from a sharp policy).
    pub temperature: f64,
    /// The guide of [`Decode::Guided`] (the shipped one when `None`).
    pub guide: Option<Guide>,
}

impl PpoPlanner {
    pub fn new(file: &PolicyFile) -> Result<Self, PlanError> {
        let device = Device::flex();
        let policy = file.build(&device).map_err(|message| PlanError::Other {
            planner: "ppo".into(),
            message,
        })?;
        let mut planner = Self::from_policy(policy, device);
        planner.policy_digest = serde_json::to_vec(file)
            .map(|bytes| kessler_io::digest_hex(&bytes))
            .unwrap_or_default();
        Ok(planner)
    }

    /// A planner for a policy already built on `device`.
    pub fn from_policy(policy: Box<dyn Policy>, device: Device) -> Self {
        Self {
            policy,
            device,
            policy_digest: String::new(),
            stochastic: false,
            decode: Decode::Greedy,
            polish: false,
            temperature: 1.0,
            guide: None,
        }
    }

    /// The policy's architecture.
    pub fn arch(&self) -> &'static str {
        self.policy.arch()
    }

    /// The guide of [`Decode::Guided`].
    fn guide(&self) -> Result<&Guide, PlanError> {
        self.guide.as_ref().ok_or_else(|| {
            self.error("decode=guided needs a guide (guide=default, plane or FILE)".into())
        })
    }

    fn error(&self, message: String) -> PlanError {
        PlanError::Other {
            planner: self.name(),
            message,
        }
    }

    fn check(&self, problem: &Problem) -> Result<(), PlanError> {
        if let Decode::Guided { .. } = self.decode {
            return self.guide()?.check(&self.name(), problem);
        }
        let oracle: &LegOracle = problem.oracle();
        if self.policy.observation() == Observation::Campaign {
            return Err(self.error(
                "this policy plans campaigns (SPEC §10): use it on a campaign scenario".into(),
            ));
        }
        if !self.policy.objects().admits(oracle.len()) {
            return Err(self.error(format!(
                "the {} policy plans scenarios of {} objects; this one has {}",
                self.policy.arch(),
                self.policy.objects(),
                oracle.len()
            )));
        }
        Ok(())
    }

    /// The action mask at `p` (not visited, a feasible leg and, with a finite Δv budget,
    /// within what is left of it) and the policy's unmasked logits, for every partial tour at
    /// once: features in parallel, one batched forward pass.
    #[allow(clippy::type_complexity)]
    fn evaluate(
        &self,
        ctx: &PlanContext<'_>,
        partials: &[Partial],
    ) -> Result<Vec<(Vec<bool>, Vec<f32>)>, PlanError> {
        let oracle = ctx.oracle;
        let n = oracle.len();
        let kind = self.policy.observation();
        let rows = partials
            .par_iter()
            .map(|p| {
                let mask = action_mask(ctx.problem, &p.stop, &p.visited);
                let obs = observe(
                    kind,
                    oracle,
                    p.stop.origin,
                    p.stop.ready_s,
                    &p.visited,
                    &mask,
                    n,
                )
                .map_err(|e| self.error(e.to_string()))?;
                Ok((mask, obs))
            })
            .collect::<Result<Vec<_>, PlanError>>()?;
        let (masks, obs): (Vec<Vec<bool>>, Vec<Vec<f32>>) = rows.into_iter().unzip();
        let input = PolicyInput::new(obs.concat(), &masks.concat(), partials.len(), &self.device);
        let logits = to_f32_vec(self.policy.logits(&input));
        if logits.iter().any(|x| x.is_nan()) {
            return Err(self.error("the policy gave a non-finite logit".into()));
        }
        Ok(masks
            .into_iter()
            .zip(logits.chunks(n.max(1)))
            .map(|(m, l)| (m, l.to_vec()))
            .collect())
    }

    /// Takes object `j` from `p` (None if the leg turns out infeasible).
    fn extend(
        ctx: &PlanContext<'_>,
        p: &Partial,
        j: usize,
        log_prob: f64,
    ) -> Result<Option<Partial>, PlanError> {
        let Some((stop, _)) = ctx.step(&p.stop, j)? else {
            return Ok(None);
        };
        let mut next = p.clone();
        next.stop = stop;
        next.visited[j] = true;
        next.order.push(j);
        next.log_prob += log_prob;
        Ok(Some(next))
    }

    /// `count` rollouts, the first greedy (unless `stochastic`), the others sampled.
    fn rollouts(
        &self,
        ctx: &PlanContext<'_>,
        count: usize,
        rng: &mut rand_chacha::ChaCha8Rng,
    ) -> Result<Vec<Partial>, PlanError> {
        let n = ctx.n;
        let mut live = vec![Partial::start(n); count.max(1)];
        for _ in 0..n {
            let scored = self.evaluate(ctx, &live)?;
            let mut picks = Vec::with_capacity(live.len());
            for (k, (mask, logits)) in scored.iter().enumerate() {
                let pick = if k == 0 && !self.stochastic {
                    argmax_masked(logits, mask)
                } else if self.temperature != 1.0 {
                    let scaled: Vec<f32> = logits
                        .iter()
                        .map(|&l| (f64::from(l) / self.temperature) as f32)
                        .collect();
                    sample_masked(&scaled, mask, rng)
                } else {
                    sample_masked(logits, mask, rng)
                };
                picks.push(pick.map(|j| (k, j, 0.0)));
            }
            let next = picks
                .par_iter()
                .flatten()
                .map(|&(k, j, lp)| Self::extend(ctx, &live[k], j, lp))
                .collect::<Result<Vec<_>, PlanError>>()?;
            live = next.into_iter().flatten().collect();
            if live.is_empty() {
                break;
            }
        }
        for _ in 0..count.max(1) {
            ctx.count_tour();
        }
        Ok(live)
    }

    /// Beam search over the policy's log-probabilities.
    fn beam(&self, ctx: &PlanContext<'_>, width: usize) -> Result<Vec<Partial>, PlanError> {
        let n = ctx.n;
        let mut beam = vec![Partial::start(n)];
        for _ in 0..n {
            let scored = self.evaluate(ctx, &beam)?;
            let mut children: Vec<(f64, usize, usize, f64)> = Vec::new();
            for (k, (mask, logits)) in scored.iter().enumerate() {
                let Some(p) = masked_probabilities(logits, mask) else {
                    continue;
                };
                for j in (0..n).filter(|&j| mask[j] && p[j] > 0.0) {
                    let lp = p[j].ln();
                    children.push((beam[k].log_prob + lp, k, j, lp));
                }
            }
            // Highest log-probability first; ties in a fixed order.
            children.sort_by(|a, b| b.0.total_cmp(&a.0).then((a.1, a.2).cmp(&(b.1, b.2))));
            children.truncate(width.max(1));
            let next = children
                .par_iter()
                .map(|&(_, k, j, lp)| Self::extend(ctx, &beam[k], j, lp))
                .collect::<Result<Vec<_>, PlanError>>()?;
            beam = next.into_iter().flatten().collect();
            if beam.is_empty() {
                break;
            }
        }
        for _ in 0..beam.len() {
            ctx.count_tour();
        }
        Ok(beam)
    }

    /// The policy's choice at `stop` with `visited` objects done (its most probable action,
    /// or a draw when `stochastic`); `None` when nothing is valid.
    fn choose(
        &self,
        ctx: &PlanContext<'_>,
        stop: &Stop,
        visited: &[bool],
        rng: &mut rand_chacha::ChaCha8Rng,
    ) -> Result<Option<usize>, PlanError> {
        let p = Partial {
            stop: *stop,
            visited: visited.to_vec(),
            order: Vec::new(),
            log_prob: 0.0,
        };
        let scored = self.evaluate(ctx, std::slice::from_ref(&p))?;
        Ok(scored.first().and_then(|(mask, logits)| {
            if self.stochastic {
                sample_masked(logits, mask, rng)
            } else {
                argmax_masked(logits, mask)
            }
        }))
    }
}

impl Planner for PpoPlanner {
    fn name(&self) -> String {
        let decode = match self.decode {
            Decode::Greedy if self.stochastic => "-sampled".to_string(),
            Decode::Greedy => "-greedy".to_string(),
            Decode::Sample { samples } => format!("-sample{samples}"),
            Decode::Beam { width } => format!("-beam{width}"),
            Decode::Guided { .. } => match self.guide {
                Some(Guide::PlaneAngle) => "-plane".to_string(),
                _ => String::new(),
            },
        };
        let polish = if self.polish { "+local" } else { "" };
        format!("ppo{decode}{polish}")
    }

    fn fingerprint(&self) -> String {
        let guided = match (self.decode, &self.guide) {
            (Decode::Guided(size), Some(g)) => format!(
                " width={} expand={} incumbent={} scale={} {}",
                size.width,
                size.expand,
                size.incumbent,
                size.scale,
                g.fingerprint()
            ),
            _ => String::new(),
        };
        format!(
            "{} temperature={} policy sha256={}{guided}",
            self.name(),
            self.temperature,
            self.policy_digest
        )
    }

    fn objectives(&self) -> &'static [Objective] {
        TOUR_OBJECTIVES
    }

    fn plan(&self, problem: &Problem, seed: u64) -> Result<Plan, PlanError> {
        self.check(problem)?;
        let ctx = PlanContext::new(problem, None);
        let mut rng = kessler_planners::rng::rng(seed, 0x0BB0);
        let n = problem.len();
        let tours = match self.decode {
            Decode::Greedy => self.rollouts(&ctx, 1, &mut rng)?,
            Decode::Sample { samples } => self.rollouts(&ctx, samples, &mut rng)?,
            Decode::Beam { width } => self.beam(&ctx, width)?,
            Decode::Guided(size) => guided_search(&ctx, self.guide()?, size, &[], Stop::START)?
                .map(|(order, ttr)| Partial {
                    stop: Stop {
                        arrive_s: ttr,
                        ..Stop::START
                    },
                    visited: vec![true; n],
                    order,
                    log_prob: 0.0,
                })
                .into_iter()
                .collect(),
        };
        let best = tours
            .into_iter()
            .filter(|p| p.order.len() == n)
            .min_by(|a, b| a.stop.arrive_s.total_cmp(&b.stop.arrive_s))
            .ok_or_else(|| {
                ctx.infeasible(
                    &self.name(),
                    "every decoded tour reached a stop with no feasible next leg",
                )
            })?;
        if !self.polish {
            return ctx.finish(self.name(), best.order, None, None);
        }
        let local = LocalSearch::new(Box::new(FixedOrder { order: best.order }));
        let mut plan = local.plan(problem, seed)?;
        plan.planner = self.name();
        plan.stats.leg_queries += ctx.leg_queries();
        plan.stats.tours_evaluated += ctx.tours_evaluated();
        plan.stats.new_legs = ctx.new_legs();
        plan.stats.elapsed_s = ctx.elapsed_s();
        Ok(plan)
    }

    fn replans_online(&self) -> bool {
        true
    }

    /// Online re-planning takes the policy's own next choice (its greedy decoding), or, with
    /// `decode=guided`, the first step of the guided search from there.
    fn next_from(
        &self,
        problem: &Problem,
        done: &[usize],
        stop: &Stop,
        seed: u64,
    ) -> Result<Option<usize>, PlanError> {
        self.check(problem)?;
        if let Decode::Guided(size) = self.decode {
            let ctx = PlanContext::new(problem, None);
            return guided_next(&ctx, self.guide()?, size, done, stop);
        }
        let mut visited = vec![false; problem.len()];
        for &j in done {
            if let Some(v) = visited.get_mut(j) {
                *v = true;
            }
        }
        let mut rng = kessler_planners::rng::rng(seed, 0x0BB1 + done.len() as u64);
        self.choose(&PlanContext::new(problem, None), stop, &visited, &mut rng)
    }
}
