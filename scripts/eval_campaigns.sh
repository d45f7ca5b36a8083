#!/usr/bin/env bash
# The campaign study of docs/campaigns.md ("Learned and plain planners"): 60 campaigns of 50
# candidates (30 from the real Iridium 33 file, 30 from Cosmos 2251, 2021-10-02; 3 km/s, 7 days,
# `phasing`), every planner one campaign at a time (`--sequential`: times are one plan with the
# whole machine). About 15 minutes on 2 cores. Resumable: rerun the same command.
#
#     cargo build --release && scripts/eval_campaigns.sh OUT
#     python3 scripts/campaign_tables.py OUT/eval --svg pareto.svg
# The run of record is kept in docs/campaigns/eval-guided/.
set -euo pipefail
out=${1:?usage: scripts/eval_campaigns.sh OUT}
kessler=${KESSLER:-target/release/kessler}
"$kessler" reproduce --campaign --scenarios 60 --objects 50 --planners greedy --out "$out/scenarios-run"
"$kessler" evaluate --scenarios "$out/scenarios-run/scenarios" --sequential --out "$out/eval" --planners \
'greedy,beam,beam[width=32],mcts,ppo,ppo[guide=plane],ppo[decode=greedy],ppo-search,ppo-search[guide=plane],ppo-search[guide=bound],ppo-search[width=14;expand=14],ppo-search[width=64;expand=128]'
