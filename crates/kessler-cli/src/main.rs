//! `kessler`: plan active-debris-removal missions. A thin layer over the library crates:
//! parse arguments, call the library, draw progress bars, print tables or JSON.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod catalog_source;
mod cmd_catalog;
mod cmd_evaluate;
mod cmd_fleet;
mod cmd_lambert;
mod cmd_leg;
mod cmd_merge;
mod cmd_plan;
mod cmd_plan_fleet;
mod cmd_planners;
mod cmd_reproduce;
mod cmd_synth;
mod cmd_train;
mod cmd_train_campaign;
mod cmd_train_guide;
mod cmd_view;
mod mission_args;
mod model_args;
mod output;
mod plan_print;
mod planner_spec;

#[derive(Parser, Debug)]
#[command(name = "kessler", version, about = "Plan active-debris-removal missions: which debris to visit, in which order, and when", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Inspect catalogs (TLE, 3LE, OMM JSON/CSV) and their SGP4 states.
    #[command(subcommand)]
    Catalog(cmd_catalog::CatalogCommand),
    /// Batch Lambert solves from a CSV file (one output row per solution).
    Lambert(cmd_lambert::LambertArgs),
    /// One rendezvous leg under a transfer model.
    Leg(cmd_leg::LegArgs),
    /// Porkchop plot: Δv over departure time × time of flight between two objects.
    Porkchop(cmd_leg::PorkchopArgs),
    /// Scenario files: sample them from a catalog.
    #[command(subcommand)]
    Scenario(cmd_plan::ScenarioCommand),
    /// Plan a scenario with one or more planners.
    Plan(cmd_plan::PlanArgs),
    /// List every planner with its options and their defaults.
    Planners(cmd_planners::PlannersArgs),
    /// Score a given visiting order on a scenario.
    Score(cmd_plan::ScoreArgs),
    /// Run planners on every scenario of a directory: results.csv, summary.md, figures.
    Evaluate(cmd_evaluate::EvaluateArgs),
    /// Merge the shard folders of one `evaluate --shard K/N` run into what one unsharded run
    /// writes: results.csv, summary.md, figures.
    Merge(cmd_merge::MergeArgs),
    /// Train the masked-PPO policy on scenarios sampled from a split.
    Train(cmd_train::TrainArgs),
    /// Train the learned campaign planner (SPEC §10) by imitating a campaign planner (beam).
    TrainCampaign(cmd_train_campaign::TrainCampaignArgs),
    /// Train the learned leg-time guide of `ppo` and `ppo-search` on exact legs of random pairs.
    TrainGuide(cmd_train_guide::TrainGuideArgs),
    /// Re-run the seed paper's whole study (split, scenarios, every planner, PPO) and write
    /// results.csv, summary.md, figures and a self-contained report.html.
    Reproduce(cmd_reproduce::ReproduceArgs),
    /// Draw plans in 3D in one self-contained HTML page: Earth, the candidates' orbits, the
    /// chaser's path leg by leg, a time slider, the timeline and the Δv against the budget.
    View(cmd_view::ViewArgs),
    /// Write a plan's trajectory for other tools: CCSDS OEM 2.0, CZML (Cesium) or CSV.
    Export(cmd_view::ExportArgs),
    /// Fleets of spacecraft that remove every target (GTOC9 built in): solve, check.
    #[command(subcommand)]
    Fleet(cmd_fleet::FleetCommand),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Catalog(c) => cmd_catalog::run(c),
        Command::Lambert(a) => cmd_lambert::run(a),
        Command::Leg(a) => cmd_leg::run_leg(a),
        Command::Porkchop(a) => cmd_leg::run_porkchop(a),
        Command::Scenario(c) => cmd_plan::run_scenario(c),
        Command::Plan(a) => cmd_plan::run_plan(a),
        Command::Planners(a) => cmd_planners::run(a),
        Command::Score(a) => cmd_plan::run_score(a),
        Command::Evaluate(a) => cmd_evaluate::run(a),
        Command::Merge(a) => cmd_merge::run(a),
        Command::Train(a) => cmd_train::run(a),
        Command::TrainCampaign(a) => cmd_train_campaign::run(a),
        Command::TrainGuide(a) => cmd_train_guide::run(a),
        Command::Reproduce(a) => cmd_reproduce::run(a),
        Command::View(a) => cmd_view::run_view(a),
        Command::Export(a) => cmd_view::run_export(a),
        Command::Fleet(c) => cmd_fleet::run(c),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
