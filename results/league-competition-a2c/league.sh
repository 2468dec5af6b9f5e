#!/usr/bin/env bash
# The steps that a league with A2C generations after the competition clone shares, from the repository root:
#     bash results/league-competition-a2c/league.sh PLAN HERE WORK CLONE
# runs (or resumes) the league of PLAN in WORK and writes into HERE its status, report, BC metrics, every
# member's gauntlet games, its learning curve (curve.txt, chunks.txt) and same-start.txt, the check that its
# BC member, the A2C learners' start, is the clone plan's (CLONE: that plan's run folder).
set -euo pipefail
plan=$1
here=$2
work=$3
clone=$4
py=${PYTHON:-python}
a2c=results/league-competition-a2c

$py -m beclone league run "$plan" --dir "$work"
$py -m beclone league status "$work" > "$here/status.txt"
$py -m beclone league report "$work"
cp "$work/report/report.md" "$here/report.md"
cp "$work/bc/metrics.csv" "$here/bc-metrics.csv"
mkdir -p "$here/gauntlets"
for f in "$work"/games/*/results.jsonl; do cp "$f" "$here/gauntlets/$(basename "$(dirname "$f")").jsonl"; done

# the learning curve: training games per generation and every member's gauntlet; the chunks one by one
$py "$a2c/curve.py" "$work" > "$here/curve.txt"
$py "$a2c/curve.py" "$work" --chunks > "$here/chunks.txt"

# the A2C learners' start is the clone plan's BC member: the same demonstrations, weights and gauntlet games
{ echo "# python results/league-competition-clone/same.py CLONE WORK"; $py results/league-competition-clone/same.py "$clone" "$work"; } > "$here/same-start.txt"
