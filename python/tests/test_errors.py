"""Every documented error: the Rust message as a ValueError / FileNotFoundError, never a crash."""

from __future__ import annotations

import pytest

import kessler_adr as k
from kessler_adr.gym import DebrisTourEnv

from conftest import IRIDIUM_2021


def test_missing_files(tmp_path):
    with pytest.raises(FileNotFoundError, match="no-such.tle"):
        k.Catalog.load(tmp_path / "no-such.tle")
    with pytest.raises(FileNotFoundError):
        k.Scenario.load(tmp_path / "no-such.json")
    with pytest.raises(FileNotFoundError):
        k.evaluate(tmp_path / "no-such-folder", "greedy")


def test_bad_catalog_names_file_line_and_problem(tmp_path):
    lines = IRIDIUM_2021.read_text().splitlines(keepends=True)
    bad = list(lines[:9])
    # Break the checksum of the second record's line 1 (3LE: file line 5).
    l1 = bad[4].rstrip("\r\n")
    bad[4] = l1[:-1] + str((int(l1[-1]) + 1) % 10) + "\n"
    path = tmp_path / "bad.tle"
    path.write_text("".join(bad))
    with pytest.raises(ValueError, match=r"bad\.tle:\d+: .*checksum"):
        k.Catalog.load(path)
    c = k.Catalog.load(path, skip_bad=True)
    assert len(c) == 2 and len(c.skipped) == 1 and "checksum" in c.skipped[0]
    garbage = tmp_path / "garbage.tle"
    garbage.write_bytes(b"\x00\x01binary")
    with pytest.raises(ValueError, match="NUL"):
        k.Catalog.load(garbage)


def test_bad_scenarios(tmp_path, iridium):
    with pytest.raises(ValueError, match="<string>:1:2: key must be a string"):
        k.Scenario.from_json("{not json")
    with pytest.raises(ValueError, match="split"):
        k.Scenario.sample(iridium, split="validation")
    with pytest.raises(ValueError):
        k.Scenario.sample(iridium, objects=0)
    with pytest.raises(ValueError, match="model"):
        k.Scenario.sample(iridium, model="warp")
    with pytest.raises(ValueError, match="no object with NORAD id 1"):
        k.Scenario.from_catalog(iridium, [1], "2021-10-02T00:00:00Z")
    with pytest.raises(ValueError):
        k.Scenario.from_catalog(iridium, iridium.norad[:3].tolist(), "yesterday")
    with pytest.raises(ValueError, match="altitude"):
        k.Scenario.from_catalog(iridium, iridium.norad[:3].tolist(), "2021-10-02T00:00:00Z", parking=(-5.0, 86.0, 0.0, 0.0))
    [s] = k.Scenario.sample(iridium, count=1, objects=4)
    s.save(tmp_path / "s.json")
    with pytest.raises(ValueError, match="exists|force"):
        s.save(tmp_path / "s.json")
    s.save(tmp_path / "s.json", force=True)


def test_bad_planners_carry_the_cli_message(scenarios, cli, tmp_path):
    path = tmp_path / "s.json"
    scenarios[0].save(path)
    for spec in ["ga[population=0]", "ga[populaton=20]", "exact[time_limit_s=1e19]", "beam[width=2", "annealing"]:
        with pytest.raises(ValueError) as err:
            k.plan(scenarios[0], spec)
        import subprocess

        from conftest import kessler_binary

        done = subprocess.run(
            [str(kessler_binary()), "plan", "--scenario", str(path), "--planner", spec],
            capture_output=True, text=True,
        )
        assert done.returncode != 0
        assert str(err.value) in done.stderr, (str(err.value), done.stderr)
    with pytest.raises(ValueError, match="one at a time"):
        k.plan(scenarios[0], "greedy,beam")
    with pytest.raises(FileNotFoundError):
        k.plan(scenarios[0], "ppo", policy=tmp_path / "none.json")


def test_bad_sequences(scenarios):
    s = scenarios[0]
    ids = s.norad.tolist()
    with pytest.raises(ValueError, match="twice"):
        k.score(s, [ids[0], ids[0]])
    with pytest.raises(ValueError, match="missing"):
        k.score(s, ids[:2])
    with pytest.raises(ValueError, match="not in the scenario: 1"):
        k.score(s, [1] + ids[1:])
    with pytest.raises(ValueError, match="empty"):
        k.score(s, [])
    with pytest.raises(ValueError, match="NORAD"):
        k.score(s, [-4] + ids[1:])


def test_bad_evaluations(scenarios, tmp_path):
    with pytest.raises(ValueError, match="disturb"):
        k.evaluate(scenarios[:1], "greedy", disturb_mean_s=-1)
    with pytest.raises(ValueError):
        k.evaluate(scenarios[:1], "nope")
    with pytest.raises(ValueError, match="at least one"):
        k.evaluate([], "greedy")
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match="no scenario files"):
        k.evaluate(tmp_path / "empty", "greedy")
    # Another planner seed in the same folder: the fingerprint refuses to mix the results.
    k.evaluate(scenarios[:1], "greedy", out=tmp_path / "e", seed=1)
    with pytest.raises(ValueError, match="planner_seed"):
        k.evaluate(scenarios[:1], "greedy", out=tmp_path / "e", seed=2)


def test_bad_environments(iridium):
    with pytest.raises(ValueError, match="fewer than"):
        DebrisTourEnv(catalog=iridium, objects=10_000)
    with pytest.raises(ValueError, match="split"):
        DebrisTourEnv(split="everything")
    with pytest.raises(ValueError, match="model"):
        DebrisTourEnv(model="warp")
    with pytest.raises(ValueError, match="at least 1"):
        DebrisTourEnv(objects=0)


def test_decayed_states_are_an_error_not_a_number(iridium):
    with pytest.raises(ValueError, match="impossible|decayed|negative"):
        iridium.states("2035-01-01T00:00:00Z")
    with pytest.raises(ValueError):
        iridium.states("not a time")
    with pytest.raises(TypeError):
        iridium.states(12345)


def test_campaign_scenarios_are_planned_by_the_planners_of_their_objective(scenarios):
    # One problem model: plan and score take a campaign (SPEC §10) like a tour; a planner that
    # does not plan for its objective is refused, naming both, and the tour environment
    # refuses it rather than ignore its budget and horizon.
    import json

    d = json.loads(scenarios[0].to_json())
    d["mission"] = {"objective": "max-visits", "dv_budget_km_s": 3.0}
    campaign = k.Scenario.from_json(json.dumps(d))
    assert campaign.mission == {
        "objective": "max-visits", "dv_budget_km_s": 3.0, "horizon_s": 604800.0, "service_s": 0.0, "refuel": None,
    }
    assert campaign.weights.tolist() == [1.0] * len(campaign) and scenarios[0].mission is None
    p = k.plan(campaign, "greedy")
    assert p.objective == "max-visits" and p.ttr_s is None and p.total_dv_km_s <= 3.0
    assert p.visits == len(p.sequence) and p.weight == p.visits
    scored = k.score(campaign, p.sequence)
    assert scored.legs == p.legs and scored.ttr_s is None
    with pytest.raises(ValueError, match="planner random does not plan for the objective max-visits"):
        k.plan(campaign, "random")
    with pytest.raises(ValueError, match="objective is max-visits"):
        DebrisTourEnv(scenario=campaign)
    d["mission"]["dv_budget_km_s"] = -1
    with pytest.raises(ValueError, match="mission: dv_budget_km_s: must be above 0"):
        k.Scenario.from_json(json.dumps(d))
