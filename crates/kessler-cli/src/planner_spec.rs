//! Planner specifications on the command line: `NAME` or `NAME[key=value;key=value]`, e.g.
//! `ga[population=50;generations=200]`, `beam[width=32]`, `exact[time_limit_s=10]`,
//! `local:ga[max_evaluations=2000]`. Keys are the fields of the planner's options struct
//! (documented defaults in kessler-planners); unknown keys are an error.

use anyhow::{Context, Result, anyhow, bail};
use kessler_learn::{PolicyFile, PpoPlanner};
use kessler_planners::planners::{
    BeamPlanner, ExactPlanner, GaPlanner, GreedyPlanner, LocalSearch, RandomPlanner,
};
use kessler_planners::scenario::ModelSpec;
use kessler_planners::{Planner, planner_by_name};
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::{Map, Value};
use std::path::Path;

/// Splits `name[opts]` into the name and its option map.
fn split(spec: &str) -> Result<(&str, Map<String, Value>)> {
    let spec = spec.trim();
    let Some(open) = spec.find('[') else {
        return Ok((spec, Map::new()));
    };
    let body = spec[open + 1..]
        .strip_suffix(']')
        .ok_or_else(|| anyhow!("planner {spec:?}: options must end with ']'"))?;
    let mut map = Map::new();
    for part in body.split(';').map(str::trim).filter(|p| !p.is_empty()) {
        let (k, v) = part
            .split_once('=')
            .ok_or_else(|| anyhow!("planner {spec:?}: option {part:?} is not key=value"))?;
        let v = v.trim();
        let value = if let Ok(b) = v.parse::<bool>() {
            Value::Bool(b)
        } else if let Ok(i) = v.parse::<u64>() {
            Value::from(i)
        } else if let Ok(x) = v.parse::<f64>() {
            serde_json::Number::from_f64(x)
                .map(Value::Number)
                .ok_or_else(|| anyhow!("planner {spec:?}: {k} = {v} is not a finite number"))?
        } else {
            Value::String(v.to_string())
        };
        map.insert(k.trim().to_string(), value);
    }
    Ok((&spec[..open], map))
}

/// Overrides fields of `base` from `options` (through serde, so types are checked).
fn with_options<T: Serialize + DeserializeOwned>(
    base: T,
    options: &Map<String, Value>,
    spec: &str,
) -> Result<T> {
    let mut value = serde_json::to_value(&base)?;
    let fields = value
        .as_object_mut()
        .ok_or_else(|| anyhow!("planner {spec:?} takes no options"))?;
    for (k, v) in options {
        if !fields.contains_key(k) {
            let known: Vec<&String> = fields.keys().collect();
            bail!("planner {spec:?}: unknown option {k:?} (options: {known:?})");
        }
        fields.insert(k.clone(), v.clone());
    }
    serde_json::from_value(value).with_context(|| format!("planner {spec:?}: bad option value"))
}

/// The policy for `ppo` planners: `--policy FILE`, or the shipped one. Loaded only when one
/// of `planners` is a ppo planner.
pub fn resolve_policy(path: Option<&Path>, planners: &[String]) -> Result<Option<PolicyFile>> {
    if !planners
        .iter()
        .any(|p| split(p).is_ok_and(|(n, _)| n == "ppo"))
    {
        return Ok(None);
    }
    Ok(Some(match path {
        Some(p) => PolicyFile::load(p)?,
        None => kessler_learn::shipped_policy()?,
    }))
}

/// Options of the `ppo` planner.
#[derive(Debug, Clone, Default, Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
struct PpoOptions {
    /// Sample from the policy instead of taking its most probable action.
    stochastic: bool,
}

/// Builds the planner named by `spec` for a scenario whose model is `model`; `ppo` uses
/// `policy` (see [`resolve_policy`]).
pub fn build_planner(
    spec: &str,
    model: &ModelSpec,
    policy: Option<&PolicyFile>,
) -> Result<Box<dyn Planner>> {
    let (name, options) = split(spec)?;
    if name == "ppo" {
        let policy = policy.ok_or_else(|| anyhow!("planner {spec:?}: no policy loaded"))?;
        let opts = with_options(PpoOptions::default(), &options, spec)?;
        let mut p = PpoPlanner::new(policy)?;
        p.stochastic = opts.stochastic;
        return Ok(Box::new(p));
    }
    if options.is_empty() {
        return Ok(planner_by_name(name, model)?);
    }
    Ok(match name {
        "random" => Box::new(with_options(RandomPlanner::default(), &options, spec)?),
        "ga" => Box::new(with_options(GaPlanner::default(), &options, spec)?),
        "beam" => Box::new(with_options(BeamPlanner::default(), &options, spec)?),
        "exact" => Box::new(with_options(
            ExactPlanner::for_model(model),
            &options,
            spec,
        )?),
        "greedy" => bail!("planner {spec:?}: greedy has no options"),
        _ => {
            let start: Box<dyn Planner> = match name {
                "local" => Box::new(GreedyPlanner),
                _ => match name.strip_prefix("local:") {
                    Some(inner) => planner_by_name(inner, model)?,
                    None => return Ok(planner_by_name(name, model)?),
                },
            };
            let mut local = LocalSearch::new(start);
            local.options = with_options(local.options, &options, spec)?;
            Box::new(local)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_override_defaults_and_bad_ones_are_errors() {
        let m = ModelSpec::default();
        let (name, opts) = split("ga[population=20;generations=5;seed_with_greedy=true]").unwrap();
        assert_eq!(name, "ga");
        let ga: GaPlanner = with_options(GaPlanner::default(), &opts, "ga").unwrap();
        assert_eq!(
            (ga.population, ga.generations, ga.seed_with_greedy),
            (20, 5, true)
        );
        assert!(build_planner("beam[width=3]", &m, None).is_ok());
        assert!(build_planner("exact[time_limit_s=2.5]", &m, None).is_ok());
        assert!(build_planner("local:beam[max_evaluations=100]", &m, None).is_ok());
        assert!(build_planner("ga[populaton=20]", &m, None).is_err());
        assert!(build_planner("ga[population=-3]", &m, None).is_err());
        assert!(build_planner("ga[population=20", &m, None).is_err());
        assert!(build_planner("greedy[x=1]", &m, None).is_err());
        assert!(build_planner("nonsense", &m, None).is_err());
    }
}
