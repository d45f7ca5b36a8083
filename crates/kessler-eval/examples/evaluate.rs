//! A small evaluation through the library alone: sample 4 evaluation scenarios of 6 objects
//! from the built-in synthetic Iridium 33 cloud, run three planners on them (journaled into a
//! temporary folder), and print the summary's tables.
//!
//! `cargo run --release -p kessler-eval --example evaluate`

use kessler_eval::summary::{Table, summary_markdown};
use kessler_eval::{EvalOptions, NamedScenario, Progress, eval_scenarios, evaluate};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let catalog = kessler_synth::default_catalog()?;
    let scenarios: Vec<NamedScenario> = eval_scenarios(&catalog, 4, 6, 1)?
        .into_iter()
        .enumerate()
        .map(|(k, scenario)| NamedScenario {
            name: format!("scenario-{k:03}"),
            scenario: scenario.into(),
        })
        .collect();
    let planners = kessler_learn::registry(None).build_list(
        "greedy,beam[width=16],exact[time_limit_s=5]",
        kessler_planners::Objective::MinTime,
    )?;
    let out = std::env::temp_dir().join(format!("kessler-eval-example-{}", std::process::id()));
    let done = evaluate(
        &scenarios,
        &planners,
        &out,
        &EvalOptions {
            restart: true,
            ..EvalOptions::default()
        },
        &|p| {
            if let Progress::Done { scenario, planner } = p {
                eprintln!("done: {scenario} {planner}");
            }
        },
    )?;
    let labels: Vec<String> = planners.iter().map(|p| p.label.clone()).collect();
    let table = Table::new(&done.rows, &labels);
    println!("{}", summary_markdown(&table, "kessler-eval example", None));
    println!("results: {}", out.join(kessler_eval::RESULTS).display());
    Ok(())
}
