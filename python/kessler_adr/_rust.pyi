"""Type stubs of the Rust extension (``python/src/lib.rs``)."""

import datetime
import os
from typing import Any, Callable

import numpy as np
import numpy.typing as npt

__version__: str
DEFAULT_SPLIT_SEED: int

class Catalog:
    """A catalogue of element sets (TLE, 3LE, OMM JSON or OMM CSV), every record checked."""

    @staticmethod
    def load(path: str | os.PathLike[str], skip_bad: bool = False) -> Catalog:
        """Loads a catalogue file; a bad record raises ``ValueError`` (file, line, object,
        problem) unless ``skip_bad``; a missing file raises ``FileNotFoundError``."""
    @staticmethod
    def builtin() -> Catalog:
        """The built-in synthetic Iridium 33 debris cloud."""
    def __len__(self) -> int: ...
    @property
    def source(self) -> str: ...
    @property
    def norad(self) -> npt.NDArray[np.int64]:
        """NORAD catalogue numbers, in file order."""
    @property
    def names(self) -> list[str | None]: ...
    @property
    def skipped(self) -> list[str]:
        """The records skipped under ``skip_bad=True``, as error messages."""
    def states(self, at_utc: str | datetime.datetime) -> npt.NDArray[np.float64]:
        """``(n, 6)``: TEME position (km) and velocity (km/s) of every object at ``at_utc``."""

class Scenario:
    """t0, the parking orbit, the transfer model and the objects to visit."""

    @staticmethod
    def load(path: str | os.PathLike[str]) -> Scenario: ...
    @staticmethod
    def from_json(text: str, source: str = "<string>") -> Scenario: ...
    @staticmethod
    def sample(
        catalog: Catalog | str | os.PathLike[str],
        split: str = "eval",
        count: int = 1,
        objects: int = 10,
        seed: int = 1,
        model: str = "paper",
        split_seed: int = ...,
    ) -> list[Scenario]:
        """``count`` scenarios as ``kessler scenario sample`` draws them."""
    @staticmethod
    def from_catalog(
        catalog: Catalog | str | os.PathLike[str],
        norad: list[int],
        t0_utc: str | datetime.datetime,
        parking: tuple[float, float, float, float] | None = None,
        model: str = "paper",
    ) -> Scenario:
        """The catalogue's objects ``norad`` in this order, from the parking orbit
        ``(alt_km, inc_deg, raan_deg, u_deg)`` (default: SPEC §3's)."""
    def to_json(self) -> str: ...
    def save(self, path: str | os.PathLike[str], force: bool = False) -> None: ...
    def __len__(self) -> int: ...
    @property
    def norad(self) -> npt.NDArray[np.int64]: ...
    @property
    def t0_utc(self) -> str: ...
    @property
    def model(self) -> str: ...
    @property
    def mission(self) -> dict[str, Any] | None:
        """The campaign block (SPEC §10), or None for the tour of every object."""
    @property
    def weights(self) -> npt.NDArray[np.float64]:
        """Each object's campaign weight (1 unless a max-weight campaign says otherwise)."""

class LambertSolution:
    """One Lambert arc."""

    @property
    def revs(self) -> int: ...
    @property
    def branch(self) -> str:
        """``single``, ``long-period`` or ``short-period``."""
    @property
    def v1(self) -> npt.NDArray[np.float64]:
        """Velocity at r1, km/s."""
    @property
    def v2(self) -> npt.NDArray[np.float64]:
        """Velocity at r2, km/s."""

class Env:
    """SPEC §6's environment, stepped in Rust (``kessler_adr.gym`` wraps it)."""

    def __init__(
        self,
        catalog: Catalog | None = None,
        split: str = "train",
        objects: int = 10,
        model: str = "paper",
        seed: int = 0,
        scenario: Scenario | None = None,
    ) -> None: ...
    @property
    def n_objects(self) -> int: ...
    @property
    def obs_dim(self) -> int: ...
    def reset(self, seed: int | None = None) -> tuple[bytes, list[int]]: ...
    def action_mask(self) -> bytes: ...
    def step(self, action: int) -> tuple[bytes, float, bool, bool, str]: ...

class VecEnv:
    """Many environments stepped together in Rust, each reset as its episode ends."""

    def __init__(
        self,
        num_envs: int,
        catalog: Catalog | None = None,
        split: str = "train",
        objects: int = 10,
        model: str = "paper",
        seed: int = 0,
    ) -> None: ...
    @property
    def n_objects(self) -> int: ...
    @property
    def obs_dim(self) -> int: ...
    def reset(self, seed: int | None = None) -> tuple[bytes, bytes]: ...
    def step(self, actions: list[int]) -> tuple[bytes, list[float], list[bool], bytes, list[bytes | None]]: ...

def _lambert(
    r1: list[float], r2: list[float], tof_s: float, mu_km3_s2: float, prograde: bool, max_revs: int
) -> tuple[list[LambertSolution], list[str]]: ...
def _planners() -> str: ...
def _plan(scenario: Scenario, planner: str, seed: int, policy: str | None) -> str: ...
def _score(scenario: Scenario, sequence: list[int], partial: bool) -> str: ...
def _campaign_planners() -> str: ...
def _plan_campaign(scenario: Scenario, planner: str = "greedy", seed: int = 0) -> str: ...
def _score_campaign(scenario: Scenario, stops: list[str]) -> str: ...
def _chaser_states(
    scenario: Scenario, stops: list[str], times: list[float]
) -> list[tuple[float, float, float, float, float, float]]: ...
def _load_scenarios(folder: str | os.PathLike[str]) -> list[tuple[str, Scenario]]: ...
def _evaluate(
    scenarios: list[Scenario],
    names: list[str],
    planners: str,
    out: str,
    seed: int,
    restart: bool,
    disturb_mean_s: float | None,
    policy: str | None,
    progress: Callable[[int, int], None] | None,
) -> tuple[str, str]: ...
def _train(
    out: str,
    catalog: Catalog | str | os.PathLike[str] | None,
    objects: int,
    max_objects: int | None,
    steps: int,
    envs: int,
    seed: int,
    model: str,
    split: str,
    warm_start: str | None,
    resume: bool,
) -> str: ...

class CampaignEnv:
    def __init__(
        self,
        catalog: Catalog | None = None,
        split: str = "train",
        objects: int = 50,
        dv_budget_km_s: float = 3.0,
        horizon_s: float = 604800.0,
        seed: int = 0,
        scenario: Scenario | None = None,
    ) -> None: ...
    @property
    def n_objects(self) -> int: ...
    @property
    def obs_dim(self) -> int: ...
    def reset(self, seed: int | None = None) -> tuple[bytes, list[int]]: ...
    def action_mask(self) -> bytes: ...
    def stops(self) -> list[str]: ...
    def step(self, action: int) -> tuple[bytes, float, bool, str]: ...

class FleetScenario:
    """A fleet scenario (objective ``min-cost``): targets, mission rules, spacecraft, cost and
    how legs are flown."""

    @staticmethod
    def load(path: str | os.PathLike[str]) -> FleetScenario: ...
    @staticmethod
    def from_json(text: str, source: str = "<string>") -> FleetScenario: ...
    @staticmethod
    def sample(
        problem: str = "gtoc9", count: int = 1, objects: int = 10, seed: int = 1, window_days: float = 730.0
    ) -> list[FleetScenario]: ...
    def to_json(self) -> str: ...
    def __len__(self) -> int: ...
    @property
    def ids(self) -> list[int]: ...
    @property
    def objective(self) -> str: ...

def _plan_fleet(scenario: FleetScenario, planner: str = "fleet-pilot", seed: int = 0) -> str: ...
def _score_fleet(scenario: FleetScenario, stops: list[tuple[str, float, int]], partial: bool = False) -> str: ...
def _fleet_check(dir: str | os.PathLike[str]) -> str: ...
