#!/usr/bin/env bash
# The evaluation sets of docs/guided-search.md: the learned guided planners (`ppo`,
# `ppo-search`), the hand-made guide in the same searches, the policy's own greedy decoding and
# the plain searches (beam, plain MCTS), on the same scenarios as docs/ppo.md's sets (eval split, seed 1).
# Resumable: run it again after an interruption and each evaluation continues from its journal.
#   scripts/eval_guided.sh OUT_DIR   (kessler on PATH or target/release/kessler)
set -euo pipefail
OUT=${1:?usage: scripts/eval_guided.sh OUT_DIR}
K=${KESSLER:-target/release/kessler}
D=testdata/data
GUIDED="ppo,ppo-search,ppo[guide=plane],ppo-search[guide=plane],ppo[decode=greedy]"
MCTS="mcts,mcts[rollout=random]"
ev() { # name catalog count objects planners
  local cat=()
  [ "$2" != built-in ] && cat=(--catalog "$2")
  $K evaluate "${cat[@]}" --count "$3" --objects "$4" --planners "$5" --out "$OUT/$1"
}
ev iridium33-2021-10-02-10obj "$D/iridium-33-debris-2021-10-02.tle" 100 10 "greedy,beam,beam[width=64],$MCTS,$GUIDED"
ev iridium33-2021-10-02-20obj "$D/iridium-33-debris-2021-10-02.tle" 50 20 "greedy,beam,beam[width=64],$MCTS,$GUIDED"
ev iridium33-2021-10-02-50obj "$D/iridium-33-debris-2021-10-02.tle" 20 50 "greedy,beam,$MCTS,$GUIDED"
ev cosmos2251-2021-10-02-10obj "$D/cosmos-2251-debris-2021-10-02.tle" 30 10 "greedy,beam,beam[width=64],$MCTS,$GUIDED"
ev iridium33-2025-02-15-10obj "$D/iridium-33-debris-2025-02-15.tle" 30 10 "greedy,beam,beam[width=64],$GUIDED"
ev builtin-10obj built-in 100 10 "greedy,beam,beam[width=64],$GUIDED"
