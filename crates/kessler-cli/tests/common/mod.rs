//! Helpers shared by the CLI tests: run the binary, find testdata/.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

pub fn kessler(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_kessler"))
        .args(args)
        .output()
        .expect("run kessler")
}

/// A path under testdata/ at the repository root.
pub fn testdata(rel: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata")
        .join(rel)
        .display()
        .to_string()
}
