#!/usr/bin/env python3
"""Tables and Pareto figures for docs/guided-search.md from `kessler evaluate` results
(standard library only).

    python3 scripts/guided_tables.py OUT_DIR [REFERENCE_DIR ...] [--svg FILE] [--title TEXT]

For every planner in OUT_DIR/results.csv: mean TTR, the mean paired difference to greedy in
percent of greedy's mean with its 95 % confidence interval (Student t), wins/losses against
greedy, the mean gap to the best known tour, the mean execution time and its ratio to
greedy's and to beam's (both from OUT_DIR, the same run). The best known tour of a scenario is
the best TTR of any planner in OUT_DIR or in a REFERENCE_DIR (an earlier evaluation of the same
scenarios, e.g. with `exact`); a reference scenario is used only if it visits the same objects.
With --svg, a Pareto figure: mean plan time (log axis) against mean gap, one point per planner.
"""

import csv
import math
import os
import statistics
import sys
from collections import defaultdict

from ppo_tables import t_quantile_975  # the same Student t quantile as docs/ppo.md's tables

LEARNED = ("ppo",)


def read(folder):
    path = f"{folder}/results.csv"
    if not os.path.exists(path):
        path = f"{folder}/results.partial.csv"
    ttr, exe, objs, order = defaultdict(dict), defaultdict(dict), {}, []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            if not row["ttr_s"]:
                continue
            p, s = row["planner"], row["scenario"]
            if p not in order:
                order.append(p)
            ttr[p][s] = float(row["ttr_s"])
            exe[p][s] = float(row["exec_s"])
            objs[s] = frozenset(row["sequence"].split())
    return ttr, exe, objs, order


def svg(points, path, title, ylabel="mean gap to best known [%]"):
    """points: (label, time_s, y, learned); y from min(0, lowest) to the highest, in steps of 5."""
    w, h, l, r, t, b = 720, 440, 70, 230, 40, 50
    xs = [math.log10(p[1]) for p in points]
    x0, x1 = math.floor(min(xs)), math.ceil(max(xs))
    if x1 == x0:
        x1 += 1
    y1 = max(5.0, math.ceil(max(p[2] for p in points) / 5) * 5)
    y0 = min(0.0, math.floor(min(p[2] for p in points) / 5) * 5)
    fx = lambda x: l + (math.log10(x) - x0) / (x1 - x0) * (w - l - r)
    fy = lambda y: t + (1 - (y - y0) / (y1 - y0)) * (h - t - b)
    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">',
        f'<rect width="{w}" height="{h}" fill="white"/>',
        f'<text x="{l}" y="22" font-size="14">{title}</text>',
        f'<line x1="{l}" y1="{h-b}" x2="{w-r}" y2="{h-b}" stroke="black"/>',
        f'<line x1="{l}" y1="{t}" x2="{l}" y2="{h-b}" stroke="black"/>',
        f'<text x="{(l+w-r)/2}" y="{h-12}" text-anchor="middle">mean plan time [s] (log)</text>',
        f'<text x="16" y="{(t+h-b)/2}" transform="rotate(-90 16 {(t+h-b)/2})" text-anchor="middle">{ylabel}</text>',
    ]
    for e in range(x0, x1 + 1):
        x = l + (e - x0) / (x1 - x0) * (w - l - r)
        out.append(f'<line x1="{x}" y1="{h-b}" x2="{x}" y2="{h-b+5}" stroke="black"/>')
        out.append(f'<text x="{x}" y="{h-b+18}" text-anchor="middle">1e{e}</text>')
    for k in range(int(y0), int(y1) + 1, 5):
        y = fy(k)
        out.append(f'<line x1="{l-5}" y1="{y}" x2="{l}" y2="{y}" stroke="black"/>')
        out.append(f'<text x="{l-8}" y="{y+4}" text-anchor="end">{k}</text>')
        out.append(f'<line x1="{l}" y1="{y}" x2="{w-r}" y2="{y}" stroke="#eee"/>')
    for label, time_s, gap, learned in points:
        colour = "#c0392b" if learned else "#2c3e50"
        x, y = fx(time_s), fy(gap)
        out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="4" fill="{colour}"/>')
        out.append(f'<text x="{x+7:.1f}" y="{y+4:.1f}" fill="{colour}">{label}</text>')
    out.append(f'<text x="{w-r+10}" y="{t+10}" fill="#c0392b">● learned (ppo…)</text>')
    out.append(f'<text x="{w-r+10}" y="{t+28}" fill="#2c3e50">● plain search</text>')
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def figure_args(argv):
    """The positional arguments, and the values of --svg FILE and --title TEXT (None, "")."""
    args = list(argv)
    svg_path, title = None, ""
    if "--svg" in args:
        i = args.index("--svg")
        svg_path = args[i + 1]
        del args[i : i + 2]
    if "--title" in args:
        i = args.index("--title")
        title = args[i + 1]
        del args[i : i + 2]
    return args, svg_path, title


def main():
    args, svg_path, title = figure_args(sys.argv[1:])
    out, refs = args[0], args[1:]
    ttr, exe, objs, order = read(out)
    scenarios = sorted({s for p in ttr for s in ttr[p]})
    scenarios = [s for s in scenarios if all(s in ttr[p] for p in ttr)]
    best = {s: min(ttr[p][s] for p in ttr) for s in scenarios}
    used = defaultdict(int)
    for ref in refs:
        rt, _, robjs, _ = read(ref)
        for s in scenarios:
            if robjs.get(s) == objs[s]:
                for p in rt:
                    if s in rt[p] and rt[p][s] < best[s]:
                        best[s] = rt[p][s]
                used[ref] += 1
    base = "greedy"
    base_mean = statistics.mean(ttr[base][s] for s in scenarios)
    mean_exe = {p: statistics.mean(exe[p][s] for s in scenarios) for p in order}
    refs_text = "".join(f"; best known also from {r} ({used[r]} scenarios)" for r in refs)
    print(f"{len(scenarios)} scenarios{refs_text}\n")
    print("| planner | mean TTR [s] | vs greedy [%] (paired 95 % CI) | wins/losses | gap to best known [%] | mean execution [s] | time / greedy | time / beam |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    points = []
    for p in order:
        diffs = [ttr[p][s] - ttr[base][s] for s in scenarios]
        m = statistics.mean(diffs)
        gap = 100 * statistics.mean(ttr[p][s] / best[s] - 1 for s in scenarios)
        vs = ""
        if p != base and len(diffs) > 1:
            half = t_quantile_975(len(diffs) - 1) * statistics.stdev(diffs) / math.sqrt(len(diffs))
            vs = f"{100*m/base_mean:+.1f} [{100*(m-half)/base_mean:+.1f}, {100*(m+half)/base_mean:+.1f}]"
        wins = sum(d < -1e-9 for d in diffs)
        losses = sum(d > 1e-9 for d in diffs)
        wl = f"{wins}/{losses}" if p != base else ""
        tb = f"{mean_exe[p]/mean_exe['beam']:.2f}" if "beam" in mean_exe else ""
        print(
            f"| {p} | {statistics.mean(ttr[p][s] for s in scenarios):,.0f} | {vs} | {wl} | {gap:.1f} | "
            f"{mean_exe[p]:.4f} | {mean_exe[p]/mean_exe[base]:.2f} | {tb} |"
        )
        points.append((p, mean_exe[p], gap, p.startswith(LEARNED)))
    if svg_path:
        svg(points, svg_path, title)


if __name__ == "__main__":
    main()
