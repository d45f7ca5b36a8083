//! A whole campaign, planned and flown: the search on the estimate, every mission flown with
//! drift legs (its epochs refined when asked), and the re-planning policy when the flight
//! disagrees with the plan — a mission too heavy for the spacecraft is planned again with the
//! estimates priced higher, a leg that cannot be flown is banned.
//!
//! Where the plan and the flown missions are kept is the caller's ([`CampaignStore`]): in
//! memory for a planner, a folder of mission files that an interrupted run resumes from for
//! `kessler fleet solve`.

use std::sync::atomic::{AtomicUsize, Ordering};

use kessler_transfers::drift_leg::DriftLegOptions;

use super::planned::{PlannedCampaign, PlannedMission, SearchOptions};
use super::problem::FleetProblem;
use super::realize::{FlownMission, RealizeError, fly_mission, refine_epochs};
use super::repair::mission_bounds;
use super::search::SearchError;
use super::whole::best_campaign;

/// How often a campaign is planned again when its flight disagrees with the plan.
pub const MAX_REPLANS: usize = 6;
/// The estimates are priced this much higher at each re-plan after a too heavy mission.
pub const REPLAN_CALIBRATION: f64 = 1.15;

/// Why a planned campaign could not be flown as planned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Unflown {
    /// The mission (1-based) needs more propellant than the spacecraft carries.
    #[error("mission {mission}: {error}")]
    TooHeavy { mission: usize, error: RealizeError },
    /// A leg of the mission could not be flown; the transfer (from id, to id) is banned.
    #[error("mission {mission}: {error}")]
    Leg {
        mission: usize,
        from: u32,
        to: u32,
        error: RealizeError,
    },
}

impl Unflown {
    /// Why mission `mission` (1-based) did not fly.
    fn of(mission: usize, error: RealizeError) -> Self {
        match error {
            RealizeError::Mass(_) => Self::TooHeavy { mission, error },
            RealizeError::Leg { from, to, .. } => Self::Leg {
                mission,
                from,
                to,
                error,
            },
        }
    }

    /// The settings of the next plan: the transfer banned, or the estimates priced higher.
    pub fn adjust(&self, settings: &mut [SearchOptions]) {
        for s in settings {
            match self {
                Self::Leg { from, to, .. } => s.banned.push((*from, *to)),
                Self::TooHeavy { .. } => s.dv_calibration *= REPLAN_CALIBRATION,
            }
        }
    }

    /// What the next plan changes, in words.
    pub fn remedy(&self, settings: &[SearchOptions]) -> String {
        match self {
            Self::Leg { from, to, .. } => format!("without the transfer {from} → {to}"),
            Self::TooHeavy { .. } => format!(
                "with the estimates × {:.3}",
                settings.first().map_or(f64::NAN, |s| s.dv_calibration)
            ),
        }
    }
}

/// Why no campaign was flown.
#[derive(Debug, thiserror::Error)]
pub enum CampaignError<E> {
    #[error(transparent)]
    Search(#[from] SearchError),
    #[error("{last}, after {replans} plans")]
    Replans { last: Unflown, replans: usize },
    /// A mission's epochs could not be refined.
    #[error("mission {mission}: {error}")]
    Refine { mission: usize, error: RealizeError },
    /// The store failed.
    #[error("{0}")]
    Store(E),
}

/// Where a campaign's plan and flown missions are kept.
pub trait CampaignStore {
    type Error;
    /// A plan kept by an earlier run with the same inputs, if any.
    fn plan(&mut self) -> Result<Option<PlannedCampaign>, Self::Error>;
    fn keep_plan(&mut self, plan: &PlannedCampaign) -> Result<(), Self::Error>;
    /// Whether mission `k` (0-based) of the kept plan is flown and kept already.
    fn has_mission(&self, k: usize) -> bool;
    fn keep_mission(&mut self, k: usize, of: usize, m: &FlownMission) -> Result<(), Self::Error>;
    /// The plan failed in flight: forget it and its missions before the next.
    fn discard(&mut self) -> Result<(), Self::Error>;
}

/// What the campaign is doing, for a progress bar.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CampaignEvent<'a> {
    /// Search settings tried so far, of all.
    Searched { done: usize, of: usize },
    /// A plan is ready to fly (searched, or resumed when `resumed`).
    Planned {
        plan: &'a PlannedCampaign,
        resumed: bool,
    },
    /// Legs flown so far of the plan's, the mission being flown (1-based) and whether its
    /// epochs are being refined.
    Flying {
        legs_done: usize,
        legs: usize,
        mission: usize,
        refining: bool,
    },
    /// The plan did not fly; the next changes what the message says.
    Replanning { why: &'a Unflown, remedy: &'a str },
}

/// How the missions are flown.
#[derive(Debug, Clone, PartialEq)]
pub struct FlightOptions {
    pub legs: DriftLegOptions,
    /// The final refinement's shifts of each rendezvous epoch, days (none: no refinement).
    pub refine_shifts_days: Vec<f64>,
}

/// Plans the campaign over `settings` (or takes the store's plan), flies every mission the
/// store lacks and keeps it, and plans again (at most [`MAX_REPLANS`] times) when a mission
/// cannot be flown. Returns the plan flown.
pub fn plan_and_fly<S: CampaignStore>(
    problem: &FleetProblem,
    settings: &[SearchOptions],
    flight: &FlightOptions,
    store: &mut S,
    events: &(dyn Fn(CampaignEvent) + Sync),
) -> Result<PlannedCampaign, CampaignError<S::Error>> {
    let mut settings = settings.to_vec();
    let mut replans = 0;
    // A plan made after a failed flight: the failed plan and its flown missions stay in the
    // store until it exists, so that a run killed while it is searched resumes from them
    // (it flies the failing mission again, and plans again) rather than from nothing.
    let mut replanned: Option<PlannedCampaign> = None;
    let search = |settings: &[SearchOptions]| {
        best_campaign(problem, settings, &|done, of| {
            events(CampaignEvent::Searched { done, of })
        })
    };
    loop {
        let (plan, resumed) = match replanned.take() {
            Some(p) => {
                store.discard().map_err(CampaignError::Store)?;
                store.keep_plan(&p).map_err(CampaignError::Store)?;
                (p, false)
            }
            None => match store.plan().map_err(CampaignError::Store)? {
                Some(p) => {
                    // A resumed plan may be a re-plan: its adjustments (the transfers banned,
                    // the calibration raised; the same in every setting) carry on.
                    for s in &mut settings {
                        s.banned.clone_from(&p.options.banned);
                        s.dv_calibration = p.options.dv_calibration;
                    }
                    (p, true)
                }
                None => {
                    let plan = search(&settings)?;
                    store.keep_plan(&plan).map_err(CampaignError::Store)?;
                    (plan, false)
                }
            },
        };
        events(CampaignEvent::Planned {
            plan: &plan,
            resumed,
        });
        let Some(why) = fly_campaign(problem, &plan, flight, store, events)? else {
            return Ok(plan);
        };
        if replans >= MAX_REPLANS {
            return Err(CampaignError::Replans {
                last: why,
                replans: MAX_REPLANS,
            });
        }
        replans += 1;
        why.adjust(&mut settings);
        let remedy = why.remedy(&settings);
        events(CampaignEvent::Replanning {
            why: &why,
            remedy: &remedy,
        });
        replanned = Some(search(&settings)?);
    }
}

/// Flies every mission of `plan` that the store lacks, in order, and keeps it; the first that
/// cannot be flown is the answer.
pub fn fly_campaign<S: CampaignStore>(
    problem: &FleetProblem,
    plan: &PlannedCampaign,
    flight: &FlightOptions,
    store: &mut S,
    events: &(dyn Fn(CampaignEvent) + Sync),
) -> Result<Option<Unflown>, CampaignError<S::Error>> {
    let legs: usize = plan.missions.iter().map(|m| m.targets.len() - 1).sum();
    let done = AtomicUsize::new(0);
    let of = plan.missions.len();
    for (k, m) in plan.missions.iter().enumerate() {
        let mission = k + 1;
        if store.has_mission(k) {
            done.fetch_add(m.targets.len() - 1, Ordering::Relaxed);
            continue;
        }
        let tell = |refining: bool| {
            events(CampaignEvent::Flying {
                legs_done: done.load(Ordering::Relaxed),
                legs,
                mission,
                refining,
            })
        };
        tell(false);
        let leg_done = || {
            done.fetch_add(1, Ordering::Relaxed);
            tell(false);
        };
        let flown = match fly_one(problem, plan, k, flight, &leg_done, &tell) {
            Ok(Ok(f)) => f,
            Ok(Err(error)) => return Ok(Some(Unflown::of(mission, error))),
            Err(error) => return Err(CampaignError::Refine { mission, error }),
        };
        store
            .keep_mission(k, of, &flown)
            .map_err(CampaignError::Store)?;
    }
    Ok(None)
}

/// Mission `k` of `plan` flown: its epochs chosen with the built legs (and refined, if asked),
/// then the optimisation of their impulses (the dearest part of a flight) spent once, on the
/// mission's final epochs. A mission too heavy with the built legs is flown with the optimised
/// ones at its planned epochs before it is given up. `Ok(Err(_))`: it cannot be flown;
/// `Err(_)`: the refinement failed.
fn fly_one(
    problem: &FleetProblem,
    plan: &PlannedCampaign,
    k: usize,
    flight: &FlightOptions,
    leg_done: &(dyn Fn() + Sync),
    tell: &dyn Fn(bool),
) -> Result<Result<FlownMission, RealizeError>, RealizeError> {
    let m = &plan.missions[k];
    let built = DriftLegOptions {
        impulse_evaluations: 0,
        ..flight.legs
    };
    let optimised = flight.legs.impulse_evaluations > 0;
    let flown = match fly_mission(problem, m, &built, leg_done) {
        Ok(f) => f,
        Err(RealizeError::Mass(_)) if optimised => {
            tell(true);
            return Ok(fly_mission(problem, m, &flight.legs, &|| {}));
        }
        Err(error) => return Ok(Err(error)),
    };
    let flown = if flight.refine_shifts_days.is_empty() {
        flown
    } else {
        tell(true);
        let (_, latest) = mission_bounds(problem, &plan.missions, k);
        refine_epochs(
            problem,
            flown,
            latest,
            &built,
            &flight.refine_shifts_days,
            &|| {},
        )?
    };
    if !optimised {
        return Ok(Ok(flown));
    }
    tell(true);
    let chosen = PlannedMission {
        targets: flown.targets.clone(),
        arrivals_day: flown.arrivals_day.clone(),
        est_dv_km_s: m.est_dv_km_s.clone(),
    };
    Ok(fly_mission(problem, &chosen, &flight.legs, &|| {}))
}

/// A store in memory: what a planner flies into.
#[derive(Debug, Default)]
pub struct InMemory {
    pub plan: Option<PlannedCampaign>,
    pub missions: Vec<Option<FlownMission>>,
}

impl CampaignStore for InMemory {
    type Error = std::convert::Infallible;
    fn plan(&mut self) -> Result<Option<PlannedCampaign>, Self::Error> {
        Ok(self.plan.clone())
    }
    fn keep_plan(&mut self, plan: &PlannedCampaign) -> Result<(), Self::Error> {
        self.plan = Some(plan.clone());
        self.missions = vec![None; plan.missions.len()];
        Ok(())
    }
    fn has_mission(&self, k: usize) -> bool {
        self.missions.get(k).is_some_and(Option::is_some)
    }
    fn keep_mission(&mut self, k: usize, of: usize, m: &FlownMission) -> Result<(), Self::Error> {
        self.missions.resize(of, None);
        self.missions[k] = Some(m.clone());
        Ok(())
    }
    fn discard(&mut self) -> Result<(), Self::Error> {
        self.plan = None;
        self.missions.clear();
        Ok(())
    }
}
