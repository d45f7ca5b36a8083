//! A campaign whose flown mission needs more propellant than the spacecraft carries is planned
//! again; the failed plan and its flown missions stay in the store until the new plan exists
//! (issue 36, item 5), so that a run killed during that search resumes from them.

use std::sync::Mutex;

use kessler_orbits::gtoc9::builtin_debris;
use kessler_planners::fleet::campaign::{
    CampaignEvent, CampaignStore, FlightOptions, InMemory, plan_and_fly,
};
use kessler_planners::fleet::realize::FlownMission;
use kessler_planners::fleet::{FleetProblem, PlannedCampaign, SearchOptions};

const IDS: [u32; 10] = [81, 62, 57, 95, 103, 45, 11, 82, 71, 115];

/// An in-memory store that writes down what is done to it.
struct Logged<'a> {
    inner: InMemory,
    log: &'a Mutex<Vec<char>>,
}

impl Logged<'_> {
    fn note(&self, c: char) {
        self.log.lock().unwrap().push(c);
    }
}

impl CampaignStore for Logged<'_> {
    type Error = std::convert::Infallible;
    fn plan(&mut self) -> Result<Option<PlannedCampaign>, Self::Error> {
        self.inner.plan()
    }
    fn keep_plan(&mut self, plan: &PlannedCampaign) -> Result<(), Self::Error> {
        self.note('P');
        self.inner.keep_plan(plan)
    }
    fn has_mission(&self, k: usize) -> bool {
        self.inner.has_mission(k)
    }
    fn keep_mission(&mut self, k: usize, of: usize, m: &FlownMission) -> Result<(), Self::Error> {
        self.note('M');
        self.inner.keep_mission(k, of, m)
    }
    fn discard(&mut self) -> Result<(), Self::Error> {
        self.note('D');
        self.inner.discard()
    }
}

#[test]
fn a_replan_is_searched_before_the_failed_plan_is_discarded() {
    let mut problem = FleetProblem::gtoc9(&builtin_debris().unwrap());
    problem.targets.retain(|t| IDS.contains(&t.id));
    // Estimates priced below their flown cost, and a small tank: the first plan's
    // missions fly too heavy.
    problem.mass.max_propellant_kg = 1000.0;
    let settings = [SearchOptions {
        beam_width: 4,
        pilot_candidates: 1,
        dv_calibration: 0.5,
        ..SearchOptions::default()
    }];
    let flight = FlightOptions {
        legs: problem.flight,
        refine_shifts_days: vec![],
    };
    let log = Mutex::new(Vec::new());
    let mut store = Logged {
        inner: InMemory::default(),
        log: &log,
    };
    let events = |e: CampaignEvent| match e {
        CampaignEvent::Searched { .. } => log.lock().unwrap().push('S'),
        CampaignEvent::Replanning { .. } => log.lock().unwrap().push('R'),
        _ => {}
    };
    let plan = plan_and_fly(&problem, &settings, &flight, &mut store, &events).unwrap();
    let stored = store.inner.plan.clone();
    drop(store);
    let log: String = log.lock().unwrap().iter().collect();
    let r = log
        .find('R')
        .expect("the first plan flew: the test needs one that does not");
    // After the failure: the whole search, then the old plan is dropped and the new kept.
    let after = &log[r + 1..];
    let d = after.find('D').unwrap();
    assert!(after[..d].contains('S'), "{log}");
    assert!(after[d + 1..].starts_with('P'), "{log}");
    // The plan flown is the store's, and it was planned with the raised calibration.
    assert!(plan.options.dv_calibration > 0.5, "{log}");
    assert_eq!(stored, Some(plan));
}
