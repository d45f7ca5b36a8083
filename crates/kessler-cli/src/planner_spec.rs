//! Planner specifications on the command line: `NAME` or `NAME[key=value;key=value]`, read by
//! the one planner registry of the library ([`kessler_learn::registry`]).

use std::path::Path;

use anyhow::Result;
use kessler_planners::{NamedPlanner, Objective};

/// Every planner of a comma-separated list (or `all`), built once for `objective`; `policy` is
/// the `ppo` planners' default policy file (`--policy`).
pub fn build_list(
    list: &str,
    policy: Option<&Path>,
    objective: Objective,
) -> Result<Vec<NamedPlanner>> {
    Ok(kessler_learn::registry(policy).build_list(list, objective)?)
}
