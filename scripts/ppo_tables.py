#!/usr/bin/env python3
"""Tables for docs/ppo.md from `kessler evaluate` results (standard library only).

    python3 scripts/ppo_tables.py OUT_DIR [BASELINE]

For every planner in OUT_DIR/results.csv: mean TTR, the mean paired difference to BASELINE
(default greedy) in percent of BASELINE's mean with its 95 % confidence interval (Student t
over the scenarios both planned), wins/losses against it, the mean gap to the best known tour
(the best TTR any planner in the file found for that scenario) and the mean execution time.
"""

import csv
import math
import statistics
import sys
from collections import defaultdict


def t_quantile_975(dof: int) -> float:
    """Two-sided 95 % Student t quantile (Cornish-Fisher expansion; < 1e-3 off for dof >= 5)."""
    z = 1.959963984540054
    v = float(dof)
    return (
        z
        + (z**3 + z) / (4 * v)
        + (5 * z**5 + 16 * z**3 + 3 * z) / (96 * v**2)
        + (3 * z**7 + 19 * z**5 + 17 * z**3 - 15 * z) / (384 * v**3)
    )


def main() -> None:
    out = sys.argv[1]
    base = sys.argv[2] if len(sys.argv) > 2 else "greedy"
    ttr = defaultdict(dict)
    exe = defaultdict(dict)
    order = []
    import os

    path = f"{out}/results.csv"
    partial = not os.path.exists(path)
    if partial:  # an evaluation still running or stopped: its journal
        path = f"{out}/results.partial.csv"
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            p = row["planner"]
            if p not in order:
                order.append(p)
            ttr[p][row["scenario"]] = float(row["ttr_s"])
            exe[p][row["scenario"]] = float(row["exec_s"])
    scenarios = sorted({s for p in ttr for s in ttr[p]})
    if partial:  # only the scenarios every planner has finished
        scenarios = [s for s in scenarios if all(s in ttr[p] for p in ttr)]
        for p in ttr:
            ttr[p] = {s: ttr[p][s] for s in scenarios}
            exe[p] = {s: exe[p][s] for s in scenarios}
    best = {s: min(ttr[p][s] for p in ttr if s in ttr[p]) for s in scenarios}
    base_mean = statistics.mean(ttr[base].values())
    done = " (journal of an unfinished run: the scenarios every planner finished)" if partial else ""
    print(f"{len(scenarios)} scenarios{done}; baseline {base}; best known = best of the planners below\n")
    print(
        "| planner | mean TTR [s] | vs " + base + " [%] (paired 95 % CI) | wins/losses | gap to best known [%] | mean execution [s] |"
    )
    print("|---|---:|---:|---:|---:|---:|")
    for p in order:
        common = [s for s in scenarios if s in ttr[p] and s in ttr[base]]
        d = [ttr[p][s] - ttr[base][s] for s in common]
        mean_d = statistics.mean(d)
        if len(d) > 1 and p != base:
            half = t_quantile_975(len(d) - 1) * statistics.stdev(d) / math.sqrt(len(d))
            ci = f"{100 * mean_d / base_mean:+.1f} [{100 * (mean_d - half) / base_mean:+.1f}, {100 * (mean_d + half) / base_mean:+.1f}]"
            wl = f"{sum(x < -1e-6 for x in d)}/{sum(x > 1e-6 for x in d)}"
        else:
            ci, wl = "", ""
        gap = statistics.mean(100 * (ttr[p][s] / best[s] - 1) for s in ttr[p])
        missing = len(scenarios) - len(ttr[p])
        note = f" ({missing} without a plan)" if missing else ""
        print(
            f"| {p}{note} | {statistics.mean(ttr[p].values()):,.0f} | {ci} | {wl} | {gap:.1f} | {statistics.mean(exe[p].values()):.3f} |"
        )


if __name__ == "__main__":
    main()
