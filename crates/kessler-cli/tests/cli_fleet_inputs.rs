//! The fleet commands never write over, replace or remove one of their inputs, even with
//! `--force` (issue 36, items 1–4): an input inside the folder a command writes is refused
//! before anything is written, and the input is left as it was.

use std::path::Path;
use std::process::{Command, Output};

fn kessler(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_kessler"))
        .args(args)
        .output()
        .unwrap()
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn repo(rel: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

/// `args` fails, says why (naming `flag`), and leaves `input` as it was.
fn refused_and_intact(args: &[&str], input: &Path, flag: &str) {
    let before = std::fs::read(input).unwrap();
    let o = kessler(args);
    assert!(!o.status.success(), "{args:?} succeeded: {}", text(&o));
    assert!(text(&o).contains(flag), "{}", text(&o));
    assert_eq!(
        std::fs::read(input).unwrap(),
        before,
        "{args:?} changed its input"
    );
}

#[test]
fn solve_refuses_a_problem_file_inside_its_output_folder() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fleet");
    std::fs::create_dir_all(&out).unwrap();
    let out_s = out.to_str().unwrap();
    let debris = std::fs::read(repo("testdata/gtoc9/debris_data.txt")).unwrap();
    // Each a name solve writes or removes there: the report, the checker's verdict, a
    // mission file (removed by --force).
    for name in ["report.md", "check.txt", "mission-03.txt"] {
        let input = out.join(name);
        std::fs::write(&input, &debris).unwrap();
        let p = input.to_str().unwrap();
        for force in [false, true] {
            let mut args = vec!["fleet", "solve", "--problem", p, "--out", out_s, "--quick"];
            args.extend(["--debris", "81,62"]);
            if force {
                args.push("--force");
            }
            refused_and_intact(&args, &input, "--problem");
        }
        std::fs::remove_file(&input).unwrap();
    }
}

#[test]
fn refly_refuses_its_published_file_inside_its_output_folder() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r741");
    std::fs::create_dir_all(&out).unwrap();
    let input = out.join("mission-05.txt");
    std::fs::copy(repo("testdata/gtoc9/mtsdp-result741-final.txt"), &input).unwrap();
    let args = [
        "fleet",
        "refly",
        "--mtsdp",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--force",
    ];
    refused_and_intact(&args, &input, "--mtsdp");
}

#[test]
fn check_report_never_writes_over_its_problem_file() {
    let dir = tempfile::tempdir().unwrap();
    let best = repo("docs/gtoc9/best");
    std::fs::copy(
        best.join("mission-01.txt"),
        dir.path().join("mission-01.txt"),
    )
    .unwrap();
    let input = dir.path().join("report.md");
    std::fs::copy(repo("testdata/gtoc9/debris_data.txt"), &input).unwrap();
    let args = [
        "fleet",
        "check",
        dir.path().to_str().unwrap(),
        "--problem",
        input.to_str().unwrap(),
        "--report",
        "--force",
        "--partial",
    ];
    refused_and_intact(&args, &input, "input");
}

#[test]
fn a_catalogue_edited_in_place_is_another_problem_and_a_folder_is_checked_from_anywhere() {
    let dir = tempfile::tempdir().unwrap();
    let cat = dir.path().join("cat.tle");
    std::fs::copy(
        repo("testdata/data/cosmos-2251-debris-2021-10-02.tle"),
        &cat,
    )
    .unwrap();
    // Run where the catalogue is, with a relative path (problem.json records it as given).
    let solve = |extra: &[&str]| {
        let mut args = vec!["fleet", "solve", "--problem", "cat.tle", "--first", "3"];
        args.extend(["--window-days", "200", "--out", "fleet", "--quick"]);
        args.extend(extra);
        Command::new(env!("CARGO_BIN_EXE_kessler"))
            .args(&args)
            .current_dir(dir.path())
            .output()
            .unwrap()
    };
    let o = solve(&[]);
    assert!(o.status.success(), "{}", text(&o));
    // From another directory: the recorded relative path is found beside the folder.
    let fleet = dir.path().join("fleet");
    let o = Command::new(env!("CARGO_BIN_EXE_kessler"))
        .args(["fleet", "check", fleet.to_str().unwrap()])
        .current_dir("/")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("J = "), "{}", text(&o));
    // The same path, other content: a resume is refused, naming it.
    let mut bytes = std::fs::read(&cat).unwrap();
    bytes.extend_from_slice(b"\n");
    std::fs::write(&cat, &bytes).unwrap();
    let o = solve(&[]);
    assert!(!o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("problem_sha256"), "{}", text(&o));
    assert!(
        text(&o).contains("--force") && !text(&o).contains("--restart"),
        "{}",
        text(&o)
    );
}

#[test]
fn a_stray_mission_file_and_a_window_for_gtoc9_are_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fleet");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::copy(
        repo("docs/gtoc9/best/mission-01.txt"),
        out.join("mission-07.txt"),
    )
    .unwrap();
    let o = kessler(&[
        "fleet",
        "solve",
        "--debris",
        "81,62",
        "--out",
        out.to_str().unwrap(),
        "--quick",
    ]);
    assert!(!o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("mission-07.txt"), "{}", text(&o));
    assert!(!out.join(".fleet").join("fingerprint.json").exists());
    let o = kessler(&[
        "fleet",
        "solve",
        "--window-days",
        "100",
        "--out",
        dir.path().join("g").to_str().unwrap(),
        "--quick",
    ]);
    assert!(!o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("--window-days"), "{}", text(&o));
    assert!(!dir.path().join("g").exists());
}
