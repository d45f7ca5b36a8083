//! `kessler catalog …` end to end: real files load, corrupted files give a clear error with the
//! line number and a non-zero exit, never a panic.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn kessler(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_kessler"))
        .args(args)
        .output()
        .expect("run kessler")
}

fn testdata(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/data")
        .join(name)
}

const ISS: [&str; 3] = [
    "ISS (ZARYA)",
    "1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927",
    "2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537",
];

fn write(dir: &Path, name: &str, bytes: &[u8]) -> String {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p.display().to_string()
}

/// Runs `catalog info` on a bad file: must fail cleanly and mention `file:line`.
fn assert_clean_failure(path: &str, expect_line: Option<usize>, expect_text: &str) {
    let out = kessler(&["catalog", "info", path]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{path}: should fail");
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.contains(expect_text), "{path}: {stderr}");
    if let Some(line) = expect_line {
        assert!(
            stderr.contains(&format!("{path}:{line}:")),
            "{path}: {stderr}"
        );
    }
}

#[test]
fn corrupted_inputs_fail_cleanly_with_line_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let flipped = ISS[2].replacen("51.6416", "51.6417", 1);
    let p = write(
        d,
        "flipped.tle",
        format!("{}\n{}\n{}\n", ISS[0], ISS[1], flipped).as_bytes(),
    );
    assert_clean_failure(&p, Some(3), "checksum");

    let p = write(
        d,
        "truncated.tle",
        format!("{}\n{}\n{}\n", ISS[0], ISS[1], &ISS[2][..50]).as_bytes(),
    );
    assert_clean_failure(&p, Some(3), "50 characters");

    // Catalog number changed on line 2 with its checksum fixed: a mismatch, not a checksum error.
    let mismatch = "2 25545  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563538";
    let p = write(
        d,
        "mismatch.tle",
        format!("{}\n{}\n{}\n", ISS[0], ISS[1], mismatch).as_bytes(),
    );
    assert_clean_failure(&p, Some(3), "differ");

    let p = write(d, "empty.tle", b"");
    assert_clean_failure(&p, None, "empty");

    let p = write(
        d,
        "binary.tle",
        &[0x7f, b'E', b'L', b'F', 2, 1, 1, 0, 0, 0, 0xff, 0xfe],
    );
    assert_clean_failure(&p, None, "not a text catalog");

    let p = write(
        d,
        "missing-last.tle",
        format!("{}\n{}\n{}\nSECOND\n{}\n", ISS[0], ISS[1], ISS[2], ISS[1]).as_bytes(),
    );
    assert_clean_failure(&p, Some(5), "not followed by its line 2");

    assert_clean_failure(
        &d.join("nope.tle").display().to_string(),
        None,
        "cannot read",
    );
}

#[test]
fn skip_bad_reports_what_was_skipped() {
    let dir = tempfile::tempdir().unwrap();
    let flipped = ISS[2].replacen("51.6416", "51.6417", 1);
    let text = format!(
        "{}\n{}\n{}\nBAD\n{}\n{}\n",
        ISS[0], ISS[1], ISS[2], ISS[1], flipped
    );
    let p = write(dir.path(), "mixed.tle", text.as_bytes());
    let out = kessler(&["catalog", "info", &p, "--skip-bad", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["objects"], 1);
    assert_eq!(v["skipped"], 1);
    assert_eq!(v["skipped_records"][0]["line"], 6);
    assert!(String::from_utf8_lossy(&out.stderr).contains(":6: BAD:"));
}

#[test]
fn info_json_on_a_real_file() {
    let f = testdata("iridium-33-debris-2021-10-02.tle");
    let out = kessler(&["catalog", "info", f.to_str().unwrap(), "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["objects"], 332);
    assert_eq!(v["skipped"], 0);
    for key in ["epoch_min", "epoch_median", "epoch_max"] {
        assert!(v[key].as_str().unwrap().starts_with("2021-"), "{key}");
    }
    assert!(
        v["epoch_median"]
            .as_str()
            .unwrap()
            .starts_with("2021-10-02")
    );
    let inc = v["inclination_deg"]["median"].as_f64().unwrap();
    assert!((85.9..86.6).contains(&inc), "{inc}");
}

#[test]
fn states_json_matches_the_library() {
    let f = testdata("iridium-33-debris-2025-02-15.tle");
    let out = kessler(&[
        "catalog",
        "states",
        f.to_str().unwrap(),
        "--at",
        "2025-02-16T00:00:00Z",
        "--json",
    ]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let objects = v["objects"].as_array().unwrap();
    assert_eq!(objects.len(), 119);
    assert_eq!(v["frame"], "TEME");
    for o in objects {
        let r: Vec<f64> = o["position_km"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let radius = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
        let a = o["elements"]["semi_major_axis_km"].as_f64().unwrap();
        assert!((6600.0..7600.0).contains(&radius));
        assert!((a - radius).abs() < 400.0);
    }
    let bad = kessler(&[
        "catalog",
        "states",
        f.to_str().unwrap(),
        "--at",
        "not-a-time",
    ]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("invalid UTC instant"));
}
