"""Environment throughput: steps/s of DebrisTourEnv (one env, stepped from Python) against
DebrisTourVecEnv (num_envs envs stepped together in Rust), random masked actions.

    python python/examples/bench_env.py [--steps 20000] [--objects 10] [--model paper]

The figures in docs/python.md come from this script.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import kessler_adr as k
from kessler_adr.gym import DebrisTourEnv, DebrisTourVecEnv


def pick(rng: np.random.Generator, mask: np.ndarray) -> int:
    return int(rng.choice(np.flatnonzero(mask)))


def bench_single(catalog, steps: int, objects: int, model: str) -> float:
    env = DebrisTourEnv(catalog=catalog, objects=objects, model=model, seed=0)
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, done, truncated, _ = env.step(pick(rng, env.action_masks()))
        if done or truncated:
            env.reset()
    return steps / (time.perf_counter() - t0)


def bench_vec(catalog, steps: int, objects: int, model: str, num_envs: int) -> float:
    envs = DebrisTourVecEnv(num_envs=num_envs, catalog=catalog, objects=objects, model=model, seed=0)
    rng = np.random.default_rng(0)
    envs.reset(seed=0)
    t0 = time.perf_counter()
    rounds = max(steps // num_envs, 1)
    for _ in range(rounds):
        masks = envs.action_masks()
        envs.step(np.array([pick(rng, m) for m in masks]))
    return rounds * num_envs / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=20_000)
    ap.add_argument("--objects", type=int, default=10)
    ap.add_argument("--model", default="paper")
    args = ap.parse_args()
    catalog = k.Catalog.builtin()
    single = bench_single(catalog, args.steps, args.objects, args.model)
    print(f"DebrisTourEnv               {single:9.0f} steps/s")
    for n in (1, 8, 16, 64):
        vec = bench_vec(catalog, args.steps, args.objects, args.model, n)
        print(f"DebrisTourVecEnv num_envs={n:<3} {vec:9.0f} steps/s  ({vec / single:.2f}×)")


if __name__ == "__main__":
    main()
