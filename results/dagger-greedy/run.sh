#!/usr/bin/env bash
# Every figure of results/dagger-greedy/, from the repository root:
#     bash results/dagger-greedy/run.sh [WORK]
# WORK (default runs/dagger-greedy) gets the teacher's four datasets of results/clone-dart/, the round's
# games, the retrained network and the gauntlets' folders; the network, its metrics, the manifests and
# every gauntlet's games are copied here.
set -euo pipefail
here=results/dagger-greedy
work=${1:-runs/dagger-greedy}
py=${PYTHON:-python}
export PYTHON=$py
mkdir -p "$work" "$here/data"
# the teacher's clean games and its DART games, as results/clone-dart/run.sh records them
. results/clone-fit-exact/teacher.sh
dart=(--skip-prob 0.02 --keep-games won)
$py -m beclone demos --out "$work/dart-money" "${rec[@]}" --opponents $nine --games 2 --seed 100 "${dart[@]}"
$py -m beclone demos --out "$work/dart-winners" "${rec[@]}" --opponents CoacAI,Mayari --games 6 --seed 6000 "${dart[@]}"
# round 1, driven by dart-s1 of results/clone-dart/ (the network shipped as BeClone-competition)
bash "$here/round.sh" 1 results/clone-dart/dart-s1.pt "$work"
for part in pool winners; do
    for board in 8x8 9x8; do cp "$work/round-1/$part/$board/manifest.json" "$here/data/round-1-$part-$board.json"; done
done
cp "$work/r1/final.pt" "$here/r1.pt"
cp "$work/r1/metrics.csv" "$here/r1-metrics.csv"
bash "$here/gauntlet.sh" r1 "$here/r1.pt" "$work"
# the goal's verdict of the driver (its gauntlets of results/clone-dart/) and of the round's network
{
    $py results/clone-fit-exact/goal.py results/clone-dart/gauntlet-exact-dart-s1 results/clone-dart/gauntlet-exact-20-dart-s1 r0-dart-s1
    echo
    $py results/clone-fit-exact/goal.py "$here/gauntlet-exact-r1" "$here/gauntlet-exact-20-r1" r1
} > "$here/goal.txt"
