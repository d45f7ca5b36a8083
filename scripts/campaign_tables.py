#!/usr/bin/env python3
"""Tables and the Pareto figure for docs/campaigns.md from a `kessler evaluate` of campaigns
(standard library only).

    python3 scripts/campaign_tables.py OUT_DIR [--svg FILE] [--title TEXT]

For every planner in OUT_DIR/results.csv: mean visits (the weight, for max-weight), the mean
paired gain over greedy in percent of greedy's mean with its 95 % confidence interval
(Student t), wins/losses against greedy, the mean Δv and last arrival, the mean execution time
and its ratio to greedy's and to beam's (both from OUT_DIR, the same run). With --svg, a Pareto
figure: mean plan time (log axis) against the gain over greedy, one point per planner.
"""

import csv
import math
import os
import statistics
import sys
from collections import defaultdict

from guided_tables import figure_args, svg
from ppo_tables import t_quantile_975

LEARNED = ("ppo",)


def read(folder):
    path = f"{folder}/results.csv"
    if not os.path.exists(path):
        path = f"{folder}/results.partial.csv"
    weight, exe, dv, end = (defaultdict(dict) for _ in range(4))
    order = []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            if not row["weight"]:
                continue
            p, s = row["planner"], row["scenario"]
            if p not in order:
                order.append(p)
            weight[p][s] = float(row["weight"])
            exe[p][s] = float(row["exec_s"])
            dv[p][s] = float(row["total_dv_km_s"])
            end[p][s] = float(row["end_s"])
    return weight, exe, dv, end, order


def gain_row(weight, p, scenarios, base="greedy"):
    diffs = [weight[p][s] - weight[base][s] for s in scenarios]
    base_mean = statistics.mean(weight[base][s] for s in scenarios)
    m = statistics.mean(diffs)
    if p == base or len(diffs) < 2:
        return 0.0, ""
    half = t_quantile_975(len(diffs) - 1) * statistics.stdev(diffs) / math.sqrt(len(diffs))
    return 100 * m / base_mean, (
        f"{100*m/base_mean:+.1f} [{100*(m-half)/base_mean:+.1f}, {100*(m+half)/base_mean:+.1f}]"
    )


def main():
    args, svg_path, title = figure_args(sys.argv[1:])
    out = args[0]
    weight, exe, dv, end, order = read(out)
    scenarios = sorted({s for p in weight for s in weight[p]})
    scenarios = [s for s in scenarios if all(s in weight[p] for p in weight)]
    mean_exe = {p: statistics.mean(exe[p][s] for s in scenarios) for p in order}
    print(f"{len(scenarios)} campaigns\n")
    print("| planner | visits (mean) | vs greedy [%] (paired 95 % CI) | wins/losses | Δv [km/s] | last arrival [d] | mean execution [s] | time / greedy | time / beam |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    points = []
    for p in order:
        gain, text = gain_row(weight, p, scenarios)
        diffs = [weight[p][s] - weight["greedy"][s] for s in scenarios]
        wl = f"{sum(d > 1e-9 for d in diffs)}/{sum(d < -1e-9 for d in diffs)}" if p != "greedy" else ""
        tb = f"{mean_exe[p]/mean_exe['beam']:.2f}" if "beam" in mean_exe else ""
        print(
            f"| {p} | {statistics.mean(weight[p][s] for s in scenarios):.2f} | {text} | {wl} | "
            f"{statistics.mean(dv[p][s] for s in scenarios):.2f} | "
            f"{statistics.mean(end[p][s] for s in scenarios)/86400:.2f} | "
            f"{mean_exe[p]:.3f} | {mean_exe[p]/mean_exe['greedy']:.2f} | {tb} |"
        )
        points.append((p, mean_exe[p], gain, p.startswith(LEARNED)))
    if svg_path:
        svg(points, svg_path, title, ylabel="visits over greedy [%]")


if __name__ == "__main__":
    main()
