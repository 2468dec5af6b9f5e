#!/usr/bin/env bash
# The six members of a competition-money league as one policy (results/ensemble/ensemble.py), and its BC
# member alone as the baseline, in gauntlets, from the repository root:
#     bash results/ensemble/run.sh [WORK]
# The checkpoints here are the league's (LEAGUE/bc/final.pt, LEAGUE/bc-dagger-K/bc/final.pt,
# LEAGUE/snapshots/main-gK.pt of `beclone league run tournaments/league-competition-money.toml`, code 180c917).
#   gauntlet-exact.toml     from the maps' exact starts, 6 games per bot and map (as results/dagger-exact/)
#   gauntlet-exact-20.toml  from the exact starts, 20 games per map against the bots that draw random
#                           numbers (RandomBiased, CoacAI, Mayari, NaiveMCTS), the goal's count
#   gauntlet-exact-20-bc.toml  the same for the league's BC member alone (bc.pt), the baseline
#   gauntlet-opened.toml    20 cycles of seeded random opening, 4 games per bot and map
#                           (as results/bc-clone-gap/gauntlet-template.toml, same seeds)
#   gauntlet-opened-s1.toml, gauntlet-opened-s1-bc.toml  the same with seed 1 (other openings), for the
#                           ensemble and for the BC member alone
set -euo pipefail
here=results/ensemble
work=${1:-runs/ensemble}
py=${PYTHON:-python}
for g in exact opened exact-20 exact-20-bc opened-s1 opened-s1-bc; do
    $py -m beclone tournament run "$here/gauntlet-$g.toml" --workers 2 --out "$work/g-$g" --quiet
    mkdir -p "$here/g-$g" && cp "$work/g-$g/results.jsonl" "$work/g-$g/report.md" "$here/g-$g/"
done
$py results/dagger-exact/pairs.py "$here"/g-exact "$here"/g-opened "$here"/g-exact-20 "$here"/g-exact-20-bc \
    "$here"/g-opened-s1 "$here"/g-opened-s1-bc > "$here/pairs.txt"
