//! The whole planner registry: the planners of `kessler-planners` and `ppo`, the trained
//! policy as a planner.

use std::path::Path;

use kessler_planners::registry::{PlannerEntry, PlannerRegistry, from_options};
use serde::{Deserialize, Serialize};

use crate::planner::{PolicyFile, PpoPlanner, shipped_policy};

/// Options of the `ppo` planner.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PpoOptions {
    /// `default` (the shipped policy) or a policy file written by `kessler train`.
    pub policy: String,
    /// Sample from the policy instead of taking its most probable action.
    pub stochastic: bool,
}

impl Default for PpoOptions {
    fn default() -> Self {
        Self {
            policy: "default".into(),
            stochastic: false,
        }
    }
}

impl PpoOptions {
    /// The policy file these options name, loaded and checked.
    pub fn load_policy(&self) -> Result<PolicyFile, String> {
        let loaded = match self.policy.as_str() {
            "default" => shipped_policy(),
            path => PolicyFile::load(Path::new(path)),
        };
        loaded.map_err(|e| e.to_string())
    }
}

/// The `ppo` entry; `default_policy` (e.g. the CLI's `--policy FILE`) replaces the shipped
/// policy as the default of its `policy` option.
pub fn ppo_entry(default_policy: Option<&Path>) -> PlannerEntry {
    let defaults = PpoOptions {
        policy: default_policy.map_or_else(|| "default".into(), |p| p.display().to_string()),
        ..PpoOptions::default()
    };
    let defaults = kessler_planners::registry::options_of(&defaults);
    PlannerEntry::new(
        "ppo",
        "the masked-PPO policy: at each stop, the object it rates most probable",
        defaults,
        |opts, _| {
            let options: PpoOptions = from_options(opts)?;
            let file = options.load_policy()?;
            let mut planner = PpoPlanner::new(&file).map_err(|e| e.to_string())?;
            planner.stochastic = options.stochastic;
            Ok(Box::new(planner))
        },
    )
}

/// Every planner kessler has: [`PlannerRegistry::builtin`] and `ppo` (its default policy is
/// `default_policy`, or the shipped one).
pub fn registry(default_policy: Option<&Path>) -> PlannerRegistry {
    let mut r = PlannerRegistry::builtin();
    r.register(ppo_entry(default_policy));
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ppo_is_registered_with_its_options() {
        let r = registry(None);
        assert_eq!(
            r.names(),
            ["random", "greedy", "ga", "beam", "exact", "local", "ppo"]
        );
        assert_eq!(r.get("ppo").unwrap().defaults["policy"], "default");
        assert_eq!(r.build("ppo").unwrap().name(), "ppo");
        assert_eq!(
            r.build("ppo[stochastic=true]").unwrap().name(),
            "ppo-sampled"
        );
        let e = r
            .build("ppo[policy=/no/such/file.json]")
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("/no/such/file.json"), "{e}");
        assert!(r.build("ppo[temperature=2]").is_err());
        let custom = registry(Some(Path::new("/tmp/p.json")));
        assert_eq!(custom.get("ppo").unwrap().defaults["policy"], "/tmp/p.json");
    }
}
