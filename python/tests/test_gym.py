"""The Gymnasium environment: the checker, masks, episodes, seeds, the vectorised variant."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import kessler_adr as k
from kessler_adr.gym import DebrisTourEnv, DebrisTourVecEnv


def test_registered_env_passes_the_checker():
    env = gymnasium.make("kessler_adr/DebrisTour-v0", objects=6)
    check_env(env.unwrapped)
    assert env.action_space == gymnasium.spaces.Discrete(6)
    assert env.observation_space.shape == (6 * 14 + 3,)
    env.close()


def run_random_episode(env: DebrisTourEnv, rng: np.random.Generator, seed: int | None):
    obs, info = env.reset(seed=seed)
    norad = info["norad"]
    n = env.action_space.n
    assert env.observation_space.contains(obs)
    visited: list[int] = []
    total, rewards, done, steps = 0.0, [], False, 0
    legs = []
    mask = env.action_masks()
    while not done:
        assert mask.dtype == bool and mask.shape == (n,)
        # Masks never allow a visited object.
        assert not mask[visited].any()
        assert mask.any()
        action = int(rng.choice(np.flatnonzero(mask)))
        obs, reward, done, truncated, info = env.step(action)
        assert not truncated and np.isfinite(reward)
        assert env.observation_space.contains(obs)
        assert info["leg"]["to"] == norad[action]
        visited.append(action)
        legs.append(info["leg"])
        rewards.append(reward)
        total += reward
        steps += 1
        if not done:
            mask = info["action_mask"]
            assert np.array_equal(mask, env.action_masks())
    info["legs"] = legs
    return visited, rewards, info


def test_random_masked_agent_completes_paper_episodes():
    env = DebrisTourEnv(objects=8, seed=3)
    rng = np.random.default_rng(0)
    for episode in range(6):
        visited, rewards, last = run_random_episode(env, rng, None)
        # `paper` legs always exist: every object, once; the last reward carries the +1.
        assert sorted(visited) == list(range(8))
        assert not last["stuck"]
        assert rewards[-1] > 0 > max(rewards[:-1])
        # SPEC §6: reward −(wait + flight) / T_max, the same T_max for every leg.
        durations = [leg["arrive_s"] - leg["ready_s"] for leg in last["legs"]]
        t_max = [-d / r for d, r in zip(durations[:-1], rewards[:-1])]
        np.testing.assert_allclose(t_max, t_max[0], rtol=1e-9)
        assert rewards[-1] == pytest.approx(1 - durations[-1] / t_max[0], rel=1e-9)


def test_min_time_episodes_end_complete_or_stuck(iridium):
    env = DebrisTourEnv(catalog=iridium, objects=6, model="min-time", seed=2)
    rng = np.random.default_rng(1)
    ends = set()
    for _ in range(4):
        visited, _, last = run_random_episode(env, rng, None)
        assert len(set(visited)) == len(visited)
        ends.add("stuck" if last["stuck"] else "complete")
        if last["stuck"]:
            assert len(visited) < 6
        else:
            assert len(visited) == 6
    assert ends


def test_same_seed_same_episodes():
    def trajectory(seed):
        env = DebrisTourEnv(objects=6)
        rng = np.random.default_rng(7)
        out = []
        for e in range(3):
            obs, info = env.reset(seed=seed) if e == 0 else env.reset()
            out.append((obs.tobytes(), info["norad"].tolist()))
            done = False
            while not done:
                a = int(rng.choice(np.flatnonzero(env.action_masks())))
                obs, r, done, _, info = env.step(a)
                out.append((obs.tobytes(), r, info["leg"]["dv_km_s"]))
        return out

    assert trajectory(11) == trajectory(11)
    assert trajectory(11) != trajectory(12)
    # The constructor's seed is the same as reset(seed=…).
    a, _ = DebrisTourEnv(objects=6, seed=11).reset()
    b, _ = DebrisTourEnv(objects=6).reset(seed=11)
    assert np.array_equal(a, b)


def test_fixed_scenario_replays(scenarios):
    env = DebrisTourEnv(scenario=scenarios[0])
    _, info = env.reset(seed=0)
    assert info["norad"].tolist() == scenarios[0].norad.tolist()
    p = k.plan(scenarios[0], "greedy")
    index = {n: i for i, n in enumerate(info["norad"].tolist())}
    total = 0.0
    for norad in p.sequence:
        _, r, done, _, step_info = env.step(index[norad])
        assert step_info["leg"]["to"] == norad
        total += r
    assert done
    # The episode flies the greedy plan's legs: its last arrival is the plan's TTR.
    assert step_info["leg"]["arrive_s"] == pytest.approx(p.ttr_s, rel=1e-12)


def test_masked_and_bad_actions_raise():
    env = DebrisTourEnv(objects=5, seed=0)
    env.reset()
    env.step(0)
    with pytest.raises(ValueError, match="masked"):
        env.step(0)
    with pytest.raises(ValueError, match="out of range"):
        env.step(5)


def test_vector_env_matches_single_envs():
    num = 4
    venv = DebrisTourVecEnv(num_envs=num, objects=5, seed=20)
    singles = [DebrisTourEnv(objects=5, seed=20 + i) for i in range(num)]
    obs, info = venv.reset()
    for i, e in enumerate(singles):
        o, _ = e.reset()
        assert np.array_equal(obs[i], o)
    rng = np.random.default_rng(3)
    finished = 0
    for _ in range(12):
        masks = venv.action_masks()
        actions = np.array([int(rng.choice(np.flatnonzero(m))) for m in masks])
        obs, rew, term, trunc, info = venv.step(actions)
        assert not trunc.any()
        for i, e in enumerate(singles):
            o, r, d, _, _ = e.step(int(actions[i]))
            assert r == rew[i] and d == term[i]
            if d:
                finished += 1
                assert np.array_equal(info["final_obs"][i], o)
                o, _ = e.reset()
            assert np.array_equal(obs[i], o)
            assert np.array_equal(venv.action_masks()[i], e.action_masks())
    assert finished >= num  # 12 steps of 5-object episodes: each env finished at least twice


def test_vector_env_through_make_vec():
    envs = gymnasium.make_vec("kessler_adr/DebrisTour-v0", num_envs=3, vectorization_mode="vector_entry_point", objects=4)
    obs, _ = envs.reset(seed=1)
    assert obs.shape == (3, 4 * 14 + 3)
    assert envs.action_masks().shape == (3, 4)


def test_the_campaign_environment_flies_by_the_campaign_rules(iridium):
    # The campaign sibling of the tour environment (one problem model): registered, masks
    # that only allow what fits the budget and the horizon, rewards that count the visits,
    # stops that score_campaign accepts with the same legs, seeds that replay an episode.
    import json

    from kessler_adr.gym import CAMPAIGN_ENV_ID, DebrisCampaignEnv

    env = gymnasium.make(CAMPAIGN_ENV_ID, catalog=iridium, objects=10, horizon_s=2 * 86400.0)
    assert env.action_space == gymnasium.spaces.Discrete(10)
    env.close()
    d = json.loads(k.Scenario.sample(iridium, split="eval", count=1, objects=10, seed=4, model="phasing")[0].to_json())
    d["mission"] = {"objective": "max-visits", "dv_budget_km_s": 2.0, "horizon_s": 2 * 86400}
    sc = k.Scenario.from_json(json.dumps(d), "campaign")

    def episode(seed: int):
        env = DebrisCampaignEnv(scenario=sc)
        obs, info = env.reset(seed=seed)
        assert env.observation_space.contains(obs) and info["norad"].shape == (10,)
        rng = np.random.default_rng(seed)
        total, legs, done, mask = 0.0, [], False, info["action_mask"]
        while mask.any() and not done:
            if (~mask).any():
                with pytest.raises(ValueError, match="masked"):
                    env.step(int(np.flatnonzero(~mask)[0]))
            obs, reward, done, truncated, info = env.step(int(rng.choice(np.flatnonzero(mask))))
            assert reward == 1.0 and not truncated and env.observation_space.contains(obs)
            total += reward
            legs += info["legs"]
            mask = env.action_masks()
        return env, total, legs, obs

    env, total, legs, obs = episode(3)
    assert total >= 1 and len(legs) == total
    scored = k.score_campaign(sc, env.stops())
    assert scored["legs"] == legs and scored["visits"] == total
    assert scored["total_dv_km_s"] <= 2.0 and scored["end_s"] <= 2 * 86400.0
    _, total2, legs2, obs2 = episode(3)
    assert (total2, legs2) == (total, legs) and np.array_equal(obs2, obs)
    sampled = DebrisCampaignEnv(catalog=iridium, split="eval", objects=10, horizon_s=86400.0, seed=5)
    a = sampled.reset(seed=5)[1]["norad"]
    assert np.array_equal(a, sampled.reset(seed=5)[1]["norad"])
    with pytest.raises(ValueError, match="visits every object"):
        DebrisCampaignEnv(scenario=k.Scenario.sample(iridium, split="eval", count=1, objects=4, seed=1)[0])


def test_a_catalogue_path_is_taken_wherever_a_catalogue_is():
    """gymnasium's keyword arguments and subprocess vector environments pass plain values."""
    import pathlib

    from conftest import IRIDIUM_2021

    for catalog in (str(IRIDIUM_2021), pathlib.Path(IRIDIUM_2021)):
        env = DebrisTourEnv(catalog=catalog, objects=5, seed=3)
        obs, info = env.reset(seed=3)
        assert obs.shape == env.observation_space.shape
        made = gymnasium.make("kessler_adr/DebrisTour-v0", catalog=catalog, objects=5)
        made.reset(seed=3)
        vec = DebrisTourVecEnv(num_envs=2, catalog=catalog, objects=4, seed=1)
        vec.reset(seed=1)
    # The same episodes as from the loaded catalogue.
    a = DebrisTourEnv(catalog=str(IRIDIUM_2021), objects=5, seed=3).reset(seed=3)[0]
    b = DebrisTourEnv(catalog=k.Catalog.load(IRIDIUM_2021), objects=5, seed=3).reset(seed=3)[0]
    assert np.array_equal(a, b)
    with pytest.raises(FileNotFoundError):
        DebrisTourEnv(catalog="/no/such/file.tle")


def test_the_package_namespace_is_its_api():
    names = set(dir(k))
    for private in ("np", "json", "os", "tempfile", "warnings", "Any", "Callable", "dataclass", "annotations"):
        assert private not in names, private
    assert set(k.__all__) <= names


def test_scenarios_sample_from_a_catalogue_path():
    from conftest import IRIDIUM_2021

    by_path = k.Scenario.sample(str(IRIDIUM_2021), split="eval", count=2, objects=5, seed=4)
    loaded = k.Scenario.sample(k.Catalog.load(IRIDIUM_2021), split="eval", count=2, objects=5, seed=4)
    assert [s.to_json() for s in by_path] == [s.to_json() for s in loaded]


def test_a_catalogue_of_the_wrong_type_says_what_is_taken():
    import kessler_adr.gym as g

    with pytest.raises(TypeError, match="path of a catalogue file"):
        DebrisTourEnv(catalog=42)
    for private in ("np", "json", "os", "Any", "annotations", "gymnasium", "spaces"):
        assert private not in dir(g), private
