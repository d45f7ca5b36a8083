//! `kessler fleet solve` and `kessler fleet check`: a fleet of spacecraft that removes every
//! target of a problem (GTOC9 built in), written as one mission file per spacecraft in GTOC9's
//! submission format, and the checker that re-flies such files under every rule.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use kessler_fleet::check::{check_dir, report_text};
use kessler_fleet::published::{as_plans, parse_mtsdp};
use kessler_fleet::report::write_fleet_report;
use kessler_fleet::{
    CampaignReport, SolveSpec, recorded_source, refly, refuse_input_in_output, solve,
};
use kessler_planners::fleet::campaign::{CampaignEvent, FlightOptions};
use kessler_planners::fleet::planned::{PlannedCampaign, SearchOptions};
use kessler_planners::fleet::search::variants;
use kessler_planners::fleet::{FleetProblem, FleetSource};
use kessler_transfers::drift_leg::DriftLegOptions;

use crate::output::{emit, write_atomic_str};

#[derive(Subcommand, Debug)]
pub enum FleetCommand {
    /// Plan and fly a campaign that removes every target: DIR/mission-NN.txt (GTOC9's
    /// submission format), DIR/check.txt and DIR/report.md. Resumes an interrupted run.
    Solve(SolveArgs),
    /// Re-fly mission files under every rule; the last line is `J = … MEUR`, and the exit
    /// status is non-zero on any broken rule.
    Check(CheckArgs),
    /// Fly a published campaign's debris order and epochs with kessler's J2 legs (MTS-DP's
    /// result741 block), write its mission files, check them and compare J.
    Refly(ReflyArgs),
}

/// The full search's price of a leg, in estimates (its legs are optimised by the NLP).
const FULL_CALIBRATION: f64 = 1.2;

/// The most a published campaign's file may hold (result741's final block is 60 kB).
const MAX_PUBLISHED_BYTES: u64 = 16 << 20;

/// The NLP's flights per leg in a full solve and a refly (measured on 10 legs: 300 gets
/// within 0.4 % of what 900 gets; docs/gtoc9/README.md).
const DEFAULT_NLP_EVALUATIONS: usize = 300;

#[derive(Args, Debug)]
pub struct ReflyArgs {
    /// MTS-DP's final block (testdata/gtoc9/mtsdp-result741-final.txt).
    #[arg(long, value_name = "FILE")]
    pub mtsdp: PathBuf,
    /// The folder of the mission files.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Flown-leg evaluations spent polishing each leg's drift orbit.
    #[arg(long, default_value_t = 80, value_parser = flight_budget)]
    pub polish: usize,
    /// Flights of each leg spent by the NLP over all its impulses (L-BFGS under the J2
    /// flight, warm-started from the polished leg); 0: none.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_NLP_EVALUATIONS, value_parser = flight_budget)]
    pub nlp: usize,
    /// Fly only these missions of the file, 1-based (`5`, `1-3`, `2,7`): a quick look. The
    /// campaign is then partial: the check says so, and only a broken rule fails [default:
    /// all].
    #[arg(long, value_name = "LIST")]
    pub missions: Option<String>,
    /// Replace what DIR holds.
    #[arg(long)]
    pub force: bool,
}

#[derive(Args, Debug)]
pub struct SolveArgs {
    /// The problem: `gtoc9` (built in), a GTOC9-format debris file, or a catalogue (TLE, 3LE,
    /// OMM; .tle, .3le, .txt with TLE lines, .json, .csv) whose objects move by SGP4.
    #[arg(long, default_value = "gtoc9")]
    pub problem: String,
    /// Only these targets (comma-separated ids; NORAD ids for a catalogue): a smaller instance.
    #[arg(long, value_name = "IDS")]
    pub debris: Option<String>,
    /// Only the N targets of lowest id (for a catalogue: the earliest catalogued pieces).
    #[arg(long, value_name = "N")]
    pub first: Option<usize>,
    /// A catalogue problem's window, days from the day after its newest element set
    /// [default: 730]; GTOC9's window is its own.
    #[arg(long)]
    pub window_days: Option<f64>,
    /// The folder of the mission files.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// A valid campaign fast (one search setting, a narrow beam, a light polish of the legs).
    #[arg(long)]
    pub quick: bool,
    /// Partial chains kept per length [default: 24 quick, 64 otherwise].
    #[arg(long)]
    pub beam: Option<usize>,
    /// Candidate missions tried at each step of the synthesis, each judged by a greedy
    /// completion of the campaign [default: 4 quick, 8 otherwise; 1: greedy].
    #[arg(long)]
    pub pilot: Option<usize>,
    /// Nodes of the branch and bound that recombines every mission the synthesis judged into
    /// the cheapest campaign (0: keep the synthesis' best) [default: 2000000].
    #[arg(long, value_name = "N")]
    pub pool_nodes: Option<usize>,
    /// Rounds of the moves that plan runs of 2–6 consecutive missions again together in their
    /// stretch of the window, the best move of each round kept [default: 0 quick, 12; 0: none].
    #[arg(long, value_name = "N")]
    pub reshape_rounds: Option<usize>,
    /// The search prices each leg at this many times its estimate (flown legs cost more than
    /// the linear estimate; a mission flown over the propellant limit raises it and plans
    /// again) [default: 1.45 quick, 1.2].
    #[arg(long, value_name = "X")]
    pub calibration: Option<f64>,
    /// Flown-leg evaluations spent polishing each leg's drift orbit [default: 20 quick, 80].
    #[arg(long, value_parser = flight_budget)]
    pub polish: Option<usize>,
    /// Flights of each leg spent by the NLP over all its impulses, once each mission's
    /// epochs are chosen (L-BFGS under the J2 flight, warm-started from the polished leg)
    /// [default: 0 quick, 300]; 0: none.
    #[arg(long, value_name = "N", value_parser = flight_budget)]
    pub nlp: Option<usize>,
    /// The final refinement: each rendezvous epoch is tried this many days earlier and later
    /// (comma-separated), its two legs flown again [default: none quick, "-1,1" otherwise].
    #[arg(long, value_name = "DAYS")]
    pub refine_shifts: Option<String>,
    /// Start afresh, replacing what DIR holds.
    #[arg(long)]
    pub force: bool,
}

#[derive(Args, Debug)]
pub struct CheckArgs {
    /// The folder of mission-*.txt files.
    pub dir: PathBuf,
    /// The problem [default: DIR/problem.json's, else gtoc9].
    #[arg(long)]
    pub problem: Option<String>,
    /// Only these targets (comma-separated ids) [default: DIR/problem.json's, else all].
    #[arg(long, value_name = "IDS")]
    pub debris: Option<String>,
    /// Also write DIR/report.md, DIR/gantt.png and DIR/raan.png.
    #[arg(long)]
    pub report: bool,
    /// Replace an existing report.
    #[arg(long)]
    pub force: bool,
    /// Check a partial set of missions: exit 0 when they keep every rule, though some targets
    /// are not removed (without it an incomplete campaign is not a valid one).
    #[arg(long)]
    pub partial: bool,
}

pub fn run(c: &FleetCommand) -> Result<()> {
    match c {
        FleetCommand::Solve(a) => run_solve(a),
        FleetCommand::Check(a) => run_check(a),
        FleetCommand::Refly(a) => run_refly(a),
    }
}

fn parse_ids(s: &str) -> Result<Vec<u32>> {
    s.split(',')
        .map(|t| t.trim())
        .filter(|t| !t.is_empty())
        .map(|t| {
            t.parse::<u32>()
                .with_context(|| format!("--debris: `{t}` is not a debris id"))
        })
        .collect()
}

fn bar(len: usize, what: &str) -> ProgressBar {
    let bar = ProgressBar::new(len as u64);
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{{bar:40}} {{pos}}/{{len}} {what}  {{elapsed_precise}} elapsed, ETA {{eta}}  {{msg}}"
        ))
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

/// The campaign's progress as bars and lines on stderr.
struct Progress {
    search: Mutex<Option<ProgressBar>>,
    legs: Mutex<Option<ProgressBar>>,
}

impl Progress {
    fn new() -> Self {
        Self {
            search: Mutex::new(None),
            legs: Mutex::new(None),
        }
    }

    fn lock(m: &Mutex<Option<ProgressBar>>) -> std::sync::MutexGuard<'_, Option<ProgressBar>> {
        m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    fn clear(m: &Mutex<Option<ProgressBar>>) {
        if let Some(b) = Self::lock(m).take() {
            b.finish_and_clear();
        }
    }

    fn event(&self, e: CampaignEvent, plan_path: &Path) {
        match e {
            CampaignEvent::Searched { done, of } => {
                Self::lock(&self.search)
                    .get_or_insert_with(|| bar(of, "search settings"))
                    .set_position(done as u64);
            }
            CampaignEvent::Planned { plan, resumed } => {
                Self::clear(&self.search);
                if resumed {
                    eprintln!(
                        "resuming: the campaign's plan is in {}",
                        plan_path.display()
                    );
                }
                eprintln!(
                    "planned: {} missions, estimated J = {:.1} MEUR (beam {}, {} targets per mission, {} km/s per day, estimates × {:.3})",
                    plan.missions.len(),
                    plan.est_j_meur,
                    plan.options.beam_width,
                    plan.options.targets_per_mission,
                    plan.options.day_price_km_s,
                    plan.options.dv_calibration
                );
            }
            CampaignEvent::Flying {
                legs_done,
                legs,
                mission,
                refining,
            } => {
                let mut b = Self::lock(&self.legs);
                let b = b.get_or_insert_with(|| bar(legs, "legs flown"));
                b.set_position(legs_done as u64);
                b.set_message(if refining {
                    format!("mission {mission}: refining its epochs")
                } else {
                    format!("mission {mission}")
                });
            }
            CampaignEvent::Replanning { why, remedy } => {
                Self::clear(&self.legs);
                eprintln!("{why}: planning again ({remedy})");
            }
        }
    }

    fn finish(&self) {
        Self::clear(&self.search);
        Self::clear(&self.legs);
    }
}

/// `fleet solve`'s search settings, checked (an error says the flag, not the field).
fn search_settings(a: &SolveArgs) -> Result<SearchOptions> {
    let base = SearchOptions {
        beam_width: a.beam.unwrap_or(if a.quick { 24 } else { 64 }),
        pilot_candidates: a.pilot.unwrap_or(if a.quick { 4 } else { 8 }),
        pool_nodes: a
            .pool_nodes
            .unwrap_or(kessler_planners::fleet::planned::DEFAULT_POOL_NODES),
        reshape_rounds: a.reshape_rounds.unwrap_or(if a.quick {
            QUICK_RESHAPE_ROUNDS
        } else {
            kessler_planners::fleet::planned::DEFAULT_RESHAPE_ROUNDS
        }),
        // Legs optimised by the NLP fly at 1.08–1.15 times their estimate (docs/gtoc9), the
        // polished ones of --quick at about 1.2 (and its search re-plans less at 1.45).
        dv_calibration: a.calibration.unwrap_or(if a.quick {
            SearchOptions::default().dv_calibration
        } else {
            FULL_CALIBRATION
        }),
        ..SearchOptions::default()
    };
    // Said with the flag's name (the library names the setting's field).
    base.validate().map_err(|e| {
        let flag = match e.field {
            "dv_calibration" => "--calibration",
            "beam_width" => "--beam",
            "pilot_candidates" => "--pilot",
            "pool_nodes" => "--pool-nodes",
            "reshape_rounds" => "--reshape-rounds",
            field => field,
        };
        anyhow::anyhow!("{flag} {}: it must be {}", e.value, e.range)
    })?;
    Ok(base)
}

/// Rounds of reshaping moves in `--quick`: none (a round there costs about 25 s for 0.5 %).
const QUICK_RESHAPE_ROUNDS: usize = 0;

fn run_solve(a: &SolveArgs) -> Result<()> {
    let source = FleetSource {
        debris: a.debris.as_deref().map(parse_ids).transpose()?,
        first: a.first,
        ..FleetSource::new(
            &a.problem,
            a.window_days
                .unwrap_or(kessler_planners::fleet::source::DEFAULT_WINDOW_DAYS),
        )
    };
    if a.window_days.is_some() && source.window_days.is_none() {
        bail!(
            "--window-days sets a catalogue problem's window; {}'s window is its own (GTOC9: \
             MJD2000 23467 to 26419)",
            a.problem
        );
    }
    let base = search_settings(a)?;
    let settings = if a.quick {
        vec![base]
    } else {
        variants(&base, &[11.0, 12.0], &[0.002, 0.004])
    };
    let legs = DriftLegOptions {
        polish_evaluations: a.polish.unwrap_or(if a.quick { 20 } else { 80 }),
        impulse_evaluations: a
            .nlp
            .unwrap_or(if a.quick { 0 } else { DEFAULT_NLP_EVALUATIONS }),
        ..DriftLegOptions::default()
    };
    let refine_shifts_days = match &a.refine_shifts {
        Some(t) => parse_shifts(t)?,
        None if a.quick => vec![],
        None => vec![-1.0, 1.0],
    };
    let spec = SolveSpec {
        source,
        settings,
        flight: FlightOptions {
            legs,
            refine_shifts_days,
        },
        out: a.out.clone(),
        force: a.force,
    };
    let progress = Progress::new();
    let plan_path = a.out.join(".fleet").join("plan.json");
    let solved = solve(&spec, &|e| progress.event(e, &plan_path));
    progress.finish();
    let problem = solved?;
    write_check_and_report(&problem, &a.out)
}

/// DIR/check.txt and DIR/report.md (with its figures) of a flown campaign: the checker's
/// report and its text.
fn check_and_report(problem: &FleetProblem, out: &Path) -> Result<(CampaignReport, String)> {
    let report = check_dir(problem, out)?;
    let text = report_text(&report);
    write_atomic_str(&out.join("check.txt"), &text)?;
    let command: Vec<String> = std::env::args().collect();
    write_fleet_report(problem, &report, out, &command.join(" "))?;
    Ok((report, text))
}

/// [`check_and_report`], printed; an error when the campaign breaks a rule.
fn write_check_and_report(problem: &FleetProblem, out: &Path) -> Result<()> {
    let (report, text) = check_and_report(problem, out)?;
    emit(&text)?;
    if !report.is_valid() {
        bail!(
            "the campaign breaks rules (above; {})",
            out.join("check.txt").display()
        );
    }
    Ok(())
}

fn parse_shifts(t: &str) -> Result<Vec<f64>> {
    t.split(',')
        .map(|x| x.trim())
        .filter(|x| !x.is_empty())
        .map(|x| {
            x.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && v.abs() <= 10.0)
                .with_context(|| {
                    format!("--refine-shifts: `{x}` is not a number of days within ±10")
                })
        })
        .collect()
}

/// `--missions`: 1-based numbers and ranges (`1-3,5`) of the `of` missions, as 0-based
/// indices in order, without repeats.
fn parse_mission_list(list: &str, of: usize) -> Result<Vec<usize>> {
    let mut out = Vec::new();
    for item in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let number = |s: &str| -> Result<usize> {
            match s.trim().parse::<usize>() {
                Ok(k) if (1..=of).contains(&k) => Ok(k - 1),
                _ => bail!("--missions: `{s}` is not a mission of the file (1 to {of})"),
            }
        };
        let (lo, hi) = match item.split_once('-') {
            Some((lo, hi)) => (number(lo)?, number(hi)?),
            None => (number(item)?, number(item)?),
        };
        if lo > hi {
            bail!("--missions: `{item}` is an empty range");
        }
        out.extend(lo..=hi);
    }
    out.sort_unstable();
    out.dedup();
    if out.is_empty() {
        bail!("--missions: no mission named");
    }
    Ok(out)
}

/// The most flights a leg's polish or NLP may spend: about 5 minutes of one leg.
const MAX_FLIGHT_BUDGET: usize = 100_000;

/// `--polish` and `--nlp`: a count of flights per leg, bounded.
fn flight_budget(s: &str) -> Result<usize, String> {
    let n: usize = s
        .parse()
        .map_err(|_| format!("`{s}` is not a count of flights"))?;
    if n > MAX_FLIGHT_BUDGET {
        return Err(format!(
            "{n} flights per leg: at most {MAX_FLIGHT_BUDGET} (about 5 minutes a leg)"
        ));
    }
    Ok(n)
}

fn run_refly(a: &ReflyArgs) -> Result<()> {
    refuse_input_in_output(&a.mtsdp, &a.out, "--mtsdp").map_err(anyhow::Error::msg)?;
    let text = kessler_io::read_text_bounded(&a.mtsdp, MAX_PUBLISHED_BYTES)?;
    let published = parse_mtsdp(&text, &a.mtsdp.display().to_string())?;
    let problem = FleetSource::gtoc9().load()?;
    let mut missions = as_plans(&problem, &published).map_err(anyhow::Error::msg)?;
    if let Some(list) = &a.missions {
        let chosen = parse_mission_list(list, missions.len())?;
        missions = chosen.into_iter().map(|k| missions[k].clone()).collect();
    }
    let plan = PlannedCampaign {
        missions,
        est_j_meur: published.stated_j_meur,
        options: SearchOptions::default(),
    };
    let flight = FlightOptions {
        legs: DriftLegOptions {
            polish_evaluations: a.polish,
            impulse_evaluations: a.nlp,
            ..DriftLegOptions::default()
        },
        refine_shifts_days: Vec::new(),
    };
    let progress = Progress::new();
    let plan_path = a.out.join(".fleet").join("plan.json");
    let flown = refly(&problem, &plan, &flight, &a.out, a.force, &|e| {
        progress.event(e, &plan_path)
    });
    progress.finish();
    flown?;
    let (report, text) = check_and_report(&problem, &a.out)?;
    eprintln!(
        "MTS-DP states J = {:.3} MEUR on its analytic Δv; flown with kessler's J2 legs: J = {:.3} MEUR",
        published.stated_j_meur, report.j_meur
    );
    emit(&text)?;
    // As `fleet check` of the folder would: a campaign that breaks a rule, or (unless only
    // the first missions were asked for) misses targets, is not a valid one.
    let accepted = if a.missions.is_some() {
        report.rules_kept()
    } else {
        report.is_valid()
    };
    if !accepted {
        bail!(
            "flown with kessler's legs, the campaign {} (above; {})",
            if report.rules_kept() {
                "is incomplete"
            } else {
                "breaks rules"
            },
            a.out.join("check.txt").display()
        );
    }
    Ok(())
}

fn run_check(a: &CheckArgs) -> Result<()> {
    let mut reference = recorded_source(&a.dir)?;
    if let Some(p) = &a.problem {
        reference.problem = p.clone();
    }
    if let Some(ids) = &a.debris {
        reference.debris = Some(parse_ids(ids)?);
    }
    // Before the check: a report that may not be written is said at once, and an input
    // (the problem file) is never written over.
    if a.report {
        let problem_file = Path::new(&reference.problem);
        for name in kessler_fleet::report::REPORT_FILES {
            kessler_io::check_output(&a.dir.join(name), a.force, &[problem_file])?;
        }
    }
    let problem = reference.load()?;
    let report = check_dir(&problem, &a.dir)?;
    if a.report {
        let command: Vec<String> = std::env::args().collect();
        write_fleet_report(&problem, &report, &a.dir, &command.join(" "))?;
    }
    emit(&report_text(&report))?;
    let accepted = if a.partial {
        report.rules_kept()
    } else {
        report.is_valid()
    };
    if !accepted {
        std::process::exit(1);
    }
    Ok(())
}
