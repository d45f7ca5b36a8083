"""Scenarios, plans, scores and evaluations: the same results as the CLI and the references."""

from __future__ import annotations

import csv
import json
import pickle
import threading
import time

import numpy as np
import pytest

import kessler_adr as k

from conftest import IRIDIUM_2021, REFERENCE


def test_sample_is_the_cli_sample(iridium, scenarios, cli, tmp_path):
    cli(
        "scenario", "sample", "--catalog", str(IRIDIUM_2021), "--split", "eval", "--count", "3",
        "--objects", "8", "--seed", "1", "--out", str(tmp_path), json_out=False,
    )
    for i, s in enumerate(scenarios):
        from_file = k.Scenario.load(tmp_path / f"scenario-{i:03}.json")
        assert from_file.to_json() == s.to_json()
    assert len(scenarios[0]) == 8 and scenarios[0].norad.shape == (8,)
    # Seeded: the same draw again, another seed another draw.
    again = k.Scenario.sample(iridium, split="eval", count=3, objects=8, seed=1)
    assert [s.to_json() for s in again] == [s.to_json() for s in scenarios]
    other = k.Scenario.sample(iridium, split="eval", count=1, objects=8, seed=2)
    assert other[0].to_json() != scenarios[0].to_json()


@pytest.mark.parametrize("planner", ["greedy", "beam[width=4]", "ga[population=16;generations=10]"])
def test_plan_agrees_with_the_cli(scenarios, cli, tmp_path, planner):
    path = tmp_path / "s.json"
    scenarios[0].save(path)
    ours = k.plan(scenarios[0], planner, seed=3)
    theirs = cli("plan", "--scenario", str(path), "--planner", planner, "--seed", "3", "--json")["plans"][0]
    assert ours.planner == theirs["planner"] == planner
    assert ours.sequence == theirs["sequence"]
    assert ours.ttr_s == theirs["ttr_s"]
    assert ours.total_dv_km_s == theirs["total_dv_km_s"]
    assert len(ours.legs) == len(theirs["legs"]) == len(scenarios[0])
    for a, b in zip(ours.legs, theirs["legs"]):
        assert a == b
    assert sorted(ours.sequence) == sorted(scenarios[0].norad.tolist())
    assert ours.exec_s >= ours.oracle_s >= 0


def test_reference_tours_score_to_their_ttr(iridium):
    """The five python-sgp4 + pykep reference tours, flown from their parking orbits: TTR
    within 0.1 % (SPEC §9)."""
    with open(REFERENCE / "sequences-paper-model.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 5
    for r in rows:
        ids = [int(x) for x in r["sequence_norad"].split()]
        parking = tuple(float(r[c]) for c in ("parking_alt_km", "parking_inc_deg", "parking_raan_deg", "parking_u_deg"))
        s = k.Scenario.from_catalog(iridium, ids, r["t0_utc"], parking=parking)
        got = k.score(s, ids)
        assert abs(got.ttr_s - float(r["ttr_s"])) / float(r["ttr_s"]) < 1e-3
        assert got.complete and got.visited == got.objects == 10
        taus = [float(x) for x in r["leg_taus_s"].split()]
        np.testing.assert_allclose([leg["tof_s"] for leg in got.legs], taus, rtol=1e-3)


def test_score_agrees_with_the_cli_and_plan(scenarios, cli, tmp_path):
    path = tmp_path / "s.json"
    scenarios[1].save(path)
    p = k.plan(scenarios[1], "greedy")
    ours = k.score(scenarios[1], p.sequence)
    theirs = cli("score", "--scenario", str(path), "--sequence", ",".join(map(str, p.sequence)), "--json")
    assert ours.ttr_s == theirs["ttr_s"] == p.ttr_s
    assert ours.legs == theirs["legs"] == p.legs
    part = k.score(scenarios[1], np.asarray(p.sequence[:3]), partial=True)
    assert not part.complete and part.visited == 3 and part.legs == p.legs[:3]


def test_evaluate_agrees_with_the_cli(scenarios, cli, tmp_path):
    folder = tmp_path / "scenarios"
    folder.mkdir()
    for i, s in enumerate(scenarios[:2]):
        s.save(folder / f"scenario-{i:03}.json")
    seen = []
    rows = k.evaluate(folder, "greedy,beam[width=4]", out=tmp_path / "py", progress=lambda d, n: seen.append((d, n)))
    cli("evaluate", "--scenarios", str(folder), "--planners", "greedy,beam[width=4]", "--out", str(tmp_path / "cli"), json_out=False)
    with open(tmp_path / "cli" / "results.csv", newline="") as f:
        theirs = list(csv.DictReader(f))
    assert len(rows) == len(theirs) == 4
    for a, b in zip(rows, theirs):
        assert (a["scenario"], a["planner"]) == (b["scenario"], b["planner"])
        assert a["ttr_s"] == pytest.approx(float(b["ttr_s"]), rel=1e-12)
        assert a["sequence"] == b["sequence"]
    assert (tmp_path / "py" / "summary.md").is_file()
    assert seen[-1] == (4, 4)
    # A second call resumes: nothing to run, the same rows.
    again = k.evaluate(folder, "greedy,beam[width=4]", out=tmp_path / "py")
    assert [r["ttr_s"] for r in again] == [r["ttr_s"] for r in rows]
    # Scenario objects and a temporary folder.
    tmp_rows = k.evaluate(scenarios[:1], ["greedy"])
    assert tmp_rows[0]["scenario"] == "scenario-000" and tmp_rows.out is None
    assert tmp_rows[0]["ttr_s"] == pytest.approx(k.plan(scenarios[0]).ttr_s, rel=1e-12)


def test_rows_to_pandas(scenarios):
    pd = pytest.importorskip("pandas")
    df = k.evaluate(scenarios[:1], "greedy").to_pandas()
    assert isinstance(df, pd.DataFrame) and list(df["planner"]) == ["greedy"]


def test_planners_lists_the_registry(cli):
    ours = k.planners()
    assert ours == cli("planners", "--json")
    names = [p["name"] for p in ours]
    assert {"greedy", "ga", "beam", "exact", "local", "ppo"} <= set(names)


def test_same_seed_same_plan(scenarios):
    a = k.plan(scenarios[2], "ga[population=16;generations=8]", seed=5)
    b = k.plan(scenarios[2], "ga[population=16;generations=8]", seed=5)
    assert (a.sequence, a.ttr_s) == (b.sequence, b.ttr_s)
    r1 = k.plan(scenarios[2], "random", seed=1)
    r2 = k.plan(scenarios[2], "random", seed=2)
    assert r1.sequence != r2.sequence


def test_ppo_plans_with_the_shipped_policy(scenarios):
    p = k.plan(scenarios[0], "ppo")
    assert sorted(p.sequence) == sorted(scenarios[0].norad.tolist())


def test_the_guided_search_is_never_worse_than_greedy(scenarios):
    for s in scenarios:
        guided = k.plan(s, "ppo-search")
        greedy = k.plan(s, "greedy")
        assert guided.planner == "ppo-search"
        assert sorted(guided.sequence) == sorted(s.norad.tolist())
        assert guided.ttr_s <= greedy.ttr_s


def test_objects_pickle(iridium, builtin, scenarios):
    for c in (iridium, builtin):
        c2 = pickle.loads(pickle.dumps(c))
        assert c2.norad.tolist() == c.norad.tolist() and c2.source == c.source
    s2 = pickle.loads(pickle.dumps(scenarios[0]))
    assert s2.to_json() == scenarios[0].to_json()
    p = k.plan(scenarios[0])
    assert pickle.loads(pickle.dumps(p)) == p
    for sol in k.lambert([7000.0, 0.0, 0.0], [0.0, 7100.0, 100.0], 9000.0, max_revs=1):
        back = pickle.loads(pickle.dumps(sol))
        assert (back.revs, back.branch) == (sol.revs, sol.branch)
        assert back.v1.tolist() == sol.v1.tolist() and back.v2.tolist() == sol.v2.tolist()


def test_planning_releases_the_gil(iridium):
    """A Python thread keeps running while a planner works in Rust."""
    [big] = k.Scenario.sample(iridium, split="train", count=1, objects=30, seed=4)
    ticks = 0
    stop = threading.Event()

    def count():
        nonlocal ticks
        while not stop.is_set():
            ticks += 1
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    start = time.perf_counter()
    k.plan(big, "exact[time_limit_s=1]")
    elapsed = time.perf_counter() - start
    stop.set()
    t.join()
    assert elapsed > 0.5
    # With the GIL held the counter would not move at all during the plan.
    assert ticks > 50, ticks
