//! The planner registry: every planner by name, with its options (and their defaults) and a
//! one-line description, built from a specification such as `ga[population=50;generations=200]`.
//!
//! One registry serves every caller (the CLI's `plan`, `evaluate`, `reproduce`, `planners`, and
//! the Python binding), so a spec means the same everywhere and a bad one is the same error
//! everywhere: unknown names and keys, mistyped and out-of-range values are rejected when the
//! spec is parsed, before any work is done. [`PlannerRegistry::builtin`] holds this crate's
//! planners; crates above add theirs with [`PlannerRegistry::register`] (`kessler-learn` adds
//! `ppo`).
//!
//! Every entry declares the objectives it plans for. One name may have several entries for
//! disjoint objectives (`beam` over tours is not `beam` over campaigns: other options, another
//! search); a spec is built for an objective, and a name with no entry for it is refused with a
//! message naming the planner and the objective.
//!
//! Planners do not depend on the scenario (a planner reads what it needs of the transfer model
//! from the problem), so one built planner plans any number of problems, from any thread.
//!
//! ```
//! use kessler_planners::{Objective, registry::PlannerRegistry};
//! let registry = PlannerRegistry::builtin();
//! let beam = registry.build("beam[width=32]", Objective::MinTime).unwrap();
//! assert_eq!(beam.name(), "beam");
//! assert!(registry.build("beam[widht=32]", Objective::MinTime).is_err());
//! assert!(registry.build("random", Objective::MaxVisits).is_err());
//! ```

use std::sync::Arc;

use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::{Map, Value};

use crate::campaign::{
    CampaignBeam, CampaignBeamOptions, CampaignExact, CampaignExactOptions, CampaignGa,
    CampaignGaOptions, CampaignGreedy, CampaignLocal, CampaignLocalOptions, CampaignMcts,
    CampaignMctsOptions,
};
use crate::fleet::planner::{FLEET_OBJECTIVES, FleetPlanner};
use crate::objective::Objective;
use crate::plan::{PlanError, Planner, SUBSET_OBJECTIVES, TOUR_OBJECTIVES};
use crate::planners::{
    BeamPlanner, ExactPlanner, GaPlanner, GreedyPlanner, LocalOptions, LocalSearch, MctsPlanner,
    RandomPlanner,
};

/// Builds a planner from complete options (the entry's defaults with the spec's keys merged
/// in); the registry and the objective are passed so that a planner can build another for the
/// same objective (`local`'s start).
pub type BuildFn<P> = dyn Fn(&Map<String, Value>, &PlannerRegistry<P>, Objective) -> Result<Box<P>, String>
    + Send
    + Sync;

/// One planner of the registry (`P`: the planner trait, [`Planner`]).
pub struct PlannerEntry<P: ?Sized + 'static = dyn Planner> {
    pub name: &'static str,
    /// The objectives it plans for.
    pub objectives: &'static [Objective],
    /// One line for `kessler planners`.
    pub about: &'static str,
    /// Every option with its default (a JSON object; empty when the planner has none).
    pub defaults: Map<String, Value>,
    build: Arc<BuildFn<P>>,
}

impl<P: ?Sized + 'static> Clone for PlannerEntry<P> {
    fn clone(&self) -> Self {
        Self {
            name: self.name,
            objectives: self.objectives,
            about: self.about,
            defaults: self.defaults.clone(),
            build: self.build.clone(),
        }
    }
}

impl<P: ?Sized + 'static> std::fmt::Debug for PlannerEntry<P> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlannerEntry")
            .field("name", &self.name)
            .field("defaults", &self.defaults)
            .finish()
    }
}

impl<P: ?Sized + 'static> PlannerEntry<P> {
    /// An entry from a build function and the defaults it documents.
    pub fn new(
        (name, objectives): (&'static str, &'static [Objective]),
        about: &'static str,
        defaults: Map<String, Value>,
        build: impl Fn(&Map<String, Value>, &PlannerRegistry<P>, Objective) -> Result<Box<P>, String>
        + Send
        + Sync
        + 'static,
    ) -> Self {
        Self {
            name,
            objectives,
            about,
            defaults,
            build: Arc::new(build),
        }
    }

    /// The usual entry: the options are the fields of `T` (serde), its `Default` are the
    /// defaults, `validate` checks a value and `make` turns it into the planner.
    pub fn from_options<T>(
        name: (&'static str, &'static [Objective]),
        about: &'static str,
        validate: fn(&T) -> Result<(), PlanError>,
        make: fn(T) -> Box<P>,
    ) -> Self
    where
        T: Default + Serialize + DeserializeOwned + 'static,
    {
        Self::new(name, about, options_of(&T::default()), move |opts, _, _| {
            let value: T = from_options(opts)?;
            validate(&value).map_err(|e| e.to_string())?;
            Ok(make(value))
        })
    }

    /// The entry as `kessler planners --json` lists it.
    pub fn describe(&self) -> Value {
        serde_json::json!({
            "name": self.name,
            "objectives": self.objectives.iter().map(|o| o.name()).collect::<Vec<_>>(),
            "options": self.defaults,
            "about": self.about,
        })
    }
}

/// The fields of an options value as a JSON object (empty for a unit struct).
pub fn options_of<T: Serialize>(value: &T) -> Map<String, Value> {
    match serde_json::to_value(value) {
        Ok(Value::Object(m)) => m,
        _ => Map::new(),
    }
}

/// Options read back into their struct; the message is serde's (field and expected type).
pub fn from_options<T: DeserializeOwned>(options: &Map<String, Value>) -> Result<T, String> {
    serde_json::from_value(Value::Object(options.clone())).map_err(|e| e.to_string())
}

/// A parsed planner specification: `NAME`, `NAME[key=value;…]`, or `local:START[…]`.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerSpec {
    /// The text as given: the planner's label in tables and files.
    pub text: String,
    pub name: String,
    /// The keys given (not yet merged with the defaults).
    pub options: Map<String, Value>,
}

impl PlannerSpec {
    /// Splits the text into a name and options. Values are read as a boolean, an integer, a
    /// finite number, `none`/`null` (an unset optional value) or else a string.
    pub fn parse(text: &str) -> Result<Self, PlanError> {
        let text = text.trim();
        let bad = |message: String| PlanError::BadSpec {
            spec: text.to_string(),
            message,
        };
        let (head, body) = match text.find('[') {
            None => (text, None),
            Some(open) => {
                let body = text[open + 1..]
                    .strip_suffix(']')
                    .ok_or_else(|| bad("options must end with ']'".into()))?;
                (&text[..open], Some(body))
            }
        };
        let mut options = Map::new();
        let name = match head.split_once(':') {
            Some(("local", start)) if !start.trim().is_empty() => {
                options.insert("start".into(), Value::String(start.trim().to_string()));
                "local".to_string()
            }
            Some(_) => return Err(bad("only `local:START` takes a start planner".into())),
            None => head.trim().to_string(),
        };
        if name.is_empty() {
            return Err(bad("no planner name".into()));
        }
        for part in body
            .unwrap_or("")
            .split(';')
            .map(str::trim)
            .filter(|p| !p.is_empty())
        {
            let (k, v) = part
                .split_once('=')
                .ok_or_else(|| bad(format!("option {part:?} is not key=value")))?;
            let (k, v) = (k.trim(), v.trim());
            let value = if let Ok(b) = v.parse::<bool>() {
                Value::Bool(b)
            } else if let Ok(i) = v.parse::<u64>() {
                Value::from(i)
            } else if let Ok(x) = v.parse::<f64>() {
                serde_json::Number::from_f64(x)
                    .map(Value::Number)
                    .ok_or_else(|| bad(format!("{k} = {v} is not a finite number")))?
            } else if v.eq_ignore_ascii_case("none") || v.eq_ignore_ascii_case("null") {
                Value::Null
            } else if v.contains(char::is_whitespace) {
                // A list: numbers separated by spaces (`refine_shifts_days=-1 1`).
                let items = v
                    .split_whitespace()
                    .map(|w| {
                        w.parse::<f64>()
                            .ok()
                            .and_then(serde_json::Number::from_f64)
                            .map(Value::Number)
                            .ok_or_else(|| bad(format!("{k} = {v}: `{w}` is not a finite number")))
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                Value::Array(items)
            } else {
                Value::String(v.to_string())
            };
            if options.insert(k.to_string(), value).is_some() {
                return Err(bad(format!("option {k:?} is given twice")));
            }
        }
        Ok(Self {
            text: text.to_string(),
            name,
            options,
        })
    }
}

/// Planners by name (`P`: the planner trait, as in [`PlannerEntry`]).
pub struct PlannerRegistry<P: ?Sized + 'static = dyn Planner> {
    entries: Vec<PlannerEntry<P>>,
}

impl<P: ?Sized + 'static> Default for PlannerRegistry<P> {
    fn default() -> Self {
        Self {
            entries: Vec::new(),
        }
    }
}

impl<P: ?Sized + 'static> Clone for PlannerRegistry<P> {
    fn clone(&self) -> Self {
        Self {
            entries: self.entries.clone(),
        }
    }
}

impl<P: ?Sized + 'static> std::fmt::Debug for PlannerRegistry<P> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlannerRegistry")
            .field("entries", &self.entries)
            .finish()
    }
}

fn boxed(p: impl Planner + 'static) -> Box<dyn Planner> {
    Box::new(p)
}

impl PlannerRegistry<dyn Planner> {
    /// This crate's planners: random, greedy, ga, beam, exact, local over tours, and greedy,
    /// beam, ga, local, exact over campaigns.
    pub fn builtin() -> Self {
        let mut r = Self::new();
        register_tour_planners(&mut r);
        register_subset_planners(&mut r);
        register_fleet_planners(&mut r);
        r
    }
}

/// The planners of fleets (`min-cost`).
fn register_fleet_planners(r: &mut PlannerRegistry) {
    use crate::fleet::planner::{BeamOptions, GreedyOptions, PilotOptions};
    let fleets = FLEET_OBJECTIVES;
    r.register(PlannerEntry::from_options::<GreedyOptions>(
        ("fleet-greedy", fleets),
        "missions grown one best transfer at a time, the campaign mission after mission; flown with drift legs",
        |o| o.0.validate("fleet-greedy"),
        |o| boxed(FleetPlanner { name: "fleet-greedy", options: o.0 }),
    ));
    r.register(PlannerEntry::from_options::<BeamOptions>(
        ("fleet-beam", fleets),
        "missions by beam search on the leg estimate, the campaign mission after mission; flown with drift legs",
        |o| o.0.validate("fleet-beam"),
        |o| boxed(FleetPlanner { name: "fleet-beam", options: o.0 }),
    ));
    r.register(PlannerEntry::from_options::<PilotOptions>(
        ("fleet-pilot", fleets),
        "missions by beam search, each chosen by its greedy completion of the campaign (pilot method), leftovers repaired",
        |o| o.0.validate("fleet-pilot"),
        |o| boxed(FleetPlanner { name: "fleet-pilot", options: o.0 }),
    ));
}

/// The planners that visit every object.
fn register_tour_planners(r: &mut PlannerRegistry) {
    let tours = TOUR_OBJECTIVES;
    // min-dv (visit every object, least total Δv) is planned by the planners whose rule does not
    // assume least time: random draws, and greedy by the cheapest next leg.
    let any_tour = &[Objective::MinTime, Objective::MinDv];
    r.register(PlannerEntry::from_options::<RandomPlanner>(
        ("random", any_tour),
        "a uniformly random visiting order (infeasible draws redrawn)",
        RandomPlanner::validate,
        |p| Box::new(p),
    ));
    r.register(PlannerEntry::new(
        ("greedy", any_tour),
        "the seed's baseline: always the object reached soonest (min-dv: the cheapest leg)",
        Map::new(),
        |_, _, _| Ok(boxed(GreedyPlanner)),
    ));
    r.register(PlannerEntry::from_options::<GaPlanner>(
        ("ga", tours),
        "the seed's genetic algorithm over permutations (DEAP-style operators)",
        GaPlanner::validate,
        |p| Box::new(p),
    ));
    r.register(PlannerEntry::from_options::<BeamPlanner>(
        ("beam", tours),
        "beam search over partial tours, keeping the `width` earliest-arriving",
        BeamPlanner::validate,
        |p| Box::new(p),
    ));
    r.register(PlannerEntry::from_options::<MctsPlanner>(
        ("mcts", tours),
        "Monte Carlo tree search (UCT) over visiting orders, greedy or random rollouts, greedy's tour as the first incumbent",
        MctsPlanner::validate,
        |p| Box::new(p),
    ));
    r.register(PlannerEntry::from_options::<ExactPlanner>(
        ("exact", tours),
        "optimal tour: DP for FIFO models, branch and bound otherwise, within a time limit",
        ExactPlanner::validate,
        |p| Box::new(p),
    ));
    let mut local_defaults = options_of(&LocalOptions::default());
    local_defaults.insert("start".into(), Value::String("greedy".into()));
    r.register(PlannerEntry::new(
        ("local", tours),
        "local search (swap, 2-opt, or-opt) from the tour of `start` (`local:ga` = start=ga)",
        local_defaults,
        |opts, registry, objective| {
            let mut opts = opts.clone();
            let start = match opts.remove("start") {
                Some(Value::String(s)) => s,
                other => return Err(format!("start must be a planner name, got {other:?}")),
            };
            if start == "local" || start.starts_with("local:") {
                return Err("start cannot be another local search".into());
            }
            let options: LocalOptions = from_options(&opts)?;
            options.validate().map_err(|e| e.to_string())?;
            let start = registry
                .build(&start, objective)
                .map_err(|e| format!("start: {e}"))?;
            Ok(boxed(LocalSearch { start, options }))
        },
    ));
}

/// The planners that choose a subset (SPEC §10's campaigns).
fn register_subset_planners(r: &mut PlannerRegistry) {
    let subsets = SUBSET_OBJECTIVES;
    r.register(PlannerEntry::new(
        ("greedy", subsets),
        "the reachable object with the most weight per km/s of its leg, refuelling when stuck",
        Map::new(),
        |_, _, _| Ok(boxed(CampaignGreedy)),
    ));
    r.register(PlannerEntry::from_options::<CampaignBeamOptions>(
        ("beam", subsets),
        "beam search over partial campaigns, ranked by weight, then budget and time used",
        CampaignBeamOptions::validate,
        |options| boxed(CampaignBeam { options }),
    ));
    r.register(PlannerEntry::from_options::<CampaignMctsOptions>(
        ("mcts", subsets),
        "Monte Carlo tree search (UCT) over partial campaigns, greedy or random rollouts, greedy's campaign as the first incumbent",
        CampaignMctsOptions::validate,
        |options| boxed(CampaignMcts { options }),
    ));
    r.register(PlannerEntry::from_options::<CampaignGaOptions>(
        ("ga", subsets),
        "genetic algorithm over priority orders decoded into a subset and an order",
        CampaignGaOptions::validate,
        |options| boxed(CampaignGa { options }),
    ));
    r.register(PlannerEntry::from_options::<CampaignLocalOptions>(
        ("local", subsets),
        "local search (insertion moves over priority orders) from greedy's campaign",
        CampaignLocalOptions::validate,
        |options| boxed(CampaignLocal { options }),
    ));
    r.register(PlannerEntry::from_options::<CampaignExactOptions>(
        ("exact", subsets),
        "depth-first branch and bound with knapsack bounds: the proven optimum of small sets",
        CampaignExactOptions::validate,
        |options| boxed(CampaignExact { options }),
    ));
}

impl<P: ?Sized + 'static> PlannerRegistry<P> {
    /// An empty registry.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds `entry`, replacing the entry of the same name that plans for any of its
    /// objectives.
    pub fn register(&mut self, entry: PlannerEntry<P>) {
        let overlaps = |e: &PlannerEntry<P>| {
            e.name == entry.name && e.objectives.iter().any(|o| entry.objectives.contains(o))
        };
        match self.entries.iter_mut().find(|e| overlaps(e)) {
            Some(e) => *e = entry,
            None => self.entries.push(entry),
        }
    }

    /// Every entry, in registration order.
    pub fn entries(&self) -> &[PlannerEntry<P>] {
        &self.entries
    }

    /// The entry of `name` for `objective`.
    pub fn get(&self, name: &str, objective: Objective) -> Option<&PlannerEntry<P>> {
        self.entries
            .iter()
            .find(|e| e.name == name && e.objectives.contains(&objective))
    }

    /// Every planner name, in registration order, once.
    pub fn names(&self) -> Vec<&'static str> {
        let mut names: Vec<&'static str> = Vec::new();
        for e in &self.entries {
            if !names.contains(&e.name) {
                names.push(e.name);
            }
        }
        names
    }

    /// The names of the planners for `objective`, in registration order.
    pub fn names_for(&self, objective: Objective) -> Vec<&'static str> {
        self.entries
            .iter()
            .filter(|e| e.objectives.contains(&objective))
            .map(|e| e.name)
            .collect()
    }

    /// The entry of `spec` for `objective` and its complete options (its keys over the
    /// entry's defaults); unknown names and keys, and a planner that does not plan for the
    /// objective, are errors.
    pub fn resolve(
        &self,
        spec: &PlannerSpec,
        objective: Objective,
    ) -> Result<(&PlannerEntry<P>, Map<String, Value>), PlanError> {
        let entry = self.get(&spec.name, objective).ok_or_else(|| {
            let supported: Vec<&str> = self
                .entries
                .iter()
                .filter(|e| e.name == spec.name)
                .flat_map(|e| e.objectives.iter().map(|o| o.name()))
                .collect();
            if supported.is_empty() {
                PlanError::UnknownPlanner {
                    name: spec.name.clone(),
                    known: self.names().join(", "),
                }
            } else {
                PlanError::Unsupported {
                    planner: spec.name.clone(),
                    objective,
                    supported: format!(
                        "{}; the planners for {objective}: {}",
                        supported.join(", "),
                        self.names_for(objective).join(", ")
                    ),
                }
            }
        })?;
        let mut options = entry.defaults.clone();
        for (k, v) in &spec.options {
            // `local:START` is the spelling of a start option: say so where there is none.
            if k == "start" && !options.contains_key(k) && spec.text.contains(':') {
                return Err(PlanError::BadSpec {
                    spec: spec.text.clone(),
                    message: format!(
                        "{} for {objective} starts from greedy's plan and takes no start planner \
                         (`local:START` is for tours)",
                        entry.name
                    ),
                });
            }
            if !options.contains_key(k) {
                let known: Vec<&str> = entry.defaults.keys().map(String::as_str).collect();
                return Err(PlanError::BadSpec {
                    spec: spec.text.clone(),
                    message: if known.is_empty() {
                        format!("unknown option {k:?}: {} takes no options", entry.name)
                    } else {
                        format!(
                            "unknown option {k:?} ({}'s options: {})",
                            entry.name,
                            known.join(", ")
                        )
                    },
                });
            }
            options.insert(k.clone(), v.clone());
        }
        Ok((entry, options))
    }

    /// Builds the planner of a parsed spec for `objective`.
    pub fn build_spec(
        &self,
        spec: &PlannerSpec,
        objective: Objective,
    ) -> Result<Box<P>, PlanError> {
        let (entry, options) = self.resolve(spec, objective)?;
        self.build_resolved(spec, entry, &options, objective)
    }

    /// Builds `spec`'s planner from its entry and complete options ([`Self::resolve`]).
    fn build_resolved(
        &self,
        spec: &PlannerSpec,
        entry: &PlannerEntry<P>,
        options: &Map<String, Value>,
        objective: Objective,
    ) -> Result<Box<P>, PlanError> {
        (entry.build)(options, self, objective).map_err(|message| PlanError::BadSpec {
            spec: spec.text.clone(),
            message,
        })
    }

    /// Parses and builds `spec` (see [`PlannerSpec::parse`]) for `objective`.
    pub fn build(&self, spec: &str, objective: Objective) -> Result<Box<P>, PlanError> {
        self.build_spec(&PlannerSpec::parse(spec)?, objective)
    }

    /// Every planner of a comma-separated list (`all`: one of each for the objective, with
    /// defaults), built once for `objective` and labelled with its spec as given. Fails on the
    /// first bad spec.
    pub fn build_list(
        &self,
        list: &str,
        objective: Objective,
    ) -> Result<Vec<NamedPlanner<P>>, PlanError> {
        let specs: Vec<String> = if list.trim() == "all" {
            self.names_for(objective)
                .into_iter()
                .map(String::from)
                .collect()
        } else {
            split_list(list)
        };
        if specs.is_empty() {
            return Err(PlanError::BadSpec {
                spec: list.to_string(),
                message: "no planner given".into(),
            });
        }
        specs
            .iter()
            .map(|text| {
                let spec = PlannerSpec::parse(text)?;
                let (entry, options) = self.resolve(&spec, objective)?;
                Ok(NamedPlanner {
                    label: spec.text.clone(),
                    planner: Arc::from(self.build_resolved(&spec, entry, &options, objective)?),
                    resolved: format!("{}{}", entry.name, Value::Object(options)),
                })
            })
            .collect()
    }
}

/// Splits a comma-separated list of specs; commas inside `[…]` belong to the options.
pub fn split_list(list: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut depth = 0usize;
    let mut current = String::new();
    for c in list.chars() {
        match c {
            '[' => depth += 1,
            ']' => depth = depth.saturating_sub(1),
            ',' if depth == 0 => {
                out.push(std::mem::take(&mut current));
                continue;
            }
            _ => {}
        }
        current.push(c);
    }
    out.push(current);
    out.into_iter()
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .collect()
}

/// A built planner and the label it is reported under (the spec as given, so `ga` and
/// `ga[population=50]` stay apart).
pub struct NamedPlanner<P: ?Sized = dyn Planner> {
    pub label: String,
    pub planner: Arc<P>,
    /// The planner's name and complete options (defaults included) as JSON: what the label
    /// means in this version, for run fingerprints.
    pub resolved: String,
}

impl<P: ?Sized> Clone for NamedPlanner<P> {
    fn clone(&self) -> Self {
        Self {
            label: self.label.clone(),
            planner: self.planner.clone(),
            resolved: self.resolved.clone(),
        }
    }
}

impl<P: ?Sized> std::fmt::Debug for NamedPlanner<P> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NamedPlanner")
            .field("label", &self.label)
            .finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_list_option_is_numbers_separated_by_spaces() {
        let spec = PlannerSpec::parse("fleet-pilot[refine_shifts_days=-1 0.5 1]").unwrap();
        assert_eq!(
            spec.options.get("refine_shifts_days"),
            Some(&serde_json::json!([-1.0, 0.5, 1.0]))
        );
        let e = PlannerSpec::parse("fleet-pilot[refine_shifts_days=1 x]").unwrap_err();
        assert!(e.to_string().contains("`x` is not a finite number"), "{e}");
        let one: crate::fleet::FleetOptions =
            serde_json::from_value(serde_json::json!({"refine_shifts_days": 2.0})).unwrap();
        assert_eq!(one.refine_shifts_days, vec![2.0]);
    }

    #[test]
    fn options_override_defaults_and_bad_ones_are_errors() {
        let r = PlannerRegistry::builtin();
        let spec =
            PlannerSpec::parse("ga[population=20;generations=5;seed_with_greedy=true]").unwrap();
        assert_eq!(spec.name, "ga");
        let (_, opts) = r.resolve(&spec, Objective::MinTime).unwrap();
        let ga: GaPlanner = from_options(&opts).unwrap();
        assert_eq!(
            (ga.population, ga.generations, ga.seed_with_greedy),
            (20, 5, true)
        );
        for good in [
            "beam[width=3]",
            "exact[time_limit_s=2.5]",
            "exact[time_limit_s=none]",
            "local:beam[max_evaluations=100]",
            "local[start=ga;swap=false]",
            "greedy",
        ] {
            assert!(r.build(good, Objective::MinTime).is_ok(), "{good}");
        }
        assert_eq!(
            r.build("local:beam", Objective::MinTime).unwrap().name(),
            "local(beam)"
        );
        for (bad, says) in [
            ("ga[populaton=20]", "unknown option \"populaton\""),
            ("ga[population=-3]", "expected usize"),
            ("ga[population=0]", "population: must be at least 2"),
            ("ga[population=20", "must end with ']'"),
            ("greedy[x=1]", "greedy takes no options"),
            ("exact[time_limit_s=1e19]", "time_limit_s"),
            ("ga[time_limit_s=1e300]", "time_limit_s"),
            ("local[time_limit_s=-1]", "time_limit_s"),
            ("local:local", "another local search"),
            ("local:nonsense", "unknown planner \"nonsense\""),
            ("beam[width=1;width=2]", "given twice"),
            ("nonsense", "unknown planner \"nonsense\""),
        ] {
            let e = r
                .build(bad, Objective::MinTime)
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default();
            assert!(e.contains(says), "{bad}: {e}");
        }
    }

    #[test]
    fn lists_split_outside_brackets() {
        assert_eq!(
            split_list("greedy, ga[population=5], beam"),
            vec!["greedy", "ga[population=5]", "beam"]
        );
        let r = PlannerRegistry::builtin();
        let all = r.build_list("all", Objective::MinTime).unwrap();
        assert_eq!(
            all.iter().map(|p| p.label.as_str()).collect::<Vec<_>>(),
            ["random", "greedy", "ga", "beam", "mcts", "exact", "local"]
        );
        assert!(r.build_list(" , ", Objective::MinTime).is_err());
        let all = r.build_list("all", Objective::MaxVisits).unwrap();
        assert_eq!(
            all.iter().map(|p| p.label.as_str()).collect::<Vec<_>>(),
            ["greedy", "beam", "mcts", "ga", "local", "exact"]
        );
    }

    #[test]
    fn every_entry_builds_with_its_defaults_and_describes_itself() {
        let r = PlannerRegistry::builtin();
        for e in r.entries() {
            for &o in e.objectives {
                assert!(r.build(e.name, o).is_ok(), "{} for {o}", e.name);
            }
            let d = e.describe();
            assert_eq!(d["name"], e.name);
            assert!(d["options"].is_object() && !e.about.is_empty());
        }
        assert_eq!(
            r.get("beam", Objective::MinTime).unwrap().defaults["width"],
            8
        );
    }

    #[test]
    fn a_planner_is_refused_on_an_objective_it_does_not_plan_for() {
        let r = PlannerRegistry::builtin();
        let e = r
            .build("random", Objective::MaxVisits)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            e.contains("planner random does not plan for the objective max-visits")
                && e.contains("it plans for: min-time")
                && e.contains("the planners for max-visits: greedy, beam, mcts, ga, local, exact"),
            "{e}"
        );
        // The same name means the planner of the problem's kind, with that kind's options.
        assert!(r.build("beam[merge=true]", Objective::MinTime).is_ok());
        assert!(r.build("beam[merge=true]", Objective::MaxVisits).is_err());
    }
}
