//! Guided campaign search: the campaign beam (SPEC §10) in which a guide's estimate of each
//! child's leg decides which exact legs are computed (docs/guided-search.md, "Campaigns").
//!
//! Campaign beam search computes, for every kept state, the window bound of every unvisited
//! candidate (a quarter of a millisecond each) and the exact `phasing` leg of every one the
//! bound lets through (about a millisecond and a half). Here every (state, candidate) child
//! is first ranked by its estimate — more weight first, then less of the two resources,
//! `(Δv since refuel + estimated Δv) / B + ready time / H` — and only the
//! `expand` best are flown exactly; when fewer than `width` of them fly (the budget, the
//! horizon), the next `expand` are, and so on. The exact children (and one depot stop per
//! state when refuelling helps) then compete for the `width` places as in `beam`. Greedy's
//! plan is the incumbent: the result is never worse than greedy's.
//!
//! Guides ([`CampaignGuide`]): the learned leg-Δv network ([`crate::guide`], `leg-dv`); or,
//! for comparison, two hand-made ones: the plane angle's Δv (`plane`) and the model's own
//! window lower bound (`bound`: exact as a bound, but it costs what it costs `beam`). No guide
//! estimates a `phasing` leg's time: the departure that minimises Δv in a day's window is not
//! predictable from the two orbits (a leg-time network trained on 200,000 `phasing` legs
//! missed by 31,700 s on average, the spread of the labels themselves), so the rank uses the
//! parent's ready time.

use std::collections::HashSet;
use std::sync::Arc;

use kessler_planners::campaign::{
    Campaign, CampaignPlan, CampaignState, Dest, greedy_from, next_beam, trim_depot,
};
use kessler_planners::registry::{PlannerEntry, from_options};
use kessler_planners::{
    Limit, Objective, PlanContext, PlanError, Planner, SUBSET_OBJECTIVES, bad_option,
};
use kessler_transfers::Origin;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::guide::{Estimate, GuideFile, LegGuide, load_guide, pair_features, plane_angle_rad};

/// The leg-Δv guide shipped with kessler: `phasing` legs of the train splits of the real
/// Iridium 33 and Cosmos 2251 files (docs/guided-search.md says how).
const SHIPPED_DV_GUIDE: &str = include_str!("../policies/guide-leg-dv-phasing.json");

/// The shipped leg-Δv guide, parsed and checked.
pub fn shipped_dv_guide() -> Result<(GuideFile, LegGuide), crate::guide::GuideFileError> {
    GuideFile::from_json(SHIPPED_DV_GUIDE, "the shipped leg-dv guide")
}

/// What ranks a campaign step's children.
#[derive(Debug, Clone)]
pub enum CampaignGuide {
    /// A trained leg-Δv network, with the SHA-256 of its JSON as kessler writes it.
    Learned { dv: Arc<LegGuide>, digest: String },
    /// Hand-made: the Δv of the plane change alone at the chaser's speed, 2 v sin(θ/2).
    PlaneAngle,
    /// Hand-made: the transfer model's window lower bound on the leg's Δv.
    Bound,
}

impl CampaignGuide {
    /// `default` (the shipped leg-Δv guide), `plane`, `bound` or a leg-dv guide file.
    pub fn named(name: &str) -> Result<Self, String> {
        match name {
            "plane" => return Ok(Self::PlaneAngle),
            "bound" => return Ok(Self::Bound),
            _ => {}
        }
        let (dv, digest) = load_guide(name, shipped_dv_guide, Estimate::LegDv)?;
        Ok(Self::Learned { dv, digest })
    }

    /// Refuses a learned guide on a scenario of another transfer model than its own.
    pub fn check(&self, planner: &str, campaign: &Campaign) -> Result<(), PlanError> {
        let model_name = campaign.oracle().model().name();
        if let Self::Learned { dv, .. } = self
            && dv.model().name() != model_name
        {
            return Err(PlanError::Other {
                planner: planner.into(),
                message: format!(
                    "the guide was trained on the `{}` model and this campaign uses \
                     `{model_name}`: train one for it (`kessler train-guide --estimates leg-dv \
                     --model {model_name} …`) and give it as guide=FILE, or use guide=bound",
                    dv.model().name()
                ),
            });
        }
        Ok(())
    }

    /// Estimated Δv of the leg from `state` to object `to`, km/s; infinite when a state is
    /// unavailable (the exact leg will say why).
    fn estimate(
        &self,
        campaign: &Campaign,
        state: &CampaignState,
        chaser: Option<&kessler_orbits::StateVector>,
        to: usize,
    ) -> Result<f64, PlanError> {
        if let Self::Bound = self {
            return Ok(campaign.dv_lower_bound_km_s(state, Dest::Object(to))?);
        }
        let oracle = campaign.oracle();
        let target = oracle
            .track(Origin::Object(to))
            .ok()
            .and_then(|t| t.state_at(state.ready_s).ok());
        let (Some(c), Some(t)) = (chaser, target) else {
            return Ok(f64::INFINITY);
        };
        Ok(match self {
            Self::Learned { dv, .. } => dv.estimate(&pair_features(c, &t)).max(0.0),
            _ => 2.0 * c.velocity_km_s.length() * (0.5 * plane_angle_rad(c, &t)).sin(),
        })
    }

    /// What decides its estimates, for a planner's name and fingerprint.
    pub fn fingerprint(&self) -> String {
        match self {
            Self::Learned { digest, .. } => format!("guide sha256={digest}"),
            Self::PlaneAngle => "guide=plane".into(),
            Self::Bound => "guide=bound".into(),
        }
    }
}

/// Most states kept or exact legs per batch accepted.
pub const MAX_CAMPAIGN_GUIDED_WIDTH: usize = 1024;

/// The campaign `ppo-search`'s default width: sized to `beam`'s (width 8) time at 50
/// candidates (docs/campaigns.md: 1.01× beam's time, +20.1 % visits over greedy).
pub const CAMPAIGN_SEARCH_WIDTH: usize = 40;
/// The campaign `ppo-search`'s default exact legs a batch.
pub const CAMPAIGN_SEARCH_EXPAND: usize = 64;

/// Options of the campaign `ppo-search`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CampaignGuidedOptions {
    /// States kept per depth.
    pub width: usize,
    /// Exact legs computed per batch (batches go on until `width` children fly).
    pub expand: usize,
    /// Follow greedy's plan and keep it as the incumbent (never worse than greedy).
    pub incumbent: bool,
    /// `default` (the shipped leg-Δv guide), `plane`, `bound` or a leg-dv guide file.
    pub guide: String,
    /// Wall-clock limit, s (`null`: none); the plan says when it stopped the search.
    pub time_limit_s: Option<f64>,
}

impl Default for CampaignGuidedOptions {
    fn default() -> Self {
        Self {
            width: CAMPAIGN_SEARCH_WIDTH,
            expand: CAMPAIGN_SEARCH_EXPAND,
            incumbent: true,
            guide: "default".into(),
            time_limit_s: None,
        }
    }
}

/// The guided campaign search as a planner.
#[derive(Debug, Clone)]
pub struct CampaignGuidedPlanner {
    pub width: usize,
    pub expand: usize,
    pub incumbent: bool,
    pub guide: CampaignGuide,
    pub time_limit_s: Option<f64>,
    /// The name it plans under.
    pub name: String,
}

impl CampaignGuidedPlanner {
    pub fn new(options: &CampaignGuidedOptions, name: &str) -> Result<Self, PlanError> {
        for (field, v) in [("width", options.width), ("expand", options.expand)] {
            if !(1..=MAX_CAMPAIGN_GUIDED_WIDTH).contains(&v) {
                return Err(bad_option(
                    name,
                    field,
                    format!("{v} must be in 1..={MAX_CAMPAIGN_GUIDED_WIDTH}"),
                ));
            }
        }
        kessler_planners::check_time_limit(name, options.time_limit_s)?;
        let guide =
            CampaignGuide::named(&options.guide).map_err(|e| bad_option(name, "guide", e))?;
        Ok(Self {
            width: options.width,
            expand: options.expand,
            incumbent: options.incumbent,
            guide,
            time_limit_s: options.time_limit_s,
            name: name.into(),
        })
    }
}

/// A child not flown yet: its parent, where it goes and its estimated rank key.
struct Estimated {
    parent: usize,
    to: usize,
    weight: f64,
    used: f64,
}

/// The guided search from the campaign's start: the best state found (SPEC §10's order) and
/// the limit that stopped it, if one did.
pub fn campaign_guided_search(
    campaign: &Campaign,
    ctx: &PlanContext,
    guide: &CampaignGuide,
    width: usize,
    expand: usize,
    incumbent: bool,
) -> Result<(CampaignState, Option<Limit>), PlanError> {
    let (mut best, mut stopped) = if incumbent {
        greedy_from(campaign, ctx, campaign.start())?
    } else {
        (campaign.start(), None)
    };
    let mut beam = vec![campaign.start()];
    while !beam.is_empty() && stopped.is_none() {
        if ctx.out_of_time() {
            stopped = Some(Limit::TimeLimit);
            break;
        }
        let ranked = ranked_children(campaign, guide, &beam)?;
        let mut children: Vec<CampaignState> = Vec::new();
        // The depot from every state where refuelling can help, exactly.
        if campaign.refuels() {
            let depot: Vec<Option<CampaignState>> = beam
                .par_iter()
                .filter(|s| {
                    (s.dv_since_refuel_km_s > 0.0 || s.stops.is_empty())
                        && campaign.allowed(s, Dest::Depot).is_ok()
                })
                .map(|s| campaign.step(ctx, s, Dest::Depot))
                .collect::<Result<_, _>>()?;
            children.extend(depot.into_iter().flatten());
        }
        let mut flown = 0;
        for batch in ranked.chunks(expand) {
            if flown >= width || ctx.out_of_time() {
                break;
            }
            let exact: Vec<Option<CampaignState>> = batch
                .par_iter()
                .map(|e| campaign.step(ctx, &beam[e.parent], Dest::Object(e.to)))
                .collect::<Result<_, _>>()?;
            for c in exact.into_iter().flatten() {
                flown += 1;
                children.push(c);
            }
        }
        beam = next_beam(campaign, ctx, children, width, &mut best);
    }
    Ok((best, stopped))
}

/// Every (state, candidate) child of `beam`, estimated and ranked: more weight first, then
/// less of the two resources, then parent and object; one per (visited set, position).
fn ranked_children(
    campaign: &Campaign,
    guide: &CampaignGuide,
    beam: &[CampaignState],
) -> Result<Vec<Estimated>, PlanError> {
    let weights = campaign.weights();
    let (budget, horizon) = (campaign.budget_km_s(), campaign.horizon_s());
    let per_parent: Vec<Vec<Estimated>> = beam
        .par_iter()
        .enumerate()
        .map(|(p, s)| {
            let chaser = campaign
                .oracle()
                .track(s.at)
                .ok()
                .and_then(|t| t.state_at(s.ready_s).ok());
            let mut out = Vec::new();
            for (j, &w) in weights.iter().enumerate() {
                if s.visited[j] || w <= 0.0 {
                    continue;
                }
                let dv = guide.estimate(campaign, s, chaser.as_ref(), j)?;
                let left = campaign.budget_left_km_s(s);
                // Only a learned or hand-made *estimate* above the budget left is kept:
                // the exact leg decides. The bound is a bound: what it rules out cannot fly.
                if matches!(guide, CampaignGuide::Bound) && dv > left {
                    continue;
                }
                out.push(Estimated {
                    parent: p,
                    to: j,
                    weight: s.weight + w,
                    used: (s.dv_since_refuel_km_s + dv) / budget + s.ready_s / horizon,
                });
            }
            Ok(out)
        })
        .collect::<Result<_, PlanError>>()?;
    let mut ranked: Vec<Estimated> = per_parent.into_iter().flatten().collect();
    ranked.sort_by(|a, b| {
        b.weight
            .total_cmp(&a.weight)
            .then(a.used.total_cmp(&b.used))
            .then((a.parent, a.to).cmp(&(b.parent, b.to)))
    });
    // One child per (visited set, position): the best-estimated stands for the others.
    let mut seen = HashSet::new();
    ranked.retain(|e| {
        let mut visited = beam[e.parent].visited.clone();
        visited[e.to] = true;
        seen.insert((visited, e.to))
    });
    Ok(ranked)
}

impl Planner for CampaignGuidedPlanner {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn objectives(&self) -> &'static [Objective] {
        SUBSET_OBJECTIVES
    }

    fn plan(&self, campaign: &Campaign, _seed: u64) -> Result<CampaignPlan, PlanError> {
        self.guide.check(&self.name, campaign)?;
        let ctx = PlanContext::new(campaign, self.time_limit_s);
        let (best, stopped) = campaign_guided_search(
            campaign,
            &ctx,
            &self.guide,
            self.width,
            self.expand,
            self.incumbent,
        )?;
        ctx.finish_stops(self.name(), &trim_depot(best.dests()), None, stopped)
    }
}

/// The campaign `ppo-search` entry (objectives `max-visits`, `max-weight`).
pub fn campaign_search_entry() -> PlannerEntry {
    PlannerEntry::new(
        ("ppo-search", SUBSET_OBJECTIVES),
        "guided campaign beam search: the learned leg-Δv guide ranks every child, exact legs \
         only for the best (`expand` a batch, until `width` fly), the `width` best kept; greedy's \
         plan the incumbent (guide=plane|bound: hand-made guides, for comparison)",
        kessler_planners::registry::options_of(&CampaignGuidedOptions::default()),
        |opts, _, _| {
            let o: CampaignGuidedOptions = from_options(opts)?;
            let p = CampaignGuidedPlanner::new(&o, "ppo-search").map_err(|e| e.to_string())?;
            Ok(Box::new(p) as Box<dyn Planner>)
        },
    )
}
