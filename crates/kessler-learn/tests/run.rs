//! A training run in a directory ([`TrainRun`]): its files, resume, and what it refuses.

use std::path::{Path, PathBuf};

use kessler_learn::run::{CHECKPOINT, EPISODES, POLICY, RUN, TRAIN_LOG, read_train_log};
use kessler_learn::{Opened, PolicyFile, TrainError, TrainRun, TrainSpec, UpdateRow};
use kessler_orbits::{Catalog, LoadOptions};

fn catalog() -> Catalog {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/data/iridium-33-debris-2021-10-02.tle");
    Catalog::load(&p, LoadOptions::default()).unwrap()
}

/// A tiny run: 2 environments of 9 steps per rollout over 4-object scenarios (18 steps an
/// update).
fn tiny_spec(total_steps: u64) -> TrainSpec {
    let mut spec = TrainSpec::new("iridium-33 test", 4);
    spec.config.n_envs = 2;
    spec.config.ppo.n_steps = 9;
    spec.config.ppo.batch_size = 16;
    spec.config.ppo.n_epochs = 2;
    spec.config.seed = 5;
    spec.config.policy.hidden = vec![16, 16];
    spec.config.total_steps = total_steps;
    spec
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|d| {
            d.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

fn without_timings(rows: Vec<UpdateRow>) -> Vec<UpdateRow> {
    rows.into_iter()
        .map(|r| UpdateRow {
            steps_per_s: 0.0,
            elapsed_s: 0.0,
            rollout_s: 0.0,
            optimise_s: 0.0,
            ..r
        })
        .collect()
}

#[test]
fn a_run_writes_its_files_reports_progress_and_resumes_with_more_steps() {
    let cat = catalog();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let mut run = TrainRun::open(&dir, tiny_spec(36), &cat, false).unwrap();
    assert_eq!(run.opened(), Opened::New);
    let mut seen = Vec::new();
    let outcome = run
        .train(&mut |p| seen.push((p.update.update, p.update.global_step, p.total_steps)))
        .unwrap();
    assert_eq!(seen, [(0, 18, 36), (1, 36, 36)]);
    assert_eq!((outcome.steps, outcome.updates), (36, 2));
    assert_eq!(outcome.policy, dir.join(POLICY));
    assert_eq!(
        files_in(&dir),
        [CHECKPOINT, EPISODES, POLICY, RUN, TRAIN_LOG]
    );
    let file = PolicyFile::load(&outcome.policy).unwrap();
    assert_eq!((file.arch.as_str(), file.training.steps), ("seed-mlp", 36));
    assert_eq!(file.training.episodes, outcome.episodes);
    assert!(outcome.episodes > 0);

    // The same directory again without resuming is refused.
    let err = TrainRun::open(&dir, tiny_spec(36), &cat, false)
        .err()
        .unwrap();
    assert!(matches!(err, TrainError::Exists { .. }), "{err}");

    // Resuming with a larger budget continues: the first two updates are kept as they were.
    let first = without_timings(read_train_log(&dir).unwrap());
    let mut run = TrainRun::open(&dir, tiny_spec(54), &cat, true).unwrap();
    assert_eq!(
        run.opened(),
        Opened::Resumed {
            updates: 2,
            steps: 36
        }
    );
    let outcome = run.train(&mut |_| {}).unwrap();
    assert_eq!(outcome.updates, 3);
    let log = without_timings(read_train_log(&dir).unwrap());
    assert_eq!(log.len(), 3);
    assert_eq!(log[..2], first[..]);

    // An uninterrupted 54-step run has the same log.
    let straight = tmp.path().join("straight");
    TrainRun::open(&straight, tiny_spec(54), &cat, false)
        .unwrap()
        .train(&mut |_| {})
        .unwrap();
    assert_eq!(without_timings(read_train_log(&straight).unwrap()), log);
}

#[test]
fn resuming_with_another_setting_is_refused_naming_it() {
    let cat = catalog();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    TrainRun::open(&dir, tiny_spec(18), &cat, false)
        .unwrap()
        .train(&mut |_| {})
        .unwrap();
    let before = std::fs::read(dir.join(RUN)).unwrap();

    let mut other = tiny_spec(36);
    other.config.ppo.gamma = 0.5;
    let err = TrainRun::open(&dir, other, &cat, true)
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("other settings") && err.contains("config.ppo.gamma") && err.contains("0.5"),
        "{err}"
    );
    assert!(!err.contains("total_steps"), "{err}");

    let mut other = tiny_spec(18);
    other.split = "test".into();
    other.config.policy.hidden = vec![16, 8];
    let err = TrainRun::open(&dir, other, &cat, true)
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("split") && err.contains("config.policy.hidden"),
        "{err}"
    );
    // The refused runs changed nothing.
    assert_eq!(std::fs::read(dir.join(RUN)).unwrap(), before);

    // Resuming where there is nothing to resume starts a new run.
    let fresh = tmp.path().join("fresh");
    let run = TrainRun::open(&fresh, tiny_spec(18), &cat, true).unwrap();
    assert_eq!(run.opened(), Opened::NothingToResume);
}

#[test]
fn a_run_that_fails_its_checks_leaves_no_file() {
    let cat = catalog();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("out");
    let refused = |spec: TrainSpec| -> String {
        let err = TrainRun::open(&dir, spec, &cat, false).err().unwrap();
        assert!(!dir.exists(), "{err}: {:?}", files_in(&dir));
        err.to_string()
    };
    let err = refused(tiny_spec(0));
    assert!(err.contains("total_steps"), "{err}");
    let mut s = tiny_spec(18);
    s.config.ppo.gamma = 1.5;
    assert!(refused(s).contains("gamma"));
    let mut s = tiny_spec(18);
    s.split = "validation".into();
    assert!(refused(s).contains("validation"));
    let mut s = tiny_spec(18);
    s.objects = 5;
    assert!(refused(s).contains("policy is for scenarios of 4 objects"));
    let mut s = tiny_spec(18);
    s.disturb_mean_s = -1.0;
    assert!(refused(s).contains("disturb"));
    let mut s = tiny_spec(18);
    s.config.n_envs = 0;
    assert!(refused(s).contains("n_envs"));
    let mut s = tiny_spec(18);
    s.config.policy.hidden = vec![0];
    assert!(refused(s).contains("hidden"));
    // Too few objects in the split (the eval split of a 3-object catalogue).
    let mut small = cat.clone();
    small.objects.truncate(3);
    let err = TrainRun::open(&dir, tiny_spec(18), &small, false)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("fewer than"), "{err}");
    assert!(!dir.exists());

    // An existing, empty directory stays empty.
    std::fs::create_dir_all(&dir).unwrap();
    let err = TrainRun::open(&dir, tiny_spec(0), &cat, true)
        .err()
        .unwrap();
    assert!(err.to_string().contains("total_steps"));
    assert!(files_in(&dir).is_empty());
}
