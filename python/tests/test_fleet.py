"""Fleets from Python: fleet scenarios planned and scored as tours are, the same plan as
``kessler plan --json``, and ``fleet_check`` on the shipped GTOC9 campaign and on a broken
copy of it."""

from __future__ import annotations

import pickle
import shutil

import pytest

import kessler_adr as k

from conftest import REPO

BEST = REPO / "docs" / "gtoc9" / "best"


@pytest.fixture(scope="module")
def fleet() -> k.FleetScenario:
    [s] = k.FleetScenario.sample("gtoc9", count=1, objects=8, seed=3)
    return s


def test_a_fleet_scenario_samples_round_trips_and_pickles(fleet):
    assert len(fleet) == 8 and fleet.objective == "min-cost"
    again = k.FleetScenario.from_json(fleet.to_json())
    assert again.to_json() == fleet.to_json()
    assert pickle.loads(pickle.dumps(fleet)).to_json() == fleet.to_json()
    [same] = k.FleetScenario.sample("gtoc9", count=1, objects=8, seed=3)
    assert same.ids == fleet.ids
    with pytest.raises(ValueError, match="stay_days"):
        k.FleetScenario.from_json(fleet.to_json().replace('"stay_days": 5.0', '"stay_days": -5.0'))


def test_a_fleet_plan_scores_to_its_cost_and_matches_the_cli(fleet, cli, tmp_path):
    plan = k.plan(fleet, "fleet-greedy")
    assert plan.objective == "min-cost" and plan.ttr_s is None
    assert plan.visits == 8 and plan.sequence[0] == "launch"
    assert plan.cost_meur == pytest.approx(sum(m["cost_meur"] for m in plan.missions), abs=1e-9)
    assert len(plan.missions) == plan.sequence.count("launch")
    # Every mission costs its base at least.
    assert all(m["cost_meur"] >= 55.0 for m in plan.missions)
    scored = k.score(fleet, plan)
    assert scored.cost_meur == pytest.approx(plan.cost_meur, abs=1e-6)
    assert scored.complete and scored.visited == 8
    # The same stops given by hand fly to the same cost.
    stops = []
    for leg in plan.legs:
        stops.append("launch" if leg["to"] == "launch" else (leg["to"], leg["arrive_s"], leg["revs"]))
    assert k.score(fleet, stops).cost_meur == pytest.approx(plan.cost_meur, abs=1e-6)
    # A mission dropped: incomplete unless partial.
    first_launch_again = plan.sequence.index("launch", 1) if plan.sequence.count("launch") > 1 else None
    if first_launch_again is not None:
        with pytest.raises(ValueError, match="every object"):
            k.score(fleet, stops[first_launch_again:])
        assert k.score(fleet, stops[first_launch_again:], partial=True).visited < 8

    path = tmp_path / "fleet.json"
    path.write_text(fleet.to_json())
    out = cli("plan", "--scenario", str(path), "--planner", "fleet-greedy", "--json")
    [cli_plan] = out["plans"]
    assert cli_plan["sequence"] == plan.sequence
    assert cli_plan["cost_meur"] == plan.cost_meur
    assert set(cli_plan) >= {"ttr_s", "weight", "refuels", "legs", "missions", "cost_meur"}


def test_a_tour_planner_is_refused_on_a_fleet(fleet):
    with pytest.raises(ValueError, match="min-cost"):
        k.plan(fleet, "greedy")


def test_fleet_check_reads_the_shipped_campaign_and_a_broken_one(tmp_path):
    report = k.fleet_check(BEST)
    assert report.valid
    assert report.j_meur == pytest.approx(914.838, abs=5e-4)
    assert len(report.missions) == 14 and report.removed == report.targets == 123
    assert sum(len(m.debris) for m in report.missions) == 123
    assert sum(m.cost_meur for m in report.missions) == pytest.approx(report.j_meur, abs=1e-9)
    assert report.text.rstrip().splitlines()[-1].startswith("J = ")
    assert len(report.to_pandas()) == 14

    broken = tmp_path / "broken"
    shutil.copytree(BEST, broken)
    lines = (broken / "mission-03.txt").read_text().splitlines()
    k_event = next(i for i, l in enumerate(lines) if l.strip() and not l.startswith("#"))
    fields = lines[k_event].split()
    fields[0] = repr(float(fields[0]) + 0.01)  # the first event's epoch, 0.01 d later
    lines[k_event] = " ".join(fields)
    (broken / "mission-03.txt").write_text("\n".join(lines) + "\n")
    bad = k.fleet_check(broken)
    assert not bad.valid
    assert bad.missions[2].violations
    with pytest.raises(FileNotFoundError):
        k.fleet_check(tmp_path / "nowhere")
