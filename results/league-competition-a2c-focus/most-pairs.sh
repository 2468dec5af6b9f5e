#!/usr/bin/env bash
# The goal's test (366 games from the exact starts, greedy) of the league's learned member that wins the
# most pairs in every game of its gauntlet (curve.py --most-pairs; main-g3, 28 of 33, curve.txt), after
# the league of run.sh:
#     bash results/league-competition-a2c-focus/most-pairs.sh [WORK]
# WORK is run.sh's (default runs/league/competition-a2c-focus); writes gauntlet-exact-most*/ and
# goal-most.txt here.
set -euo pipefail
here=results/league-competition-a2c-focus
a2c=results/league-competition-a2c
work=${1:-runs/league/competition-a2c-focus}
py=${PYTHON:-python}
read -r name checkpoint < <($py "$a2c/curve.py" "$work" --most-pairs)
bash "$a2c/goal-test.sh" "$here" "$work" most "$checkpoint" "$name" > "$here/goal-most.txt"
