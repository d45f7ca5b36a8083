//! Every example command of README.md runs, in order, as written, against the built binary
//! (issue 36): the lines of its `sh` blocks, from a folder that holds the repository's
//! `testdata/` (as the root does), so that each example finds what the ones before it wrote.
//! `cargo run --release --` stands for `kessler`, as the README says; the build and test
//! commands themselves (`cargo install`, `cargo test`) and `pip install` are not run here (the
//! Python snippets are python/tests/test_readme.py's). An example that takes minutes carries a
//! `# test: --flag value …` comment: those flags replace the example's own (or are added).

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `line` without its comment: the text before the first `#` outside quotes that starts a
/// word, and that comment.
fn split_comment(line: &str) -> (&str, &str) {
    let mut quote = None;
    let mut prev = ' ';
    for (i, c) in line.char_indices() {
        match (quote, c) {
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), c) if c == q => quote = None,
            (None, '#') if prev.is_whitespace() => return (line[..i].trim_end(), &line[i..]),
            _ => {}
        }
        prev = c;
    }
    (line.trim_end(), "")
}

/// `command` with the flags of `small` (`--flag value` or `--flag`) in place of its own.
fn with_small(command: &str, small: &str) -> String {
    let words: Vec<&str> = small.split_whitespace().collect();
    let mut out = command.to_string();
    let mut i = 0;
    while i < words.len() {
        let flag = words[i];
        let value = words.get(i + 1).filter(|w| !w.starts_with("--")).copied();
        i += if value.is_some() { 2 } else { 1 };
        let key = format!(" {flag} ");
        match (out.find(&key), value) {
            (Some(at), Some(v)) => {
                let start = at + key.len();
                let end = out[start..].find(' ').map_or(out.len(), |e| start + e);
                out.replace_range(start..end, v);
            }
            (Some(_), None) => {}
            (None, Some(v)) => out = format!("{out} {flag} {v}"),
            (None, None) => out = format!("{out} {flag}"),
        }
    }
    out
}

/// The README's example commands, in order: (as written, as run).
fn examples(readme: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut in_sh = false;
    let mut pending = String::new();
    let mut small = String::new();
    for line in readme.lines() {
        if line.starts_with("```") {
            in_sh = line.trim() == "```sh";
            continue;
        }
        if !in_sh {
            continue;
        }
        let (code, comment) = split_comment(line);
        if let Some(s) = comment.split("# test:").nth(1) {
            small = s.split(" #").next().unwrap_or("").trim().to_string();
        }
        if code.trim().is_empty() {
            continue;
        }
        let continued = code.ends_with('\\');
        pending.push_str(code.trim_end_matches('\\').trim());
        pending.push(' ');
        if continued {
            continue;
        }
        let written = std::mem::take(&mut pending).trim().to_string();
        let small_now = std::mem::take(&mut small);
        let skipped = ["cargo test", "cargo install", "pip install"];
        if skipped.iter().any(|s| written.starts_with(s)) {
            continue;
        }
        let run = written.replace("cargo run --release --", "kessler");
        out.push((written, with_small(&run, &small_now)));
    }
    out
}

#[test]
fn the_readme_parser_reads_continuations_comments_and_small_settings() {
    let text = "x\n```sh\n# a comment\nkessler a --n 5 \\\n    --out d/   # why  # test: --n 1 --quick\nkessler b \"x # y\"   # z\n```\n```python\nkessler c\n```\n";
    let found = examples(text);
    assert_eq!(
        found,
        vec![
            (
                "kessler a --n 5 --out d/".to_string(),
                "kessler a --n 1 --out d/ --quick".to_string()
            ),
            (
                "kessler b \"x # y\"".to_string(),
                "kessler b \"x # y\"".to_string()
            ),
        ]
    );
}

#[test]
fn every_readme_example_runs_in_order() {
    let root = repo_root();
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let examples = examples(&readme);
    assert!(examples.len() >= 40, "{} examples found", examples.len());
    let work = tempfile::tempdir().unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink(
        root.join("testdata").canonicalize().unwrap(),
        work.path().join("testdata"),
    )
    .unwrap();
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_kessler"));
    let path = format!(
        "{}:{}",
        bin.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    for (written, run) in &examples {
        let started = std::time::Instant::now();
        let out = Command::new("sh")
            .arg("-c")
            .arg(run)
            .current_dir(work.path())
            .env("PATH", &path)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "README example failed ({}):\n  {written}\nrun as\n  {run}\nstdout: {}\nstderr: {}",
            out.status,
            tail(&out.stdout),
            tail(&out.stderr)
        );
        eprintln!("{:6.1} s  {run}", started.elapsed().as_secs_f64());
    }
}

fn tail(bytes: &[u8]) -> String {
    let s = String::from_utf8_lossy(bytes);
    let lines: Vec<&str> = s.lines().collect();
    lines[lines.len().saturating_sub(15)..].join("\n")
}
