//! The whole planner registry: the planners of `kessler-planners` and `ppo`, the trained
//! policy as a planner.

use std::path::Path;

use kessler_planners::TOUR_OBJECTIVES;
use kessler_planners::registry::{PlannerEntry, PlannerRegistry, from_options};
use serde::{Deserialize, Serialize};

use crate::planner::{Decode, PpoPlanner, shipped_policy, shipped_seed_policy};
use crate::policy_file::PolicyFile;

/// Options of the `ppo` planner.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PpoOptions {
    /// `default` (the shipped `pointer` policy), `seed-mlp` (the shipped seed-faithful
    /// policy) or a policy file written by `kessler train`.
    pub policy: String,
    /// `auto` (`guided` with the shipped policy, `greedy` with any other), `guided` (the
    /// learned leg-time guide steering a search of `width` prefixes and `expand` exact legs a
    /// step: the fast mode), `greedy` (the policy's most probable object at each stop),
    /// `sample` (`samples` rollouts of the policy, the best kept) or `beam` (beam search of
    /// `width` over the policy).
    pub decode: String,
    /// Rollouts of `decode=sample`.
    pub samples: usize,
    /// Beam width of `decode=beam` and prefixes kept by `decode=guided`.
    pub width: usize,
    /// `decode=guided`: exact legs computed per step.
    pub expand: usize,
    /// `decode=guided`: follow greedy's tour beside the search and keep it as the incumbent
    /// (never worse than greedy, at greedy's cost on top).
    pub incumbent: bool,
    /// `decode=guided`: `width` and `expand` are for 10 objects and grow with the scenario's
    /// size (the exact legs in proportion, the beam as the square root).
    pub scale: bool,
    /// `decode=guided`: `default` (the shipped leg-time guide), `plane` (the hand-made
    /// plane-angle rule) or a guide file from `kessler train-guide`.
    pub guide: String,
    /// Local search (swap, 2-opt, or-opt) from the decoded tour.
    pub polish: bool,
    /// `decode=sample`: the logits of the sampled rollouts are divided by it.
    pub temperature: f64,
    /// Greedy decoding only: one rollout drawn from the policy instead of its most probable
    /// actions.
    pub stochastic: bool,
}

/// Default rollouts of `decode=sample`.
pub const DEFAULT_SAMPLES: usize = 16;
/// Default beam width of `decode=beam` and `decode=guided`.
pub const DEFAULT_WIDTH: usize = 8;
/// Default exact legs per step of `decode=guided`.
pub const DEFAULT_EXPAND: usize = 8;
/// Default sampling temperature of `decode=sample`.
pub const DEFAULT_TEMPERATURE: f64 = 1.0;
/// Most rollouts or beam width accepted (a bigger one is a typo, not a plan).
pub const MAX_DECODE_WIDTH: usize = 4096;

impl Default for PpoOptions {
    fn default() -> Self {
        Self {
            policy: "default".into(),
            decode: "auto".into(),
            samples: DEFAULT_SAMPLES,
            width: DEFAULT_WIDTH,
            expand: DEFAULT_EXPAND,
            incumbent: false,
            scale: true,
            guide: "default".into(),
            polish: false,
            temperature: DEFAULT_TEMPERATURE,
            stochastic: false,
        }
    }
}

impl PpoOptions {
    /// The policy file these options name, loaded and checked.
    pub fn load_policy(&self) -> Result<PolicyFile, String> {
        let loaded = match self.policy.as_str() {
            "default" => shipped_policy(),
            "seed-mlp" => shipped_seed_policy(),
            path => PolicyFile::load(Path::new(path)),
        };
        loaded.map_err(|e| e.to_string())
    }

    /// The decoding these options ask for.
    pub fn decode(&self) -> Result<Decode, String> {
        let count = |name: &str, k: usize| {
            if (1..=MAX_DECODE_WIDTH).contains(&k) {
                Ok(k)
            } else {
                Err(format!("{name} must be in 1..={MAX_DECODE_WIDTH}, got {k}"))
            }
        };
        let guided = || {
            crate::guided::check_size("ppo", self.width, self.expand, self.incumbent, self.scale)
                .map(Decode::Guided)
                .map_err(|e| e.to_string())
        };
        // Every count is in range whichever decoding uses it: a setting is never accepted
        // under one decoding and refused under another.
        count("samples", self.samples)?;
        let decode = match self.decode.as_str() {
            "auto" if self.policy == "default" && !self.stochastic => guided()?,
            "auto" | "greedy" => Decode::Greedy,
            "guided" => guided()?,
            "sample" => Decode::Sample {
                samples: count("samples", self.samples)?,
            },
            "beam" => Decode::Beam {
                width: count("width", self.width)?,
            },
            other => {
                return Err(format!(
                    "decode must be auto, guided, greedy, sample or beam, got {other:?}"
                ));
            }
        };
        if !(self.temperature.is_finite() && self.temperature > 0.0 && self.temperature <= 1e3) {
            return Err(format!(
                "temperature must be in (0, 1000], got {}",
                self.temperature
            ));
        }
        if self.stochastic && decode != Decode::Greedy {
            return Err("stochastic applies to decode=greedy only".into());
        }
        Ok(decode)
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
        ("ppo", TOUR_OBJECTIVES),
        "the learned planner's fast mode: the learned leg-time guide steering a narrow search \
         (decode=guided, the default); or the policy (pointer network over leg features; \
         seed-mlp: the seed's MLP) decoded greedily, by sampling or by beam search; optionally \
         polished by local search",
        defaults,
        |opts, _, _| {
            let options: PpoOptions = from_options(opts)?;
            let decode = options.decode()?;
            let file = options.load_policy()?;
            let mut planner = PpoPlanner::new(&file).map_err(|e| e.to_string())?;
            planner.stochastic = options.stochastic;
            planner.decode = decode;
            planner.polish = options.polish;
            planner.temperature = options.temperature;
            if matches!(decode, Decode::Guided(_)) {
                planner.guide = Some(
                    crate::guided::Guide::named(&options.guide)
                        .map_err(|m| format!("ppo: option guide: {m}"))?,
                );
            }
            Ok(Box::new(planner) as Box<dyn kessler_planners::Planner>)
        },
    )
}

/// Every planner kessler has: [`PlannerRegistry::builtin`] and `ppo` for tours and for
/// campaigns (its default policy is `default_policy`, or the shipped one of each kind).
pub fn registry(default_policy: Option<&Path>) -> PlannerRegistry {
    let mut r = PlannerRegistry::builtin();
    r.register(ppo_entry(default_policy));
    r.register(crate::guided::search_entry());
    r.register(crate::campaign::campaign_ppo_entry(default_policy));
    r.register(crate::campaign_guided::campaign_search_entry());
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    use kessler_planners::Objective;

    #[test]
    fn ppo_is_registered_with_its_options() {
        let r = registry(None);
        assert_eq!(
            r.names(),
            [
                "random",
                "greedy",
                "ga",
                "beam",
                "mcts",
                "exact",
                "local",
                "fleet-greedy",
                "fleet-beam",
                "fleet-pilot",
                "ppo",
                "ppo-search"
            ]
        );
        assert_eq!(
            r.get("ppo", Objective::MinTime).unwrap().defaults["policy"],
            "default"
        );
        assert_eq!(r.build("ppo", Objective::MinTime).unwrap().name(), "ppo");
        assert_eq!(
            r.build("ppo[decode=greedy]", Objective::MinTime)
                .unwrap()
                .name(),
            "ppo-greedy"
        );
        assert_eq!(
            r.build("ppo[stochastic=true]", Objective::MinTime)
                .unwrap()
                .name(),
            "ppo-sampled"
        );
        let e = r
            .build("ppo[policy=/no/such/file.json]", Objective::MinTime)
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("/no/such/file.json"), "{e}");
        assert!(r.build("ppo[temprature=2]", Objective::MinTime).is_err());
        for bad in [
            "ppo[temperature=0]",
            "ppo[decode=sampel]",
            "ppo[decode=beam;width=0]",
            "ppo[decode=sample;samples=5000]",
            "ppo[decode=sample;stochastic=true]",
        ] {
            assert!(r.build(bad, Objective::MinTime).is_err(), "{bad}");
        }
        assert_eq!(
            r.build(
                "ppo[decode=sample;samples=4;polish=true]",
                Objective::MinTime
            )
            .unwrap()
            .name(),
            "ppo-sample4+local"
        );
        assert_eq!(
            r.build("ppo[decode=beam]", Objective::MinTime)
                .unwrap()
                .name(),
            "ppo-beam8"
        );
        assert!(r.build("ppo[policy=seed-mlp]", Objective::MinTime).is_ok());
        let custom = registry(Some(Path::new("/tmp/p.json")));
        assert_eq!(
            custom.get("ppo", Objective::MinTime).unwrap().defaults["policy"],
            "/tmp/p.json"
        );
    }
}
