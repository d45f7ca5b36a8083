//! The learned leg-time guide and the guided search: the estimate against exact legs, the
//! search against plain beam search, the planners' contracts, training and its resume.

use std::path::PathBuf;

use kessler_learn::guide::{GuideFile, pair_features, shipped_guide};
use kessler_learn::guide_train::{GUIDE_FILE, GuideSpec, train_guide};
use kessler_learn::guided::{Guide, GuidedWidth, guided_search};
use kessler_learn::registry;
use kessler_orbits::{Catalog, LoadOptions};
use kessler_planners::scenario::{ModelSpec, Scenario, sample_scenarios, split_objects};
use kessler_planners::{Objective, Plan, PlanContext, Planner, PlannerRegistry, Stop};
use kessler_transfers::Origin;

fn catalog_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/data/iridium-33-debris-2021-10-02.tle")
}

fn catalog() -> Catalog {
    Catalog::load(&catalog_path(), LoadOptions::default()).unwrap()
}

/// Scenarios of the evaluation split (never seen by the shipped guide).
fn eval_scenarios(count: usize, size: usize, model: &ModelSpec) -> Vec<Scenario> {
    let cat = catalog();
    let pool = split_objects(&cat, 2024).eval;
    sample_scenarios(&cat, &pool, count, size, model, 1).unwrap()
}

/// The plan of `spec` (a planner of `reg`) for `s`, on a fresh problem.
fn plan_with(reg: &PlannerRegistry, spec: &str, s: &Scenario) -> Plan {
    reg.build(spec, Objective::MinTime)
        .unwrap()
        .plan(&s.problem().unwrap(), 0)
        .unwrap()
}

#[test]
fn the_shipped_guide_estimates_exact_legs_it_never_saw() {
    let (_, guide) = shipped_guide().unwrap();
    let mut errors = Vec::new();
    let mut spread = Vec::new();
    for s in eval_scenarios(6, 10, &ModelSpec::default()) {
        let oracle = s.oracle().unwrap();
        for i in 0..10 {
            for j in (0..10).filter(|&j| j != i) {
                let t = 3_000.0 * (i + j) as f64;
                let from = oracle
                    .track(Origin::Object(i))
                    .unwrap()
                    .state_at(t)
                    .unwrap();
                let to = oracle
                    .track(Origin::Object(j))
                    .unwrap()
                    .state_at(t)
                    .unwrap();
                let exact = oracle.leg(Origin::Object(i), j, t).unwrap().unwrap();
                errors
                    .push((guide.estimate(&pair_features(&from, &to)) - exact.duration_s()).abs());
                spread.push(exact.duration_s());
            }
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let m = mean(&spread);
    let sd = (spread.iter().map(|x| (x - m).powi(2)).sum::<f64>() / spread.len() as f64).sqrt();
    let mae = mean(&errors);
    // Far better than knowing only the mean leg time (whose error is about the spread).
    assert!(
        mae < 0.35 * sd,
        "mean error {mae:.0} s against a spread of {sd:.0} s"
    );
}

#[test]
fn an_unpruned_guided_search_is_beam_search() {
    let reg = PlannerRegistry::builtin();
    let (_, learned) = shipped_guide().unwrap();
    let guide = Guide::Learned {
        guide: std::sync::Arc::new(learned),
        digest: String::new(),
    };
    for s in eval_scenarios(3, 8, &ModelSpec::default()) {
        for width in [1, 4] {
            let problem = s.problem().unwrap();
            let ctx = PlanContext::new(&problem, None);
            // Expanding every child leaves nothing to the guide: plain beam search.
            let size = GuidedWidth {
                width,
                expand: 4096,
                incumbent: false,
                scale: false,
            };
            let (order, ttr) = guided_search(&ctx, &guide, size, &[], Stop::START)
                .unwrap()
                .unwrap();
            let beam = plan_with(&reg, &format!("beam[width={width}]"), &s);
            assert_eq!(order, beam.order, "width {width}");
            assert_eq!(ttr, beam.ttr_s());
        }
    }
}

#[test]
fn the_learned_guide_beats_the_hand_made_one_and_plans_fly() {
    let reg = registry(None);
    let (mut learned, mut plane, mut beam) = (0.0, 0.0, 0.0);
    for s in eval_scenarios(6, 10, &ModelSpec::default()) {
        let problem = s.problem().unwrap();
        let a = reg
            .build("ppo-search", Objective::MinTime)
            .unwrap()
            .plan(&problem, 0)
            .unwrap();
        let b = plan_with(&reg, "ppo-search[guide=plane]", &s);
        let c = plan_with(&reg, "beam", &s);
        for plan in [&a, &b] {
            // Every plan is flown on exact legs: its TTR is what the scenario scores.
            let flown = problem.fly(&plan.dests(), false).unwrap();
            assert_eq!(flown.outcome().end_s, plan.ttr_s());
            let mut sorted = plan.order.clone();
            sorted.sort_unstable();
            assert_eq!(sorted, (0..10).collect::<Vec<_>>());
        }
        assert_eq!(a.planner, "ppo-search");
        assert_eq!(b.planner, "ppo-search-plane");
        learned += a.ttr_s();
        plane += b.ttr_s();
        beam += c.ttr_s();
    }
    assert!(
        learned < plane,
        "learned {learned:.0} s, plane {plane:.0} s"
    );
    // At its default size it is at least as good as beam 8 over these scenarios.
    assert!(
        learned <= beam,
        "ppo-search {learned:.0} s, beam {beam:.0} s"
    );
}

#[test]
fn guided_planners_refuse_what_they_cannot_plan() {
    let reg = registry(None);
    for bad in [
        "ppo-search[width=0]",
        "ppo-search[expand=0]",
        "ppo-search[expand=5000]",
        "ppo-search[guide=/no/such/guide.json]",
        "ppo-search[time_limit_s=-1]",
        "ppo-search[widht=3]",
        "ppo[decode=guided;expand=0]",
        "ppo[guide=/no/such/guide.json]",
        // Refused whichever decoding is asked (issue 36: it was accepted with decode=auto).
        "ppo[samples=0]",
        "ppo[decode=greedy;samples=0]",
    ] {
        assert!(reg.build(bad, Objective::MinTime).is_err(), "{bad}");
    }
    // A policy file is not a guide, and says so.
    let policy =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("policies/ppo-pointer-iridium33.json");
    let e = reg
        .build(
            &format!("ppo-search[guide={}]", policy.display()),
            Objective::MinTime,
        )
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("policy file"), "{e}");
    // The shipped guide estimates `paper` legs: on another model it says what to do.
    // Uncapped, so that every leg exists.
    let min_time = ModelSpec::MinTime(kessler_transfers::MinTimeModel {
        dv_leg_max_km_s: f64::INFINITY,
        ..Default::default()
    });
    let s = &eval_scenarios(1, 5, &min_time)[0];
    for spec in ["ppo", "ppo-search"] {
        let e = reg
            .build(spec, Objective::MinTime)
            .unwrap()
            .plan(&s.problem().unwrap(), 0)
            .err()
            .unwrap()
            .to_string();
        assert!(
            e.contains("paper") && e.contains("train-guide") && e.contains("guide=plane"),
            "{e}"
        );
    }
    // The hand-made guide needs no training, so it plans any model.
    let plan = plan_with(&reg, "ppo-search[guide=plane]", s);
    assert_eq!(plan.order.len(), 5);
    // A time limit of zero stops it, and it says so.
    let s = &eval_scenarios(1, 10, &ModelSpec::default())[0];
    let e = reg
        .build("ppo-search[time_limit_s=0]", Objective::MinTime)
        .unwrap()
        .plan(&s.problem().unwrap(), 0)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("time limit"), "{e}");
}

#[test]
fn plain_ppo_is_the_guided_fast_mode_and_other_policies_decode_greedily() {
    let reg = registry(None);
    assert_eq!(reg.build("ppo", Objective::MinTime).unwrap().name(), "ppo");
    assert_eq!(
        reg.build("ppo[decode=greedy]", Objective::MinTime)
            .unwrap()
            .name(),
        "ppo-greedy"
    );
    assert_eq!(
        reg.build("ppo[policy=seed-mlp]", Objective::MinTime)
            .unwrap()
            .name(),
        "ppo-greedy"
    );
    assert_eq!(
        reg.build("ppo[guide=plane]", Objective::MinTime)
            .unwrap()
            .name(),
        "ppo-plane"
    );
    let s = &eval_scenarios(1, 10, &ModelSpec::default())[0];
    let fast = reg.build("ppo", Objective::MinTime).unwrap();
    let plan = fast.plan(&s.problem().unwrap(), 0).unwrap();
    let same = reg
        .build("ppo[decode=guided;width=8;expand=8]", Objective::MinTime)
        .unwrap()
        .plan(&s.problem().unwrap(), 0)
        .unwrap();
    assert_eq!(plan.order, same.order);
    // Online re-planning from the start takes the plan's first object.
    let next = fast
        .next_from(&s.problem().unwrap(), &[], &Stop::START, 0)
        .unwrap();
    assert_eq!(next, plan.order.first().copied());
}

fn spec(pairs: usize, epochs: usize) -> GuideSpec {
    GuideSpec {
        catalogs: vec!["iridium".into()],
        pairs,
        pairs_per_scenario: 40,
        epochs,
        hidden: vec![8],
        batch_size: 64,
        ..GuideSpec::default()
    }
}

#[test]
fn training_is_seeded_and_resumes_exactly() {
    let cat = catalog();
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let quiet = |_| {};
    let straight = train_guide(
        &a,
        spec(400, 4),
        std::slice::from_ref(&cat),
        false,
        "test",
        &quiet,
    )
    .unwrap();
    assert!(straight.pairs > 300, "{} pairs", straight.pairs);
    assert!(straight.validation_mae.is_finite());
    // Two epochs, then resumed to four: the same guide, to the bit.
    train_guide(
        &b,
        spec(400, 2),
        std::slice::from_ref(&cat),
        false,
        "test",
        &quiet,
    )
    .unwrap();
    let resumed = train_guide(
        &b,
        spec(400, 4),
        std::slice::from_ref(&cat),
        true,
        "test",
        &quiet,
    )
    .unwrap();
    assert!(resumed.resumed);
    let read = |d: &std::path::Path| GuideFile::load(&d.join(GUIDE_FILE)).unwrap().0;
    assert_eq!(read(&a).layers, read(&b).layers);
    let log = std::fs::read_to_string(b.join("train_log.csv")).unwrap();
    assert_eq!(log.lines().count(), 5, "{log}");
    // A run is never silently replaced, nor resumed with other inputs.
    let e = train_guide(
        &a,
        spec(400, 4),
        std::slice::from_ref(&cat),
        false,
        "test",
        &quiet,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("--resume"), "{e}");
    let e = train_guide(
        &a,
        spec(800, 4),
        std::slice::from_ref(&cat),
        true,
        "test",
        &quiet,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("pairs"), "{e}");
    // A batch of pairs cut short by a kill is redone, and the result is unchanged.
    let chunks = b.join("chunks.csv");
    let text = std::fs::read_to_string(&chunks).unwrap();
    let kept: Vec<&str> = text.lines().take(3).collect();
    std::fs::write(&chunks, format!("{}\n", kept.join("\n"))).unwrap();
    std::fs::remove_file(b.join("checkpoint.bin")).unwrap();
    std::fs::remove_file(b.join("train_log.csv")).unwrap();
    train_guide(
        &b,
        spec(400, 4),
        std::slice::from_ref(&cat),
        true,
        "test",
        &quiet,
    )
    .unwrap();
    assert_eq!(read(&a).layers, read(&b).layers);
    // The dropped rows are gone from the journal, so it resumes again, and the same.
    let pairs = |d: &std::path::Path| std::fs::read_to_string(d.join("pairs.csv")).unwrap();
    assert_eq!(pairs(&b).lines().count(), pairs(&a).lines().count());
    train_guide(
        &b,
        spec(400, 5),
        std::slice::from_ref(&cat),
        true,
        "test",
        &quiet,
    )
    .unwrap();
    // An edited journal is refused, not silently used.
    let text = std::fs::read_to_string(&chunks).unwrap();
    let first = text.lines().nth(1).unwrap().to_string();
    std::fs::write(&chunks, format!("{text}{first}\n")).unwrap();
    let e = train_guide(
        &b,
        spec(400, 5),
        std::slice::from_ref(&cat),
        true,
        "test",
        &quiet,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("twice"), "{e}");
    // Fewer epochs than the run has done: refused, naming both.
    let e = train_guide(
        &a,
        spec(400, 2),
        std::slice::from_ref(&cat),
        true,
        "test",
        &quiet,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("4 epochs") && e.contains("the 2"), "{e}");
    // Journals without their run.json are never picked up by a new run.
    std::fs::remove_file(a.join("run.json")).unwrap();
    let e = train_guide(
        &a,
        spec(400, 4),
        std::slice::from_ref(&cat),
        false,
        "test",
        &quiet,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("no run.json"), "{e}");
}

#[test]
fn bad_training_settings_are_refused_before_any_work() {
    let cat = catalog();
    let tmp = tempfile::tempdir().unwrap();
    let quiet = |_| {};
    for (bad, word) in [
        (
            GuideSpec {
                pairs: 0,
                ..spec(80, 1)
            },
            "pairs",
        ),
        (
            GuideSpec {
                epochs: 0,
                ..spec(80, 1)
            },
            "epochs",
        ),
        (
            GuideSpec {
                batch_size: 0,
                ..spec(80, 1)
            },
            "batch",
        ),
        (
            GuideSpec {
                learning_rate: f64::NAN,
                ..spec(80, 1)
            },
            "learning rate",
        ),
        (
            GuideSpec {
                horizon_s: -1.0,
                ..spec(80, 1)
            },
            "horizon",
        ),
        (
            GuideSpec {
                hidden: vec![],
                ..spec(80, 1)
            },
            "hidden",
        ),
        (
            GuideSpec {
                parking_fraction: 2.0,
                ..spec(80, 1)
            },
            "parking",
        ),
        (
            GuideSpec {
                validation_fraction: 1.0,
                ..spec(80, 1)
            },
            "validation",
        ),
        // One scenario: nothing to hold out but the training scenario itself.
        (
            GuideSpec {
                pairs: 40,
                ..spec(80, 1)
            },
            "at least 2 scenarios",
        ),
        (
            GuideSpec {
                split: "trian".into(),
                ..spec(80, 1)
            },
            "split",
        ),
    ] {
        let dir = tmp.path().join(word.replace(' ', "-"));
        let e = train_guide(&dir, bad, std::slice::from_ref(&cat), false, "t", &quiet)
            .unwrap_err()
            .to_string();
        assert!(e.contains(word), "{word}: {e}");
        assert!(!dir.exists(), "{word}: wrote {}", dir.display());
    }
}

fn cosmos_scenarios(count: usize, size: usize) -> Vec<Scenario> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/data/cosmos-2251-debris-2021-10-02.tle");
    let cat = Catalog::load(&p, LoadOptions::default()).unwrap();
    let pool = split_objects(&cat, 2024).eval;
    sample_scenarios(&cat, &pool, count, size, &ModelSpec::default(), 1).unwrap()
}

#[test]
fn the_guided_search_keeps_greedy_as_its_incumbent_at_any_size() {
    let reg = registry(None);
    let mut sets: Vec<(&str, Vec<Scenario>)> = vec![
        ("iridium 5", eval_scenarios(4, 5, &ModelSpec::default())),
        ("iridium 20", eval_scenarios(2, 20, &ModelSpec::default())),
        ("iridium 50", eval_scenarios(1, 50, &ModelSpec::default())),
    ];
    // Another breakup's fragments, never seen in training.
    sets.push(("cosmos 10", cosmos_scenarios(4, 10)));
    for (name, scenarios) in sets {
        for (k, s) in scenarios.iter().enumerate() {
            let greedy = plan_with(&reg, "greedy", s);
            for spec in [
                "ppo-search",
                "ppo-search[width=2;expand=2]",
                "ppo[incumbent=true;expand=1;width=1]",
            ] {
                let plan = plan_with(&reg, spec, s);
                assert_eq!(plan.order.len(), s.objects().len(), "{name} {k} {spec}");
                assert!(
                    plan.ttr_s() <= greedy.ttr_s(),
                    "{name} {k} {spec}: {} s against greedy's {} s",
                    plan.ttr_s(),
                    greedy.ttr_s()
                );
            }
        }
    }
}

#[test]
fn guided_plans_are_deterministic_and_do_not_depend_on_object_order() {
    let reg = registry(None);
    for (k, s) in eval_scenarios(3, 10, &ModelSpec::default())
        .into_iter()
        .enumerate()
    {
        let objects = s.objects().to_vec();
        let perm: Vec<usize> = (0..objects.len())
            .map(|i| (i * 7 + 3 + k) % objects.len())
            .collect();
        let shuffled = Scenario::new(
            s.t0(),
            Some(s.parking()),
            *s.model(),
            perm.iter().map(|&i| objects[i].clone()).collect(),
        )
        .unwrap();
        for spec in ["ppo", "ppo-search"] {
            let planner = reg.build(spec, Objective::MinTime).unwrap();
            let a = planner.plan(&s.problem().unwrap(), 0).unwrap();
            let b = planner.plan(&shuffled.problem().unwrap(), 0).unwrap();
            assert_eq!(a.norad, b.norad, "scenario {k}, {spec}");
            assert_eq!(a.ttr_s(), b.ttr_s());
            // One thread or many: the same plan.
            let one = rayon::ThreadPoolBuilder::new()
                .num_threads(1)
                .build()
                .unwrap()
                .install(|| planner.plan(&s.problem().unwrap(), 0).unwrap());
            assert_eq!(one.order, a.order, "scenario {k}, {spec}");
            assert_eq!(one.ttr_s(), a.ttr_s());
        }
    }
}

#[test]
fn seed_mlp_still_plans_by_its_own_greedy_decoding() {
    let reg = registry(None);
    let file = kessler_learn::shipped_seed_policy().unwrap();
    let mut own = kessler_learn::PpoPlanner::new(&file).unwrap();
    own.decode = kessler_learn::Decode::Greedy;
    for s in eval_scenarios(3, 10, &ModelSpec::default()) {
        let via_registry = plan_with(&reg, "ppo[policy=seed-mlp]", &s);
        let direct = own.plan(&s.problem().unwrap(), 0).unwrap();
        assert_eq!(via_registry.order, direct.order);
        assert_eq!(via_registry.ttr_s(), direct.ttr_s());
    }
}
