"""kessler_adr: active-debris-removal mission planning, from Python.

The Python face of kessler (a Rust toolkit): real TLE/OMM catalogues propagated with SGP4,
Izzo's Lambert solver, the planners of the ``kessler`` command (greedy, GA, beam, exact, local
search, masked PPO), evaluations, and a Gymnasium environment. Everything is computed by the
Rust library; this package gives it numpy arrays, dataclasses and Python errors. Units are in
the names: ``_km``, ``_km_s``, ``_s``, ``_utc``.

>>> import kessler_adr as k
>>> catalog = k.Catalog.builtin()
>>> [scenario] = k.Scenario.sample(catalog, split="eval", count=1, objects=10, seed=1)
>>> plan = k.plan(scenario, "beam[width=8]")
>>> plan.ttr_s > 0
True
"""

from __future__ import annotations

import json
import os
import tempfile
import warnings
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Sequence

import numpy as np

from . import _rust

__all__ = [
    "Catalog",
    "Scenario",
    "FleetScenario",
    "FleetCheck",
    "FleetMission",
    "LambertSolution",
    "Plan",
    "Score",
    "Rows",
    "lambert",
    "plan",
    "planners",
    "score",
    "campaign_planners",
    "plan_campaign",
    "score_campaign",
    "fleet_check",
    "chaser_states",
    "evaluate",
    "train",
    "MU_EARTH_KM3_S2",
    "__version__",
]



def __dir__() -> list[str]:
    """The package's API only (PEP 562): not the modules and names its code imports."""
    return sorted(set(__all__) | {"gym"})


__version__: str = _rust.__version__
MU_EARTH_KM3_S2 = 398600.4418
"""Earth's gravitational parameter, km³/s² (the value of SPEC §2 and ``kessler lambert``)."""


Catalog = _rust.Catalog
Scenario = _rust.Scenario
FleetScenario = _rust.FleetScenario
LambertSolution = _rust.LambertSolution


def _vec3(name: str, value: Any) -> list[float]:
    a = np.asarray(value, dtype=np.float64)
    if a.shape != (3,):
        raise ValueError(f"{name} must have 3 components (km), got shape {a.shape}")
    return [float(x) for x in a]


def lambert(
    r1: Sequence[float] | np.ndarray,
    r2: Sequence[float] | np.ndarray,
    tof_s: float,
    mu_km3_s2: float = MU_EARTH_KM3_S2,
    prograde: bool = True,
    max_revs: int = 0,
) -> list[_rust.LambertSolution]:
    """Izzo's Lambert solver, as ``kessler lambert`` runs it: every arc from ``r1`` to ``r2``
    (km) in ``tof_s`` seconds with 0..``max_revs`` complete revolutions: the 0-revolution
    arc, then per count its two branches (``.branch``), as pykep's ``lambert_problem`` finds
    them (pykep may list a count's two branches the other way round). A branch that does not converge is left out with a ``RuntimeWarning``; input
    with no solution at all raises ``ValueError``."""
    if max_revs < 0:
        raise ValueError(f"max_revs must be ≥ 0, got {max_revs}")
    solutions, failed = _rust._lambert(
        _vec3("r1", r1), _vec3("r2", r2), float(tof_s), float(mu_km3_s2), bool(prograde), int(max_revs)
    )
    for message in failed:
        warnings.warn(message, RuntimeWarning, stacklevel=2)
    return solutions


@dataclass(frozen=True)
class Plan:
    """A plan of any scenario — a tour or a campaign — as ``kessler plan --json`` lists it.
    A metric that does not apply to the scenario's objective is ``None`` (a campaign's
    ``ttr_s``, a tour's ``weight``)."""

    planner: str
    sequence: list[int | str]
    ttr_s: float | None
    total_dv_km_s: float
    exec_s: float
    oracle_s: float
    legs: list[dict[str, Any]]
    proven: bool | None = None
    objective: str = "min-time"
    visits: int = 0
    weight: float | None = None
    candidates: int = 0
    refuels: int | None = None
    end_s: float = 0.0
    dv_budget_km_s: float | None = None
    horizon_s: float | None = None
    stopped_by: str | None = None
    cost_meur: float | None = None
    """A fleet's cost, MEUR (objective ``min-cost``; ``None`` otherwise)."""
    missions: list[dict[str, Any]] | None = None
    """A fleet's missions in launch order: ``debris``, ``arrivals_s``, ``arrivals_utc``,
    ``dv_km_s``, ``m0_kg``, ``cost_meur`` each (``min-cost``; ``None`` otherwise)."""

    @classmethod
    def _from_json(cls, text: str) -> "Plan":
        d = json.loads(text)
        return cls(
            planner=d["planner"],
            sequence=d["sequence"],
            ttr_s=d["ttr_s"],
            total_dv_km_s=d["total_dv_km_s"],
            exec_s=d["exec_s"],
            oracle_s=d["oracle_s"],
            legs=d["legs"],
            proven=d.get("proven"),
            objective=d["objective"],
            visits=d["visits"],
            weight=d["weight"],
            candidates=d["candidates"],
            refuels=d["refuels"],
            end_s=d["end_s"],
            dv_budget_km_s=d["dv_budget_km_s"],
            horizon_s=d["horizon_s"],
            stopped_by=d["stopped_by"],
            cost_meur=d.get("cost_meur"),
            missions=d.get("missions"),
        )


@dataclass(frozen=True)
class Score:
    """A flown sequence, as ``kessler score --json`` reports it (the plan shape's figures)."""

    ttr_s: float | None
    total_dv_km_s: float
    complete: bool
    visited: int
    objects: int
    sequence: list[int]
    legs: list[dict[str, Any]]
    objective: str = "min-time"
    weight: float | None = None
    refuels: int | None = None
    end_s: float = 0.0
    cost_meur: float | None = None
    missions: list[dict[str, Any]] | None = None

    @classmethod
    def _from_dict(cls, d: dict[str, Any]) -> "Score":
        return cls(**{k: d.get(k) for k in cls.__dataclass_fields__})


def planners() -> list[dict[str, Any]]:
    """Every planner of the registry: ``{"name", "options": {key: default}, "about"}``, as
    ``kessler planners --json`` prints them. A planner string is ``NAME`` or
    ``NAME[key=value;…]`` (``beam[width=32]``), or ``local:NAME``."""
    return json.loads(_rust._planners())


def _policy_arg(policy: str | os.PathLike[str] | None) -> str | None:
    return None if policy is None else os.fspath(policy)


def plan(
    scenario: _rust.Scenario | _rust.FleetScenario,
    planner: str | None = None,
    seed: int = 0,
    policy: str | os.PathLike[str] | None = None,
) -> Plan:
    """Plans ``scenario`` with one planner (a CLI planner string; default ``greedy``, and
    ``fleet-pilot`` for a fleet). ``policy`` is the policy file of ``ppo`` (default: the
    shipped one). The GIL is released while it plans. A fleet's plan has ``cost_meur`` and
    ``missions``, and a ``"launch"`` stop in its ``sequence`` before each mission."""
    if isinstance(scenario, _rust.FleetScenario):
        return Plan._from_json(_rust._plan_fleet(scenario, planner or "fleet-pilot", seed))
    return Plan._from_json(_rust._plan(scenario, planner or "greedy", seed, _policy_arg(policy)))


def _fleet_stops(sequence: Any) -> list[tuple[str, float, int]]:
    """A fleet's stops from a :class:`Plan` (its legs) or from ``"launch"`` and ``(id,
    arrive_s, revs)`` items."""
    if isinstance(sequence, (Plan, Score)):
        return [
            ("launch", float(leg["arrive_s"]), 0) if leg["to"] == "launch"
            else (str(leg["to"]), float(leg["arrive_s"]), int(leg["revs"]))
            for leg in sequence.legs
        ]
    stops = []
    for item in sequence:
        if isinstance(item, str) and item == "launch":
            stops.append(("launch", 0.0, 0))
        else:
            target, arrive_s, revs = item
            stops.append((str(int(target)), float(arrive_s), int(revs)))
    return stops


def score(
    scenario: _rust.Scenario | _rust.FleetScenario, sequence: Any, partial: bool = False
) -> Score:
    """Flies ``sequence`` (NORAD ids) on ``scenario`` with its transfer model. Every object
    must be visited unless ``partial=True``. On a fleet, ``sequence`` is a fleet
    :class:`Plan` (re-flown from its legs) or ``"launch"`` before each mission and ``(id,
    arrive_s, revs)`` per target; the score has ``cost_meur`` and ``missions``."""
    if isinstance(scenario, _rust.FleetScenario):
        d = json.loads(_rust._score_fleet(scenario, _fleet_stops(sequence), partial))
        return Score._from_dict(d)
    ids = [int(x) for x in np.asarray(list(sequence)).ravel()]
    d = json.loads(_rust._score(scenario, ids, partial))
    return Score._from_dict(d)


def campaign_planners() -> list[dict[str, Any]]:
    """The campaign planners (SPEC §10: which debris, within a Δv budget and a horizon):
    ``{"name", "options", "about"}`` each."""
    return json.loads(_rust._campaign_planners())


def plan_campaign(scenario: _rust.Scenario, planner: str = "greedy", seed: int = 0) -> dict[str, Any]:
    """:func:`plan` as a dict (kept for earlier callers: ``plan`` takes campaigns too).
    Plans a campaign scenario (one with a ``mission`` block) with one campaign planner;
    returns the plan as ``kessler plan --json`` lists it: ``visits``, ``weight``,
    ``sequence``, ``total_dv_km_s``, ``end_s``, ``legs`` (each with ``depart_utc``, ``tof_s``,
    ``revs``, ``branch``, ``dv_km_s``; a refuelling stop has ``"to": "depot"``), …"""
    return json.loads(_rust._plan_campaign(scenario, planner, seed))


def score_campaign(scenario: _rust.Scenario, stops: Iterable[int | str]) -> dict[str, Any]:
    """Flies a campaign's stops (NORAD ids, or ``"depot"`` for a refuelling stop) and checks
    the budget and the horizon; ``ValueError`` names the first stop that breaks a rule."""
    return json.loads(_rust._score_campaign(scenario, [str(s) for s in stops]))


@dataclass(frozen=True)
class FleetMission:
    """One mission of a checked fleet: its debris, rendezvous epochs (MJD2000), Δv, launch
    mass and cost, and the rules it breaks."""

    file: str
    debris: list[int]
    epochs_mjd2000: list[float]
    dv_km_s: float
    m0_kg: float | None
    cost_meur: float | None
    violations: list[str]


@dataclass(frozen=True)
class FleetCheck:
    """What ``kessler fleet check DIR`` says of a folder of mission files: ``j_meur``, whether
    the campaign is ``valid`` (every rule kept), one :class:`FleetMission` per file, and the
    checker's text (its last line ``J = … MEUR``)."""

    j_meur: float
    valid: bool
    removed: int
    targets: int
    missions: list[FleetMission]
    violations: list[str]
    text: str

    def to_pandas(self) -> Any:
        """One row per mission (pandas must be installed)."""
        import pandas as pd

        return pd.DataFrame([m.__dict__ for m in self.missions])


def fleet_check(dir: str | os.PathLike[str]) -> FleetCheck:
    """Re-flies the mission files of ``dir`` (``kessler fleet solve``'s folder) under every
    GTOC9 rule, with the problem its ``problem.json`` records (else GTOC9)."""
    d = json.loads(_rust._fleet_check(os.fspath(dir)))
    missions = [
        FleetMission(**{k: m[k] for k in FleetMission.__dataclass_fields__}) for m in d["missions"]
    ]
    return FleetCheck(
        j_meur=d["j_meur"],
        valid=d["valid"],
        removed=d["removed"],
        targets=d["targets"],
        missions=missions,
        violations=d["violations"],
        text=d["text"],
    )


def chaser_states(
    scenario: _rust.Scenario, sequence: Iterable[int | str], times_s: Iterable[float]
) -> np.ndarray:
    """The chaser's states along the flown ``sequence`` (NORAD ids, and ``"depot"`` in a
    campaign) at ``times_s`` (seconds after the scenario's t0, up to the last arrival): an
    ``(N, 6)`` array of TEME position (km) and velocity (km/s), as ``kessler export`` samples
    them and ``kessler view`` draws them. At a burn, the state just after it."""
    times = [float(t) for t in times_s]
    rows = _rust._chaser_states(scenario, [str(s) for s in sequence], times)
    return np.array(rows, dtype=float).reshape(len(times), 6)


class Rows(list):
    """The results of an evaluation: one dict per (scenario, planner) run, with the columns of
    results.csv. ``.failures`` lists the runs without a plan; ``.to_pandas()`` gives a
    DataFrame (pandas must be installed)."""

    failures: list[dict[str, Any]]
    out: str | None

    def __init__(self, rows: Iterable[dict[str, Any]], failures: list[dict[str, Any]], out: str | None):
        super().__init__(rows)
        self.failures = failures
        self.out = out

    def to_pandas(self) -> Any:
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("Rows.to_pandas() needs pandas: pip install pandas") from e
        return pd.DataFrame(list(self))


def evaluate(
    scenarios: Sequence[_rust.Scenario] | str | os.PathLike[str],
    planners: str | Sequence[str] = "greedy,ga",
    out: str | os.PathLike[str] | None = None,
    seed: int = 0,
    restart: bool = False,
    disturb_mean_s: float | None = None,
    policy: str | os.PathLike[str] | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> Rows:
    """Every planner on every scenario, as ``kessler evaluate`` (in parallel across scenarios,
    the GIL released). ``scenarios`` is a list of ``Scenario`` (named ``scenario-000``, …) or a
    folder of scenario files. With ``out``, the run is journaled there (results.csv,
    summary.md, figures) and an interrupted run resumes; without it, it runs in a temporary
    folder that is removed."""
    if isinstance(scenarios, (str, os.PathLike)):
        folder = os.fspath(scenarios)
        if not os.path.isdir(folder):
            raise FileNotFoundError(f"{folder}: no such scenario folder")
        pairs = _rust._load_scenarios(folder)
        names = [name for name, _ in pairs]
        loaded = [scenario for _, scenario in pairs]
    else:
        loaded = list(scenarios)
        names = [f"scenario-{i:03}" for i in range(len(loaded))]
    spec = planners if isinstance(planners, str) else ",".join(planners)
    if out is None:
        with tempfile.TemporaryDirectory(prefix="kessler-eval-") as tmp:
            rows, failures = _rust._evaluate(
                loaded, names, spec, tmp, seed, restart, disturb_mean_s, _policy_arg(policy), progress
            )
        return Rows(json.loads(rows), json.loads(failures), None)
    out = os.fspath(out)
    rows, failures = _rust._evaluate(
        loaded, names, spec, out, seed, restart, disturb_mean_s, _policy_arg(policy), progress
    )
    return Rows(json.loads(rows), json.loads(failures), out)


def train(
    out: str | os.PathLike[str],
    catalog: _rust.Catalog | str | os.PathLike[str] | None = None,
    objects: int | tuple[int, int] = 10,
    steps: int = 2_000_000,
    envs: int = 16,
    seed: int = 0,
    model: str = "paper",
    split: str = "train",
    warm_start: str | None = None,
    resume: bool = False,
) -> dict[str, Any]:
    """Trains kessler's pointer policy with masked PPO, as ``kessler train --arch pointer``
    (logs, checkpoints after every update, ``resume=True`` continues a run whose inputs are the
    same). ``objects`` may be ``(min, max)`` for mixed sizes; ``warm_start`` an expert planner
    string for behaviour cloning first (``"beam[width=32]"``). Returns where the policy and
    logs are, the steps done and the wall time; the policy plans with
    ``plan(scenario, "ppo", policy=result["policy"])``."""
    lo, hi = (objects, None) if isinstance(objects, int) else (objects[0], objects[1])
    return json.loads(
        _rust._train(os.fspath(out), catalog, lo, hi, steps, envs, seed, model, split, warm_start, resume)
    )


def _register_gym() -> None:
    try:
        from . import gym as _gym  # noqa: F401  (registers kessler_adr/DebrisTour-v0)
    except ImportError:  # gymnasium is optional
        pass


_register_gym()
