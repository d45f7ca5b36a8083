//! Helpers shared by the CLI tests: run the binary, find testdata/.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn kessler(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_kessler"))
        .args(args)
        .output()
        .expect("run kessler")
}

/// The lines of a `results.csv` text without its wall times (`exec_s`, column 4, and
/// `oracle_s`, column 9, of the one results schema): what two runs of one evaluation share.
pub fn without_wall_times(results_csv: &str) -> Vec<String> {
    results_csv
        .lines()
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            [&f[..4], &f[5..9], &f[10..]].concat().join(",")
        })
        .collect()
}

/// A path under testdata/ at the repository root.
pub fn testdata(rel: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata")
        .join(rel)
        .display()
        .to_string()
}

pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Succeeds; returns stderr (the command's messages).
pub fn succeeds(out: &Output) -> String {
    assert!(out.status.success(), "{}", stderr(out));
    stderr(out)
}

/// Fails with exit code 1, no panic, and a message containing every one of `needles`.
pub fn fails_with(out: &Output, needles: &[&str]) {
    let e = stderr(out);
    assert_eq!(out.status.code(), Some(1), "exit code; stderr: {e}");
    assert!(!e.contains("panicked"), "a panic: {e}");
    for n in needles {
        assert!(e.contains(n), "expected {n:?} in: {e}");
    }
}

pub fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// The real Iridium 33 debris file of 2021-10-02 (under testdata/).
pub const IRIDIUM: &str = "data/iridium-33-debris-2021-10-02.tle";

/// `count` scenarios of `objects` objects from the Iridium 33 file's eval split into `dir`.
pub fn sample(dir: &Path, count: &str, objects: &str, seed: &str) {
    sample_with(
        dir,
        &["--count", count, "--objects", objects, "--seed", seed],
    );
}

/// `kessler scenario sample --catalog <the Iridium 33 file> ARGS --out dir`, which must succeed.
pub fn sample_with(dir: &Path, args: &[&str]) {
    let catalog = testdata(IRIDIUM);
    let mut all = vec!["scenario", "sample", "--catalog", &catalog];
    all.extend_from_slice(args);
    all.extend(["--out", p(dir)]);
    succeeds(&kessler(&all));
}
