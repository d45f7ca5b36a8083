//! The search over whole campaigns: the synthesis over several settings
//! ([`super::search`]), moves that plan runs of its missions again together
//! ([`super::reshape`]), then the cheapest recombination of every mission judged on the way
//! ([`super::pool`]).

use super::planned::{PlannedCampaign, SearchOptions};
use super::pool::{dedupe, select_campaign, with_sub_chains};
use super::problem::FleetProblem;
use super::reshape::improve;
use super::search::{Judged, SearchError, best_synthesis};

/// Sub-chains of the judged missions in the pool: at most this many targets dropped from each
/// end of a mission.
pub const POOL_TRIM: usize = 2;

/// The campaign of least estimated J over these settings, improved by reshaping runs of its
/// missions (the best setting's `reshape_rounds`), then recombined from the pool of every
/// mission judged (when its `pool_nodes` is not 0). `progress` is told the steps done (each
/// setting, each round of moves), of all.
pub fn best_campaign(
    problem: &FleetProblem,
    settings: &[SearchOptions],
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<PlannedCampaign, SearchError> {
    let judged = Judged::default();
    let rounds = settings.first().map_or(0, |o| o.reshape_rounds);
    let of = settings.len() + rounds;
    let best = best_synthesis(problem, settings, &judged, &|done, _| progress(done, of))?;
    let o = best.options.clone();
    let best = improve(problem, best, &o, &judged, &|r| {
        progress(settings.len() + r, of)
    });
    progress(of, of);
    if o.pool_nodes == 0 {
        return Ok(best);
    }
    let missions = judged.into_inner().unwrap_or_else(|e| e.into_inner());
    let pool = with_sub_chains(&dedupe(missions), POOL_TRIM);
    let sel = select_campaign(
        problem,
        &pool,
        o.dv_calibration,
        best.est_j_meur,
        o.pool_nodes,
    );
    Ok(match sel.and_then(|s| s.found) {
        Some((missions, est_j_meur)) => PlannedCampaign {
            missions,
            est_j_meur,
            options: o,
        },
        None => best,
    })
}
