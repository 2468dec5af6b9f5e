#!/usr/bin/env bash
# Every figure of results/seat-dart/, from the repository root:
#     bash results/seat-dart/run.sh [WORK]
# The seat-plane clone seat-s0 of results/clone-seats/ trained on, from its weights, on every game of its
# teacher's clean demonstrations and of the DART games of results/clone-dart/ (the same games, recorded with
# the seat plane), none held out, learning rate 3e-4, 6 epochs; then the goal's two gauntlets.
set -euo pipefail
here=results/seat-dart
work=${1:-runs/seat-dart}
py=${PYTHON:-python}
mkdir -p "$work" "$here/data"
maps=8x8/basesWorkers8x8A.xml,8x8/FourBasesWorkers8x8.xml,NoWhereToRun9x8.xml
rec=(--maps $maps --map-cycles 3000,3000,4000 --max-cycles 3000 --experts CompetitionExpert --seats 0,1
     --representation gridnet --repr-options rotate=true,money=true,seat=true --utt 2 --conflicts cancel-both)
nine=WorkerRush,LightRush,HeavyRush,RangedRush,WorkerDefense,LightDefense,RandomBiased,CoacAI,Mayari
dart=(--skip-prob 0.02 --keep-games won)
record() {  # OUT ARGS...
    local out=$1; shift
    [ -f "$work/$out/8x8/manifest.json" ] && [ -f "$work/$out/9x8/manifest.json" ] && return 0
    $py -m beclone demos --out "$work/$out" "${rec[@]}" "$@" --force > "$work/$out.log" 2>&1
}
( record seat-money --opponents $nine --games 2 --seed 0
  record seat-dart-money --opponents $nine --games 2 --seed 100 "${dart[@]}" ) &
( record seat-winners --opponents CoacAI,Mayari --games 6 --seed 5000
  record seat-dart-winners --opponents CoacAI,Mayari --games 6 --seed 6000 "${dart[@]}" ) &
wait
for set in seat-money seat-winners seat-dart-money seat-dart-winners; do
    for board in 8x8 9x8; do cp "$work/$set/$board/manifest.json" "$here/data/$set-$board.json"; done
done
$py -m beclone bc --encoder fcn --hidden 64 --threads 2 --type-balance 0.5 --init results/clone-seats/seat-s0.pt \
    --data "$work/seat-money" --extra-data "$work/seat-winners,$work/seat-dart-money,$work/seat-dart-winners" \
    --out "$work/seat-dart-full" --epochs 6 --patience 6 --val-fraction 0 --lr 0.0003 > "$work/seat-dart-full.log" 2>&1
cp "$work/seat-dart-full/final.pt" "$here/seat-dart-full.pt"
cp "$work/seat-dart-full/metrics.csv" "$here/seat-dart-full-metrics.csv"
cfe=results/clone-fit-exact
for t in gauntlet-exact gauntlet-exact-20; do
    sed "s#NAME#seat-dart-full#g; s#CKPT#$here/seat-dart-full.pt#" "$cfe/$t.toml" > "$work/$t.toml"
    $py -m beclone tournament run "$work/$t.toml" --workers 2 --out "$work/$t" --quiet
    mkdir -p "$here/$t" && cp "$work/$t/results.jsonl" "$work/$t/report.md" "$here/$t/"
done
$py "$cfe/goal.py" "$here/gauntlet-exact" "$here/gauntlet-exact-20" seat-dart-full > "$here/goal.txt"
# from opened starts: 20 cycles of seeded random play, 4 games per bot and map (results/clone-fit-exact/'s
# template), beside the shipped clone's same games of results/clone-dart/
sed "s#NAME#seat-dart-full#g; s#CKPT#$here/seat-dart-full.pt#" "$cfe/gauntlet-opened.toml" > "$work/gauntlet-opened.toml"
$py -m beclone tournament run "$work/gauntlet-opened.toml" --workers 2 --out "$work/gauntlet-opened" --quiet
mkdir -p "$here/gauntlet-opened" && cp "$work/gauntlet-opened/results.jsonl" "$work/gauntlet-opened/report.md" "$here/gauntlet-opened/"
$py results/clone-dart/opened.py results/clone-dart/gauntlet-opened-dart-s1 "$here/gauntlet-opened" > "$here/opened.txt"
