"""Train sb3-contrib's MaskablePPO on kessler's debris-tour environment, then compare the
policy with kessler's greedy planner on held-out scenarios.

    pip install ./python "sb3-contrib>=2.3"     # torch comes with it
    python python/examples/sb3_maskable_ppo.py --steps 100000 --envs 8

Not run in CI (torch is large). It prints the training throughput (env steps per second of
wall time, rollouts and updates included), the figure docs/python.md compares with
`kessler train` on the same machine.
"""

from __future__ import annotations

import argparse
import statistics
import time

from sb3_contrib import MaskablePPO
from stable_baselines3.common.env_util import make_vec_env

import kessler_adr as k
from kessler_adr.gym import DebrisTourEnv


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=100_000, help="environment steps to train")
    ap.add_argument("--envs", type=int, default=8, help="parallel environments (DummyVecEnv)")
    ap.add_argument("--objects", type=int, default=10, help="debris per episode")
    ap.add_argument("--model", default="paper", help="transfer model: paper or min-time")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--eval-scenarios", type=int, default=20, help="held-out scenarios to compare on")
    ap.add_argument("--save", default=None, help="where to save the SB3 model (.zip)")
    args = ap.parse_args()

    catalog = k.Catalog.builtin()
    # Training episodes come from the train split; each env its own seed (seed + rank).
    env = make_vec_env(
        DebrisTourEnv,
        n_envs=args.envs,
        seed=args.seed,
        env_kwargs=dict(catalog=catalog, split="train", objects=args.objects, model=args.model),
    )
    # SB3's PPO defaults, with n_steps sized so that one rollout is 2048 steps in all.
    model = MaskablePPO(
        "MlpPolicy",
        env,
        n_steps=max(2048 // args.envs, 16),
        batch_size=64,
        seed=args.seed,
        verbose=0,
        device="cpu",
    )
    t0 = time.perf_counter()
    model.learn(total_timesteps=args.steps, progress_bar=False)
    wall_s = time.perf_counter() - t0
    print(f"trained {model.num_timesteps} steps in {wall_s:.1f} s: {model.num_timesteps / wall_s:.0f} steps/s")
    if args.save:
        model.save(args.save)

    # Held-out scenarios (the eval split): the policy decoded greedily vs kessler's greedy.
    scenarios = k.Scenario.sample(
        catalog, split="eval", count=args.eval_scenarios, objects=args.objects, seed=args.seed + 1, model=args.model
    )
    ratios = []
    for scenario in scenarios:
        replay = DebrisTourEnv(scenario=scenario, model=args.model)
        obs, info = replay.reset(seed=0)
        norad, sequence, done = info["norad"], [], False
        while not done:
            action, _ = model.predict(obs, action_masks=replay.action_masks(), deterministic=True)
            obs, _, done, truncated, info = replay.step(int(action))
            sequence.append(int(norad[int(action)]))
            done = done or truncated
        if info["stuck"]:
            print(f"  stuck after {len(sequence)} of {len(norad)} objects")
            continue
        ratios.append(k.score(scenario, sequence).ttr_s / k.plan(scenario, "greedy").ttr_s)
    if ratios:
        print(
            f"MaskablePPO / greedy time to rendezvous on {len(ratios)} eval scenarios: "
            f"mean {statistics.mean(ratios):.3f}, median {statistics.median(ratios):.3f} (below 1: better)"
        )


if __name__ == "__main__":
    main()
