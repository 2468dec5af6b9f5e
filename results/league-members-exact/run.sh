#!/usr/bin/env bash
# Every BC and A2C member of a finished competition-money league, evaluated from the maps' exact
# starts (no opening), greedy, 6 games per bot and map, seats swapped.
# Usage: bash results/league-members-exact/run.sh LEAGUE_DIR   (from the repository root)
set -euo pipefail
league=${1:?usage: run.sh LEAGUE_DIR}
here=results/league-members-exact
agents=$(mktemp -d)
for m in bc bc-d1 bc-d2 bc-d3 main-g1 main-g2; do
    python -m beclone league export "$league" --name "M-$m" --commit 180c917 --member "$m" --out "$agents"
    python benchmarks/agent.py "M-$m" --root "$agents" --games 6 --workers 2 --modes greedy --opening 0 \
        --unseen-maps none --records "$here/$m-games.jsonl" --out "$here/$m.txt"
done
