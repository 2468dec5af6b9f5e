#!/usr/bin/env bash
# The goal's test of one league member, from the repository root:
#     bash results/league-competition-a2c/goal-test.sh HERE WORK LABEL CHECKPOINT NAME
# Writes HERE/gauntlet-exact-LABEL.toml and HERE/gauntlet-exact-20-LABEL.toml (make.py: 366 games from the
# maps' exact starts, the member greedy), plays them afresh in WORK, copies their games and reports into
# HERE, and prints the goal's verdict for NAME (results/clone-fit-exact/goal.py); the tournaments' own
# output goes to stderr.
set -euo pipefail
here=$1
work=$2
label=$3
checkpoint=$4
name=$5
py=${PYTHON:-python}
$py results/league-competition-a2c/make.py --out "$here" "$label=$checkpoint" >&2
for g in "gauntlet-exact-$label" "gauntlet-exact-20-$label"; do
    rm -rf "${work:?}/$g"  # played afresh: goal.py reads every game of a results file
    $py -m beclone tournament run "$here/$g.toml" --workers 2 --out "$work/$g" --quiet >&2
    mkdir -p "$here/$g" && cp "$work/$g/results.jsonl" "$work/$g/report.md" "$here/$g/"
done
$py results/clone-fit-exact/goal.py "$here/gauntlet-exact-$label" "$here/gauntlet-exact-20-$label" "$name"
