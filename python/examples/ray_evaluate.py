"""Fan an evaluation out over a Ray cluster: one Ray task per scenario, each planning it with
every planner through kessler_adr, the rows gathered into one CSV.

    pip install ./python "ray>=2.9" pandas
    python python/examples/ray_evaluate.py --count 100 --planners greedy,ga,beam[width=32] --out ray-results.csv
    python python/examples/ray_evaluate.py --scenarios DIR ...      # a folder of `kessler scenario sample`
    python python/examples/ray_evaluate.py --address auto ...        # join a running cluster

Scenarios and catalogues pickle, so they travel to the workers as task arguments; each task
releases the GIL while Rust plans, and Rust's own thread pool is limited to the CPUs Ray gives
the task. `--check` re-runs the same grid with `kessler_adr.evaluate` in this process and
verifies that every tour and time to rendezvous agree (the `exec_s` timings differ, as they do
between any two runs). For journaled, resumable runs on a batch scheduler, use
`kessler evaluate --shard K/N` and `kessler merge` instead (docs/cluster.md).
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
import time

import ray

import kessler_adr as k


@ray.remote(num_cpus=1)
def plan_scenario(name: str, scenario: k.Scenario, planners: list[str], seed: int) -> list[dict]:
    rows = []
    for spec in planners:
        try:
            p = k.plan(scenario, spec, seed=seed)
        except (ValueError, RuntimeError) as e:  # a planner without a plan: a row saying why
            rows.append({"scenario": name, "planner": spec, "error": str(e)})
            continue
        rows.append(
            {
                "scenario": name,
                "planner": spec,
                "objects": len(scenario),
                "ttr_s": p.ttr_s,
                "total_dv_km_s": p.total_dv_km_s,
                "exec_s": p.exec_s,
                "sequence": " ".join(map(str, p.sequence)),
                "error": "",
            }
        )
    return rows


def split_planners(text: str) -> list[str]:
    """`greedy,beam[width=32;x=1],ga` → its planner strings (commas inside [...] kept)."""
    out, depth, cur = [], 0, ""
    for ch in text:
        depth += ch == "["
        depth -= ch == "]"
        if ch == "," and depth == 0:
            out.append(cur.strip())
            cur = ""
        else:
            cur += ch
    if cur.strip():
        out.append(cur.strip())
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenarios", help="folder of scenario JSON files (default: sample from the built-in cloud)")
    ap.add_argument("--count", type=int, default=20, help="scenarios to sample")
    ap.add_argument("--objects", type=int, default=10)
    ap.add_argument("--seed", type=int, default=1, help="sampling seed")
    ap.add_argument("--planner-seed", type=int, default=0)
    ap.add_argument("--planners", default="greedy,ga,beam[width=32]")
    ap.add_argument("--out", default="ray-results.csv")
    ap.add_argument("--force", action="store_true", help="replace an existing --out")
    ap.add_argument("--address", default=None, help="Ray cluster address (default: a local Ray)")
    ap.add_argument("--num-cpus", type=int, default=None, help="CPUs of the local Ray")
    ap.add_argument("--check", action="store_true", help="verify against kessler_adr.evaluate in-process")
    args = ap.parse_args()

    if os.path.exists(args.out) and not args.force:
        print(f"{args.out} exists: give --force to replace it", file=sys.stderr)
        return 1
    if args.scenarios:
        files = sorted(f for f in os.listdir(args.scenarios) if f.endswith(".json"))
        named = [(f[: -len(".json")], k.Scenario.load(os.path.join(args.scenarios, f))) for f in files]
    else:
        sampled = k.Scenario.sample(k.Catalog.builtin(), split="eval", count=args.count, objects=args.objects, seed=args.seed)
        named = [(f"scenario-{i:03}", s) for i, s in enumerate(sampled)]
    planners = split_planners(args.planners)

    ray.init(address=args.address, num_cpus=args.num_cpus)
    # One Rust thread per task (each task asks Ray for one CPU): Ray runs as many tasks at
    # once as the cluster has CPUs.
    t0 = time.perf_counter()
    futures = [
        plan_scenario.options(runtime_env={"env_vars": {"RAYON_NUM_THREADS": "1"}}).remote(name, s, planners, args.planner_seed)
        for name, s in named
    ]
    rows = [row for part in ray.get(futures) for row in part]
    wall_s = time.perf_counter() - t0
    print(f"{len(rows)} runs ({len(named)} scenarios × {len(planners)} planners) in {wall_s:.1f} s on Ray")

    tmp = args.out + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["scenario", "planner", "objects", "ttr_s", "total_dv_km_s", "exec_s", "sequence", "error"])
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, args.out)
    print(f"wrote {args.out}")

    if args.check:
        want = k.evaluate([s for _, s in named], planners, seed=args.planner_seed)
        names = {f"scenario-{i:03}": n for i, (n, _) in enumerate(named)}
        expected = {(names[r["scenario"]], r["planner"]): r for r in want}
        bad = 0
        for r in rows:
            e = expected.get((r["scenario"], r["planner"]))
            if r["error"] or e is None or e["sequence"] != r["sequence"] or e["ttr_s"] != r["ttr_s"]:
                bad += 1
                print(f"  differs: {r['scenario']} {r['planner']}: ray {r.get('ttr_s')} vs evaluate {e and e['ttr_s']}")
        print(f"check: {len(rows) - bad} of {len(rows)} runs agree with kessler_adr.evaluate")
        return 1 if bad else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
