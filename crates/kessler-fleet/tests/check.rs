//! A small GTOC9 instance (10 debris) solved, written in the submission format and checked;
//! then hand-made bad files, one per rule, each rejected with that rule.

use kessler_fleet::check::{CampaignReport, check_campaign, check_dir, report_text};
use kessler_fleet::files::{mission_text, parse_mission};
use kessler_orbits::gtoc9::builtin_debris;
use kessler_planners::fleet::FleetProblem;
use kessler_planners::fleet::planned::SearchOptions;
use kessler_planners::fleet::realize::fly_mission;
use kessler_planners::fleet::search::synthesize;
use kessler_transfers::drift_leg::DriftLegOptions;

const IDS: [u32; 10] = [81, 62, 57, 95, 103, 45, 11, 82, 71, 115];

fn problem() -> FleetProblem {
    let mut p = FleetProblem::gtoc9(&builtin_debris().unwrap());
    p.targets.retain(|t| IDS.contains(&t.id));
    p
}

/// The small instance solved as `fleet solve --quick` does: (file name, text) per mission.
fn solved(p: &FleetProblem) -> Vec<(String, String)> {
    let o = SearchOptions {
        beam_width: 24,
        pilot_candidates: 4,
        ..SearchOptions::default()
    };
    let plan = synthesize(p, &o, &Default::default(), &|_| {}).unwrap();
    let legs = DriftLegOptions {
        polish_evaluations: 20,
        ..DriftLegOptions::default()
    };
    plan.missions
        .iter()
        .enumerate()
        .map(|(k, m)| {
            let flown = fly_mission(p, m, &legs, &|| {}).unwrap();
            (
                format!("mission-{:02}.txt", k + 1),
                mission_text(p, &flown, "test"),
            )
        })
        .collect()
}

fn check(p: &FleetProblem, files: &[(String, String)]) -> CampaignReport {
    let parsed: Vec<_> = files
        .iter()
        .map(|(n, t)| (n.clone(), parse_mission(t, n).unwrap()))
        .collect();
    check_campaign(p, &parsed)
}

fn rules_broken(r: &CampaignReport) -> Vec<&'static str> {
    let mut v: Vec<&'static str> = r.violations.iter().map(|v| v.rule).collect();
    for m in &r.missions {
        v.extend(m.violations.iter().map(|v| v.rule));
    }
    v
}

/// Replaces field `field` (0-based) of the `k`-th event line (0-based) of `text`.
fn edit(text: &str, k: usize, field: usize, f: impl Fn(f64) -> f64) -> String {
    let mut n = 0;
    text.lines()
        .map(|l| {
            if l.starts_with('#') {
                return l.to_string();
            }
            let mut parts: Vec<String> = l.split_whitespace().map(String::from).collect();
            if n == k {
                let v: f64 = parts[field].parse().unwrap();
                parts[field] = if field == 10 {
                    format!("{}", f(v) as i64)
                } else {
                    format!("{:.12}", f(v))
                };
            }
            n += 1;
            parts.join(" ")
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn the_small_instance_is_solved_and_every_broken_rule_is_caught() {
    let p = problem();
    let files = solved(&p);
    assert!(files.len() <= 3, "{} missions for 10 debris", files.len());
    let good = check(&p, &files);
    assert!(good.is_valid(), "{}", report_text(&good));
    assert_eq!(good.removed, 10);
    // Every rendezvous is well inside the tolerances, and J adds up.
    for m in &good.missions {
        assert!(m.worst_miss_km < 0.01, "{} km", m.worst_miss_km);
        assert!(m.worst_dv_error_km_s < 1e-5);
    }
    let j: f64 = good.missions.iter().map(|m| m.cost_meur.unwrap()).sum();
    assert!((j - good.j_meur).abs() < 1e-9 && j > 55.0 * files.len() as f64);
    let text = report_text(&good);
    assert!(text.trim_end().lines().last().unwrap().starts_with("J = "));
    assert!(good.is_complete() && good.missing.is_empty());

    // A campaign with a mission file missing keeps every rule but is not a campaign of the
    // problem: it says which targets are left, and is not valid.
    let partial = check(&p, &files[1..]);
    assert!(partial.rules_kept() && !partial.is_complete() && !partial.is_valid());
    let left: Vec<u32> = good
        .missions
        .iter()
        .find(|m| m.file == files[0].0)
        .unwrap()
        .targets
        .clone();
    let mut missing = partial.missing.clone();
    missing.sort_unstable();
    let mut want = left;
    want.sort_unstable();
    assert_eq!(missing, want);
    let text = report_text(&partial);
    assert!(
        text.contains("INCOMPLETE") && text.contains("(incomplete)"),
        "{text}"
    );
    assert!(partial.j_meur < good.j_meur);

    // The longest mission is the one edited.
    let k = (0..files.len())
        .max_by_key(|&k| files[k].1.lines().count())
        .unwrap();
    let base = &files[k].1;
    assert!(base.lines().filter(|l| !l.starts_with('#')).count() >= 9);
    let with = |text: String| {
        let mut f = files.clone();
        f[k].1 = text;
        rules_broken(&check(&p, &f))
    };
    // Event lines: 0 arrival at the first debris, 1 its departure, 2 and 3 DSMs, 4 the next
    // arrival, 5 its departure, …
    let cases: Vec<(&str, String)> = vec![
        // The launch puts the spacecraft 1 km off the first debris.
        ("launch", edit(base, 0, 1, |x| x + 1000.0)),
        // A DSM 1 m/s off: the arrival misses by kilometres.
        ("rendezvous position", edit(base, 2, 7, |x| x + 1.0)),
        // The rendezvous impulse 2 m/s off.
        ("rendezvous velocity", edit(base, 4, 8, |x| x + 2.0)),
        // Leaving after four days.
        ("stay", edit(base, 1, 0, |t| t - 1.5)),
        // A state in the file that the flight does not reach.
        ("flown state", edit(base, 3, 2, |y| y + 500.0)),
        // The arrival at a debris the problem does not have.
        ("unknown debris", edit(base, 4, 10, |_| 999.0)),
        // The last arrival removed: the mission ends in flight.
        ("structure", {
            let mut lines: Vec<&str> = base.lines().collect();
            lines.pop();
            lines.join("\n")
        }),
        // Epochs out of order: the second DSM before the departure.
        ("epoch order", {
            let departure = parse_mission(base, "x").unwrap()[1].epoch_day;
            edit(base, 3, 0, |_| departure - 0.5)
        }),
    ];
    for (rule, text) in cases {
        let broken = with(text);
        assert!(broken.contains(&rule), "{rule}: got {broken:?}");
    }
    // A departure burn into an orbit with its perigee in the atmosphere: −1 km/s along the
    // velocity.
    {
        let events = parse_mission(base, "x").unwrap();
        let v = events[1].state.velocity_km_s.normalize() * -1000.0;
        let t = edit(base, 1, 7, |_| v.x);
        let t = edit(&t, 1, 8, |_| v.y);
        let t = edit(&t, 1, 9, |_| v.z);
        assert!(with(t).contains(&"perigee"));
    }
    // The gap from one rendezvous to the next: 30 days at most.
    {
        let mut q = p.clone();
        q.rules.max_rendezvous_gap_days = 3.0;
        assert!(rules_broken(&check(&q, &files)).contains(&"rendezvous gap"));
    }
    // Propellant: a spacecraft that carries 10 kg.
    {
        let mut q = p.clone();
        q.mass.max_propellant_kg = 10.0;
        assert!(rules_broken(&check(&q, &files)).contains(&"propellant"));
    }
    // The window, and the gap between missions.
    {
        let mut q = p.clone();
        q.rules.window_start_day += 1.0;
        assert!(rules_broken(&check(&q, &files)).contains(&"window"));
        let mut q = p.clone();
        q.rules.mission_gap_days = 10_000.0;
        if files.len() > 1 {
            assert!(rules_broken(&check(&q, &files)).contains(&"mission gap"));
        }
    }
    // A mission flown twice: the same debris twice, and overlapping missions.
    {
        let mut f = files.clone();
        f.push(("mission-99.txt".into(), base.clone()));
        let broken = rules_broken(&check(&p, &f));
        assert!(broken.contains(&"repeated debris") && broken.contains(&"mission gap"));
    }
    // The files on disk, through check_dir.
    let dir = tempfile::tempdir().unwrap();
    for (n, t) in &files {
        std::fs::write(dir.path().join(n), t).unwrap();
    }
    assert!(check_dir(&p, dir.path()).unwrap().is_valid());
}

#[test]
fn a_bad_line_is_named_with_its_field() {
    let e = parse_mission("# c\n23467 1 2 3 4 5 6 7 8 nine 10\n", "m.txt")
        .unwrap_err()
        .to_string();
    assert!(e.contains("m.txt, line 2") && e.contains("dvz"), "{e}");
    let e = parse_mission("23467 1 2 3\n", "m.txt")
        .unwrap_err()
        .to_string();
    assert!(e.contains("4 fields, expected 11"), "{e}");
    let e = parse_mission("23467 1 2 3 4 5 6 7 8 9 -2\n", "m.txt")
        .unwrap_err()
        .to_string();
    assert!(e.contains("field id"), "{e}");
    assert!(parse_mission("# only comments\n", "m.txt").is_err());
    // Numbers no mission has: named at their line, not printed with 300 digits.
    for (line, says) in [
        ("1e300 7e6 0 0 0 7500 0 0 0 0 5\n", "field epoch"),
        ("23467 1e300 0 0 0 7500 0 0 0 0 5\n", "the position"),
        ("23467 7e6 0 0 0 1e12 0 0 0 0 5\n", "the velocity"),
        ("23467 7e6 0 0 0 7500 0 1e12 0 0 5\n", "the impulse"),
    ] {
        let e = parse_mission(line, "m.txt").unwrap_err().to_string();
        assert!(e.contains("m.txt, line 1") && e.contains(says), "{e}");
    }
    // A mission without events, given to the library directly: a broken rule, not a panic.
    let r = check_campaign(&problem(), &[("empty.txt".into(), vec![])]);
    assert!(!r.is_valid() && rules_broken(&r) == ["structure"]);
}
