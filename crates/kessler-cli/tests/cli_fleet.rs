//! `kessler fleet solve` and `kessler fleet check` as a user runs them: a small GTOC9 instance
//! (10 debris) solved into mission files, checked (last line `J = … MEUR`, exit 0), resumed,
//! refused when its inputs change, and a broken file rejected with a non-zero exit.

use std::process::{Command, Output};

const IDS: &str = "81,62,57,95,103,45,11,82,71,115";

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

#[test]
fn solve_check_resume_and_refuse() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fleet");
    let out_s = out.to_str().unwrap();
    let o = kessler(&[
        "fleet",
        "solve",
        "--problem",
        "gtoc9",
        "--debris",
        IDS,
        "--out",
        out_s,
        "--quick",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let files: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("mission-") && n.ends_with(".txt"))
        .collect();
    assert!(!files.is_empty() && files.len() <= 3, "{files:?}");
    for f in [
        "report.md",
        "gantt.png",
        "raan.png",
        "check.txt",
        "problem.json",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let o = kessler(&["fleet", "check", out_s]);
    let t = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success(), "{}", text(&o));
    let last = t.trim_end().lines().last().unwrap();
    let j: f64 = last
        .strip_prefix("J = ")
        .and_then(|r| r.strip_suffix(" MEUR"))
        .unwrap()
        .parse()
        .unwrap();
    assert!(j > 55.0 && j < 55.0 * 3.0 + 60.0, "{last}");
    assert!(
        t.contains("10 of 10 targets removed, every rule kept"),
        "{t}"
    );

    // The same command again resumes: nothing is flown again, the same J comes out.
    let o = kessler(&[
        "fleet",
        "solve",
        "--problem",
        "gtoc9",
        "--debris",
        IDS,
        "--out",
        out_s,
        "--quick",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("resuming"), "{}", text(&o));
    assert!(text(&o).contains(last), "{}", text(&o));
    // Other inputs: refused, saying what changed.
    let o = kessler(&[
        "fleet", "solve", "--debris", IDS, "--out", out_s, "--quick", "--polish", "5",
    ]);
    assert!(!o.status.success());
    assert!(
        text(&o).contains("polish_evaluations") && text(&o).contains("--force"),
        "{}",
        text(&o)
    );

    // A broken file: the check fails and names the rule.
    let m1 = out.join("mission-01.txt");
    let body = std::fs::read_to_string(&m1).unwrap();
    let broken: Vec<String> = body
        .lines()
        .map(|l| {
            if l.starts_with('#') {
                return l.to_string();
            }
            let mut p: Vec<String> = l.split_whitespace().map(String::from).collect();
            // Every impulse 1 m/s larger in x.
            let dvx: f64 = p[7].parse().unwrap();
            p[7] = format!("{}", dvx + 1.0);
            p.join(" ")
        })
        .collect();
    std::fs::write(&m1, broken.join("\n")).unwrap();
    let o = kessler(&["fleet", "check", out_s]);
    assert!(!o.status.success());
    let t = text(&o);
    assert!(
        t.contains("BROKEN") && t.trim_end().lines().last().unwrap().starts_with("J = "),
        "{t}"
    );

    // Bad input: a clear error, no panic.
    let o = kessler(&["fleet", "solve", "--debris", "1,x", "--out", out_s]);
    assert!(
        !o.status.success() && text(&o).contains("`x` is not a debris id"),
        "{}",
        text(&o)
    );
    let o = kessler(&["fleet", "check", dir.path().to_str().unwrap()]);
    assert!(
        !o.status.success() && text(&o).contains("no mission-*.txt"),
        "{}",
        text(&o)
    );
}
