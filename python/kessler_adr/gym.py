"""Gymnasium environments over kessler's debris-rendezvous environment (SPEC §6).

``DebrisTourEnv`` is a ``gymnasium.Env``: the observation is SPEC §6's vector (per object its
osculating elements, TEME position, the chaser's position, the visited flags) as a ``Box``,
the action the index of the next object (``Discrete(n)``), and ``action_masks()`` the objects
that may be chosen now (not visited, with a feasible leg) — the method sb3-contrib's
``MaskablePPO`` calls. The environment runs in Rust; an episode draws a fresh scenario of
``objects`` objects from the ``split`` of the catalogue (or replays ``scenario``).

``DebrisTourVecEnv`` steps ``num_envs`` such environments together in Rust across cores
(a ``gymnasium.vector.VectorEnv`` that resets a finished environment in the same step).

Both are registered as ``kessler_adr/DebrisTour-v0`` when this module is imported (importing
``kessler_adr`` does it when gymnasium is installed)::

    env = gymnasium.make("kessler_adr/DebrisTour-v0", objects=10)
    envs = gymnasium.make_vec("kessler_adr/DebrisTour-v0", num_envs=8, vectorization_mode="vector_entry_point")
"""

from __future__ import annotations

import json
import os
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from . import _rust


def _catalog(catalog: _rust.Catalog | str | os.PathLike[str] | None) -> _rust.Catalog | None:
    """A catalogue, or the path of one (str or ``os.PathLike``): gymnasium's keyword arguments
    and subprocess vector environments pass plain values."""
    if isinstance(catalog, (str, os.PathLike)):
        return _rust.Catalog.load(catalog)
    if catalog is not None and not isinstance(catalog, _rust.Catalog):
        raise TypeError(
            "catalog must be a kessler_adr.Catalog or the path of a catalogue file (str or "
            f"os.PathLike), got {type(catalog).__name__}"
        )
    return catalog


def __dir__() -> list[str]:
    """The module's API only (PEP 562)."""
    return sorted(__all__)

ENV_ID = "kessler_adr/DebrisTour-v0"
CAMPAIGN_ENV_ID = "kessler_adr/DebrisCampaign-v0"

__all__ = [
    "CAMPAIGN_ENV_ID",
    "DebrisCampaignEnv",
    "DebrisTourEnv",
    "DebrisTourVecEnv",
    "ENV_ID",
    "register_envs",
]


# Every observation entry lies in [-OBS_BOUND, OBS_BOUND]: the largest is (a − R⊕) / 1000 km
# with a < 500,000 km (states beyond are rejected as impossible); positions / 10,000 km are
# within ±50, the rest (10·e < 10, sines, cosines, flags) within ±10.
OBS_BOUND = 500.0


def _observation_space(dim: int) -> spaces.Box:
    return spaces.Box(-OBS_BOUND, OBS_BOUND, shape=(dim,), dtype=np.float32)


def _obs(raw: bytes) -> np.ndarray:
    return np.frombuffer(raw, dtype="<f4").astype(np.float32)


def _mask(raw: bytes) -> np.ndarray:
    return np.frombuffer(raw, dtype=np.uint8).astype(bool)


class _MaskedEnv(gymnasium.Env):
    """What both environments share: seeded resets of the Rust environment, and masks."""

    _env: Any
    _seed: int | None
    _started: bool

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        if seed is None and not self._started:
            # No seed anywhere: episodes from the generator Gymnasium seeded from entropy.
            seed = self._seed if self._seed is not None else int(self.np_random.integers(2**63))
        self._started = True
        raw, norad = self._env.reset(None if seed is None else int(seed) % 2**64)
        return _obs(raw), {"norad": np.asarray(norad, dtype=np.int64), "action_mask": self.action_masks()}

    def action_masks(self) -> np.ndarray:
        """Which actions are allowed now (bool array of ``n``)."""
        return _mask(self._env.action_mask())


class DebrisTourEnv(_MaskedEnv):
    """One spacecraft, ``objects`` debris: pick the next one until all are visited.

    Args:
        catalog: a ``kessler_adr.Catalog`` or the path of a catalogue file (default: the built-in
            synthetic Iridium 33 cloud).
        split: ``train``, ``test`` or ``eval`` (SPEC §5's 70/15/15 split of the catalogue).
        objects: objects per episode.
        model: transfer model, ``paper`` (SPEC §4.1) or ``min-time`` (§4.2, with its Δv cap:
            an episode can end early, ``info["stuck"]``, when no feasible leg is left).
        seed: seed of the episodes; ``None`` draws one from ``reset(seed=…)`` or entropy.
        scenario: a ``kessler_adr.Scenario`` to replay every episode instead of sampling.

    Reward: −(wait + flight time) / T_max per leg, +1 when every object is visited (SPEC §6).
    ``info`` holds ``norad`` (the episode's objects, after reset), ``leg`` (the leg just
    flown, as the CLI's leg JSON), ``stuck`` and ``action_mask``. A masked action raises
    ``ValueError``.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        catalog: _rust.Catalog | str | os.PathLike[str] | None = None,
        split: str = "train",
        objects: int = 10,
        model: str = "paper",
        seed: int | None = None,
        scenario: _rust.Scenario | None = None,
    ) -> None:
        super().__init__()
        self._seed = seed
        self._env = _rust.Env(_catalog(catalog), split, objects, model, 0 if seed is None else seed, scenario)
        n = self._env.n_objects
        self.observation_space = _observation_space(self._env.obs_dim)
        self.action_space = spaces.Discrete(n)
        self._started = False

    def step(self, action: Any):
        raw, reward, done, stuck, leg = self._env.step(int(action))
        info = {"leg": json.loads(leg), "stuck": stuck}
        if not done:
            info["action_mask"] = self.action_masks()
        return _obs(raw), float(reward), bool(done), False, info


class DebrisTourVecEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` debris-tour environments stepped together in Rust (env k seeded with
    ``seed + k``). A finished environment is reset within the same step: its new episode's
    observation is returned, the last one is in ``info["final_obs"]`` (Gymnasium's
    same-step autoreset). ``action_masks()`` is ``(num_envs, n)``."""

    metadata: dict[str, Any] = {
        "render_modes": [],
        "autoreset_mode": gymnasium.vector.AutoresetMode.SAME_STEP,
    }

    def __init__(
        self,
        num_envs: int = 8,
        catalog: _rust.Catalog | str | os.PathLike[str] | None = None,
        split: str = "train",
        objects: int = 10,
        model: str = "paper",
        seed: int | None = None,
    ) -> None:
        self._seed = seed
        self._envs = _rust.VecEnv(num_envs, _catalog(catalog), split, objects, model, 0 if seed is None else seed)
        self.num_envs = num_envs
        n, dim = self._envs.n_objects, self._envs.obs_dim
        self.single_observation_space = _observation_space(dim)
        self.single_action_space = spaces.Discrete(n)
        self.observation_space = gymnasium.vector.utils.batch_space(self.single_observation_space, num_envs)
        self.action_space = gymnasium.vector.utils.batch_space(self.single_action_space, num_envs)
        self._masks = np.ones((num_envs, n), dtype=bool)
        self._started = False

    def reset(self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None):
        if isinstance(seed, list):
            seed = seed[0]
        if seed is None and not self._started:
            seed = self._seed if self._seed is not None else int(np.random.SeedSequence().entropy % 2**63)
        self._started = True
        raw, masks = self._envs.reset(None if seed is None else int(seed) % 2**64)
        self._masks = _mask(masks).reshape(self.num_envs, -1)
        obs = _obs(raw).reshape(self.num_envs, -1)
        return obs, {"action_mask": self._masks.copy()}

    def step(self, actions: Any):
        acts = [int(a) for a in np.asarray(actions).reshape(-1)]
        raw, rewards, dones, masks, finals = self._envs.step(acts)
        obs = _obs(raw).reshape(self.num_envs, -1)
        self._masks = _mask(masks).reshape(self.num_envs, -1)
        dones = np.asarray(dones, dtype=bool)
        info: dict[str, Any] = {"action_mask": self._masks.copy()}
        if dones.any():
            final = np.empty(self.num_envs, dtype=object)
            for k, f in enumerate(finals):
                final[k] = None if f is None else _obs(f)
            info["final_obs"] = final
            info["_final_obs"] = dones.copy()
        return obs, np.asarray(rewards, dtype=np.float64), dones, np.zeros(self.num_envs, dtype=bool), info

    def action_masks(self) -> np.ndarray:
        """Which actions are allowed now, per environment (bool array ``(num_envs, n)``)."""
        return self._masks.copy()


class DebrisCampaignEnv(_MaskedEnv):
    """One spacecraft, ``objects`` candidate debris, a Δv budget and a horizon (SPEC §10):
    pick the next debris to visit until none is reachable. The campaign sibling of
    :class:`DebrisTourEnv` over the same problem model and rules.

    Args:
        catalog: a ``kessler_adr.Catalog`` or the path of a catalogue file (default: the built-in
            synthetic Iridium 33 cloud).
        split: ``train``, ``test`` or ``eval``.
        objects: candidates per episode.
        dv_budget_km_s, horizon_s: the campaign's limits (SPEC §10's defaults: 3 km/s, 7 days);
            the ``phasing`` transfer model, objective ``max-visits``.
        seed: seed of the episodes; ``None`` draws one from ``reset(seed=…)`` or entropy.
        scenario: a campaign ``kessler_adr.Scenario`` (one with a ``mission`` block) to replay
            every episode instead of sampling.

    Observation: the campaign policy's features (``campaign-v1``: per candidate its leg's Δv
    and time against what is left, its geometry; the budget and time left), as a ``Box``.
    Action: the candidate to visit next (``Discrete(objects)``); ``action_masks()`` the ones
    whose leg fits the budget left and arrives by the horizon. Reward: the weight of the object
    reached (1 for ``max-visits``). When nothing is reachable and the scenario has a depot, the
    chaser refuels there first if that makes a candidate reachable. ``info`` holds ``norad``
    (after reset), ``legs`` (the legs just flown, as the CLI's leg JSON) and ``action_mask``;
    ``stops()`` the stops flown so far, which ``kessler_adr.score_campaign`` accepts.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        catalog: _rust.Catalog | str | os.PathLike[str] | None = None,
        split: str = "train",
        objects: int = 50,
        dv_budget_km_s: float = 3.0,
        horizon_s: float = 7 * 86400.0,
        seed: int | None = None,
        scenario: _rust.Scenario | None = None,
    ) -> None:
        super().__init__()
        self._seed = seed
        self._env = _rust.CampaignEnv(
            _catalog(catalog), split, objects, dv_budget_km_s, horizon_s, 0 if seed is None else seed, scenario
        )
        # Features are ratios, logarithms of ratios and angles' sines: finite, not boxed.
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(self._env.obs_dim,), dtype=np.float32)
        self.action_space = spaces.Discrete(self._env.n_objects)
        self._started = False

    def step(self, action: Any):
        raw, reward, done, legs = self._env.step(int(action))
        info: dict[str, Any] = {"legs": json.loads(legs)}
        if not done:
            info["action_mask"] = self.action_masks()
        return _obs(raw), float(reward), bool(done), False, info

    def stops(self) -> list[str]:
        """The stops flown in this episode (NORAD ids as strings, ``"depot"``)."""
        return self._env.stops()


def register_envs() -> None:
    """Registers ``kessler_adr/DebrisTour-v0`` (and its vector entry point) and
    ``kessler_adr/DebrisCampaign-v0`` with Gymnasium."""
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(
            id=ENV_ID,
            entry_point="kessler_adr.gym:DebrisTourEnv",
            vector_entry_point="kessler_adr.gym:DebrisTourVecEnv",
        )
    if CAMPAIGN_ENV_ID not in gymnasium.registry:
        gymnasium.register(id=CAMPAIGN_ENV_ID, entry_point="kessler_adr.gym:DebrisCampaignEnv")


register_envs()
