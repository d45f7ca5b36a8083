//! `kessler leg` and `kessler porkchop` end to end against the pykep reference legs.

mod common;
use common::{kessler, testdata};

#[test]
fn leg_json_reproduces_reference_legs() {
    let cat = testdata("data/iridium-33-debris-2021-10-02.tle");
    let mut reader = csv::Reader::from_path(testdata("reference/legs-paper-model.csv")).unwrap();
    for row in reader.records().take(8) {
        let row = row.unwrap();
        let out = kessler(&[
            "leg",
            "--catalog",
            &cat,
            "--t0",
            &row[0],
            "--from",
            &row[1],
            "--ready",
            &row[2],
            "--to",
            &row[3],
            "--json",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let tau_ref: f64 = row[4].parse().unwrap();
        let dv_ref: f64 = row[5].parse().unwrap();
        assert!((v["tof_s"].as_f64().unwrap() - tau_ref).abs() < 1.0);
        assert!((v["dv_km_s"].as_f64().unwrap() - dv_ref).abs() < 1e-3);
        assert_eq!(v["wait_s"], 0.0);
        assert_eq!(v["revs"], 0);
        let ready: f64 = row[2].parse().unwrap();
        assert!((v["depart_s"].as_f64().unwrap() - ready).abs() < 1e-9);
        assert!((v["arrive_s"].as_f64().unwrap() - ready - tau_ref).abs() < 1.0);
    }
}

#[test]
fn min_time_leg_respects_cap_or_says_infeasible() {
    let cat = testdata("data/iridium-33-debris-2021-10-02.tle");
    let base = [
        "leg",
        "--catalog",
        &cat,
        "--t0",
        "2021-10-02T00:00:00Z",
        "--from",
        "33878",
        "--ready",
        "2941.944",
        "--to",
        "33867",
        "--model",
        "min-time",
    ];
    let mut ok = base.to_vec();
    ok.extend(["--dv-cap-km-s", "6", "--json"]);
    let out = kessler(&ok);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["dv_km_s"].as_f64().unwrap() <= 6.0);
    assert!(v["wait_s"].as_f64().unwrap() >= 0.0);
    let mut tiny = base.to_vec();
    tiny.extend(["--dv-cap-km-s", "0.001"]);
    let out = kessler(&tiny);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("Δv cap"));
}

#[test]
fn leg_rejects_bad_input_cleanly() {
    let cat = testdata("data/iridium-33-debris-2021-10-02.tle");
    let cases: [(&[&str], &str); 5] = [
        (
            &["--from", "parking:700:86.4:0", "--to", "33867"],
            "parking",
        ),
        (&["--from", "99999999", "--to", "33867"], "not in"),
        (
            &["--from", "33878", "--to", "33867", "--ready", "NaN"],
            "--ready",
        ),
        (
            &["--from", "33878", "--to", "33867", "--dv-cap-km-s", "3"],
            "min-time only",
        ),
        (
            &[
                "--from",
                "33878",
                "--to",
                "33867",
                "--model",
                "min-time",
                "--dv-cap-km-s=-1",
            ],
            "positive",
        ),
    ];
    for (extra, text) in cases {
        let mut args = vec![
            "leg",
            "--catalog",
            cat.as_str(),
            "--t0",
            "2021-10-02T00:00:00Z",
        ];
        args.extend_from_slice(extra);
        let out = kessler(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{extra:?}: {stderr}");
        assert!(stderr.contains(text), "{extra:?}: {stderr}");
        assert!(!stderr.contains("panicked"));
    }
}

#[test]
fn porkchop_writes_png_and_svg() {
    let cat = testdata("data/iridium-33-debris-2021-10-02.tle");
    let dir = tempfile::tempdir().unwrap();
    for ext in ["png", "svg"] {
        let out_path = dir.path().join(format!("p.{ext}"));
        let out = kessler(&[
            "porkchop",
            "--catalog",
            &cat,
            "--t0",
            "2021-10-02T00:00:00Z",
            "--from",
            "35616",
            "--to",
            "38227",
            "--depart-span-s",
            "3000",
            "--depart-step-s",
            "300",
            "--tof-step-s",
            "300",
            "--out",
            out_path.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let bytes = std::fs::read(&out_path).unwrap();
        if ext == "png" {
            assert_eq!(&bytes[1..4], b"PNG");
        } else {
            assert!(String::from_utf8_lossy(&bytes).contains("<svg"));
        }
        assert!(String::from_utf8_lossy(&out.stderr).contains("minimum Δv"));
    }
    // Only the two images: no temporary files left behind.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
    let bad = kessler(&[
        "porkchop",
        "--catalog",
        &cat,
        "--t0",
        "2021-10-02T00:00:00Z",
        "--from",
        "35616",
        "--to",
        "38227",
        "--out",
        "x.gif",
    ]);
    assert_eq!(bad.status.code(), Some(1));
}
