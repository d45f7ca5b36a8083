"""Campaigns (SPEC §10) from Python: planning and scoring as the CLI does, and every
object-to-object leg recomputed independently from the plan JSON alone — states by python-sgp4
from the scenario's TLE lines at ``depart_utc`` and ``depart_utc + tof_s``, the arc by a Lambert
solve with the leg's ``revs`` and ``branch`` — to the leg's ``dv_km_s`` (docs/campaigns.md)."""

from __future__ import annotations

import datetime as dt
import json

import numpy as np
import pytest

import kessler_adr as k


def _campaign(catalog: k.Catalog, objects: int = 14, seed: int = 3, budget: float = 2.0):
    sc = k.Scenario.sample(catalog, split="eval", count=1, objects=objects, seed=seed, model="phasing")[0]
    d = json.loads(sc.to_json())
    d["mission"] = {"objective": "max-visits", "dv_budget_km_s": budget, "horizon_s": 3 * 86400}
    return k.Scenario.from_json(json.dumps(d), "campaign"), d


def test_campaign_plans_keep_the_budget_and_match_the_cli(iridium, cli, tmp_path):
    sc, d = _campaign(iridium)
    assert sc.mission["dv_budget_km_s"] == 2.0
    names = [p["name"] for p in k.campaign_planners()]
    assert names == ["greedy", "beam", "mcts", "ga", "local", "exact", "ppo", "ppo-search"]
    plans = {p: k.plan_campaign(sc, p) for p in ("greedy", "beam", "exact")}
    for p in plans.values():
        assert p["total_dv_km_s"] <= 2.0
        assert p["end_s"] <= 3 * 86400
        assert len(p["legs"]) == p["visits"] + p["refuels"]
    assert plans["exact"]["proven"] is True
    assert all(p["visits"] <= plans["exact"]["visits"] for p in plans.values())
    path = tmp_path / "c.json"
    path.write_text(sc.to_json())
    out = cli("plan", "--scenario", str(path), "--planner", "beam", "--json")["plans"][0]
    for key in ("sequence", "visits", "total_dv_km_s", "end_s", "legs"):
        assert out[key] == plans["beam"][key], key
    scored = k.score_campaign(sc, plans["beam"]["sequence"])
    assert scored["legs"] == plans["beam"]["legs"]
    with pytest.raises(ValueError, match=r"do not fly under the scenario's rules \(max-visits\): stop"):
        k.score_campaign(sc, [o["norad"] for o in d["objects"]])
    with pytest.raises(ValueError, match="no refuelling depot"):
        k.score_campaign(sc, ["depot"])
    with pytest.raises(ValueError, match="not a candidate"):
        k.score_campaign(sc, [1])
    # One plan for every problem: plan() of a campaign is plan_campaign()'s plan.
    same = k.plan(sc, "beam")
    assert (same.sequence, same.visits, same.total_dv_km_s) == (
        plans["beam"]["sequence"], plans["beam"]["visits"], plans["beam"]["total_dv_km_s"]
    )
    assert same.ttr_s is None and same.objective == "max-visits"


def _utc(text: str) -> dt.datetime:
    return dt.datetime.fromisoformat(text.replace("Z", "+00:00"))


def test_legs_recompute_from_the_plan_json_with_python_sgp4(iridium):
    sgp4_api = pytest.importorskip("sgp4.api")
    sc, d = _campaign(iridium, objects=20, seed=5, budget=3.0)
    plan = k.plan_campaign(sc, "beam")
    tle = {o["norad"]: o["tle"] for o in d["objects"]}

    def state(norad: int, at: dt.datetime) -> np.ndarray:
        sat = sgp4_api.Satrec.twoline2rv(*tle[norad], sgp4_api.WGS72)
        jd, fr = sgp4_api.jday(at.year, at.month, at.day, at.hour, at.minute, at.second + at.microsecond * 1e-6)
        err, r, v = sat.sgp4(jd, fr)
        assert err == 0
        return np.array([*r, *v])

    checked = 0
    for leg in plan["legs"]:
        if not isinstance(leg["from"], int) or not isinstance(leg["to"], int):
            continue  # from the parking orbit or to/from the depot: kessler's drifting circle
        depart = _utc(leg["depart_utc"])
        c = state(leg["from"], depart)
        t = state(leg["to"], depart + dt.timedelta(seconds=leg["tof_s"]))
        arcs = [a for a in k.lambert(c[:3], t[:3], leg["tof_s"], prograde=True, max_revs=leg["revs"]) if a.revs == leg["revs"]]
        if leg["revs"] > 0:
            # The long-period branch is the one of higher energy (larger |v1|).
            arcs.sort(key=lambda a: -np.linalg.norm(a.v1))
            arcs = arcs[:1] if leg["branch"] == "long-period" else arcs[-1:]
        dv = np.linalg.norm(np.asarray(arcs[0].v1) - c[3:]) + np.linalg.norm(t[3:] - np.asarray(arcs[0].v2))
        # SGP4 directly vs kessler's interpolated tables (cm, < 0.1 mm/s): far below 1 m/s.
        assert abs(dv - leg["dv_km_s"]) < 1e-3, (leg, dv)
        checked += 1
    assert checked >= 1, plan
