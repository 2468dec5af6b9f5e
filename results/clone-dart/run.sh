#!/usr/bin/env bash
# Every figure of results/clone-dart/, from the repository root:
#     bash results/clone-dart/run.sh [WORK]
# WORK (default runs/clone-dart) gets the datasets, the BC runs and the gauntlets' folders; the
# checkpoints, metrics, manifests and games are copied here.
set -euo pipefail
here=results/clone-dart
work=${1:-runs/clone-dart}
py=${PYTHON:-python}
mkdir -p "$work" "$here/data"
# the teacher's 180 games of results/clone-fit-exact/ (w64-winners, w64-winners-s1), and its recording
# settings (rec, nine)
. results/clone-fit-exact/teacher.sh
# DART: the same teacher with each command withheld with probability 0.02 (the unit stays idle and is
# commanded again later), other game seeds, only the games the teacher still won
dart=(--skip-prob 0.02 --keep-games won)
$py -m beclone demos --out "$work/dart-money" "${rec[@]}" --opponents $nine --games 2 --seed 100 "${dart[@]}"
$py -m beclone demos --out "$work/dart-winners" "${rec[@]}" --opponents CoacAI,Mayari --games 6 --seed 6000 "${dart[@]}"
for set in demos-money demos-winners dart-money dart-winners; do
    for board in 8x8 9x8; do cp "$work/$set/$board/manifest.json" "$here/data/$set-$board.json"; done
done

# the clones: the recipe of w64-winners and w64-winners-s1 (64 channels, type balance 0.5, patience 3,
# at most 15 epochs), on the 180 games and the DART games, seeds 0, 1 and 2; and base-s2, the recipe on
# the 180 games alone with seed 2 (seeds 0 and 1 of it are results/clone-fit-exact/'s w64-winners and
# w64-winners-s1)
bc=(--encoder fcn --hidden 64 --threads 1 --patience 3 --type-balance 0.5 --epochs 15)
for seed in 0 1 2; do
    $py -m beclone bc "${bc[@]}" --data "$work/demos-money" \
        --extra-data "$work/demos-winners,$work/dart-money,$work/dart-winners" --out "$work/dart-s$seed" --seed $seed
done
$py -m beclone bc "${bc[@]}" --data "$work/demos-money" --extra-data "$work/demos-winners" --out "$work/base-s2" --seed 2
names="dart-s0 dart-s1 dart-s2 base-s2"
for name in $names; do
    cp "$work/$name/final.pt" "$here/$name.pt"
    cp "$work/$name/metrics.csv" "$here/$name-metrics.csv"
done

# the goal's two gauntlets from the exact starts and the gauntlet from opened starts (the templates of
# results/clone-fit-exact/)
cfe=results/clone-fit-exact
gauntlet() {  # NAME TEMPLATE
    sed "s#NAME#$1#g; s#CKPT#$here/$1.pt#" "$cfe/$2.toml" > "$work/$2-$1.toml"
    $py -m beclone tournament run "$work/$2-$1.toml" --workers 2 --out "$work/$2-$1" --quiet
    mkdir -p "$here/$2-$1" && cp "$work/$2-$1/results.jsonl" "$work/$2-$1/report.md" "$here/$2-$1/"
}
for name in $names; do
    gauntlet "$name" gauntlet-exact
    gauntlet "$name" gauntlet-exact-20
    gauntlet "$name" gauntlet-opened
done
{
    for name in $names; do
        $py "$cfe/goal.py" "$here/gauntlet-exact-$name" "$here/gauntlet-exact-20-$name" "$name"
        echo
    done
} > "$here/goal.txt"
$py "$here/opened.py" "$cfe/gauntlet-opened-w64-winners" "$here/gauntlet-opened-dart-s0" \
    "$cfe/gauntlet-opened-w64-winners-s1" "$here/gauntlet-opened-dart-s1" \
    "$here/gauntlet-opened-base-s2" "$here/gauntlet-opened-dart-s2" > "$here/opened.txt"
