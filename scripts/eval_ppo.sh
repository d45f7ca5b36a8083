#!/usr/bin/env bash
# The evaluation sets of docs/ppo.md: every planner on the same scenarios, the shipped
# policies (`ppo` = pointer, `ppo[policy=seed-mlp]`) with each decode mode. Resumable: run it
# again after an interruption and every evaluation continues from its journal.
#   scripts/eval_ppo.sh OUT_DIR   (kessler on PATH or target/release/kessler)
set -euo pipefail
OUT=${1:?usage: scripts/eval_ppo.sh OUT_DIR}
K=${KESSLER:-target/release/kessler}
D=testdata/data
POLICY_MODES="ppo,ppo[decode=sample],ppo[decode=beam],ppo[decode=sample;polish=true]"
P10="greedy,ga,beam,beam[width=64],exact[time_limit_s=10],local,ppo[policy=seed-mlp],$POLICY_MODES"
P10_FAST="greedy,ga,beam,beam[width=64],exact[time_limit_s=2],local,ppo[policy=seed-mlp],$POLICY_MODES"
# seed-mlp plans 10-object scenarios only. At 50 objects GA and local get a 10 s limit and
# beam[width=64] is left out (about 30 s a plan), so that the set runs in minutes.
P20="greedy,ga,beam,beam[width=64],exact[time_limit_s=10],local,$POLICY_MODES"
P50="greedy,ga[time_limit_s=10],beam,exact[time_limit_s=10],local[time_limit_s=10],$POLICY_MODES"
ev() { # name catalog count objects planners
  local cat=()
  [ "$2" != built-in ] && cat=(--catalog "$2")
  $K evaluate "${cat[@]}" --count "$3" --objects "$4" --planners "$5" --out "$OUT/$1"
}
ev iridium33-2021-10-02-10obj "$D/iridium-33-debris-2021-10-02.tle" 100 10 "$P10"
ev builtin-10obj built-in 100 10 "$P10_FAST"
ev iridium33-2025-02-15-10obj "$D/iridium-33-debris-2025-02-15.tle" 30 10 "$P10_FAST"
ev cosmos2251-2021-10-02-10obj "$D/cosmos-2251-debris-2021-10-02.tle" 30 10 "$P10_FAST"
ev iridium33-2021-10-02-50obj "$D/iridium-33-debris-2021-10-02.tle" 10 50 "$P50"
ev iridium33-2021-10-02-20obj "$D/iridium-33-debris-2021-10-02.tle" 50 20 "$P20"
