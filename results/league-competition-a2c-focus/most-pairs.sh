#!/usr/bin/env bash
# The goal's test (366 games from the exact starts, greedy) of main-g3, the league's member with the most
# pairs won in every game of its gauntlet (28 of 33, curve.txt), after the league of run.sh:
#     bash results/league-competition-a2c-focus/most-pairs.sh [WORK]
# WORK is run.sh's (default runs/league/competition-a2c-focus); writes gauntlet-exact-most*/ and
# goal-most.txt here.
set -euo pipefail
here=results/league-competition-a2c-focus
work=${1:-runs/league/competition-a2c-focus}
py=${PYTHON:-python}
$py results/league-competition-a2c/make.py --out "$here" most="$work/snapshots/main-g3.pt"
for g in gauntlet-exact-most gauntlet-exact-20-most; do
    rm -rf "${work:?}/$g"  # played afresh: goal.py reads every game of a results file
    $py -m beclone tournament run "$here/$g.toml" --workers 2 --out "$work/$g" --quiet >&2
    mkdir -p "$here/$g" && cp "$work/$g/results.jsonl" "$work/$g/report.md" "$here/$g/"
done
$py results/clone-fit-exact/goal.py "$here/gauntlet-exact-most" "$here/gauntlet-exact-20-most" main-g3 > "$here/goal-most.txt"
