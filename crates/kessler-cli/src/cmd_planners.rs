//! `kessler planners`: every planner of the registry, with its options and their defaults.

use anyhow::Result;
use clap::Args;
use serde_json::Value;

use crate::output::{emit, emit_json};

#[derive(Args, Debug)]
pub struct PlannersArgs {
    /// Print JSON: `[{"name", "objectives", "options": {key: default}, "about"}]`.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &PlannersArgs) -> Result<()> {
    let registry = kessler_learn::registry(None);
    if args.json {
        let all: Vec<Value> = registry.entries().iter().map(|e| e.describe()).collect();
        return emit_json(&all);
    }
    let mut text = String::from(
        "Planner specs: NAME or NAME[key=value;…] (e.g. ga[population=50;generations=200]); \
         `local:NAME` starts local search from another planner. A name is the planner of the \
         scenario's objective: a tour (min-time, min-dv) or a campaign (max-visits, \
         max-weight).\n\n",
    );
    for e in registry.entries() {
        let objectives: Vec<&str> = e.objectives.iter().map(|o| o.name()).collect();
        text += &format!("{:<8} [{}] {}\n", e.name, objectives.join(", "), e.about);
        if e.defaults.is_empty() {
            text += "         (no options)\n";
        }
        for (k, v) in &e.defaults {
            let v = match v {
                Value::Null => "none".to_string(),
                Value::String(s) => s.clone(),
                other => other.to_string(),
            };
            text += &format!("         {k} = {v}\n");
        }
    }
    emit(&text)
}
