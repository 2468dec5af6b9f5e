#!/usr/bin/env bash
# Every figure of results/bc-clone-gap/, from the repository root:  bash results/bc-clone-gap/run.sh [WORK]
# WORK (default runs/bc-clone-gap) gets the demonstrations, the BC runs and the gauntlets' folders; the
# checkpoints and what the figures are read from are copied here. About 4 hours on one core.
set -euo pipefail
here=results/bc-clone-gap
work=${1:-runs/bc-clone-gap}
py=${PYTHON:-python}
mkdir -p "$work"

# CompetitionExpert's demonstrations, as the competition leagues record them (the same shards), without
# and with the money planes: the same games, the same labels
for kind in demos demos-money; do
    opts=rotate=true
    [ "$kind" = demos-money ] && opts=rotate=true,money=true
    $py -m beclone demos --out "$work/$kind" --maps 8x8/basesWorkers8x8A.xml,8x8/FourBasesWorkers8x8.xml,NoWhereToRun9x8.xml \
        --map-cycles 3000,3000,4000 --max-cycles 3000 --experts CompetitionExpert \
        --opponents WorkerRush,LightRush,HeavyRush,RangedRush,WorkerDefense,LightDefense,RandomBiased,CoacAI,Mayari \
        --seats 0,1 --games 2 --seed 0 --representation gridnet --repr-options "$opts" --utt 2 --conflicts cancel-both
    mkdir -p "$here/$kind"
    cp "$work/$kind/settings.json" "$here/$kind/settings.json"
    for board in 8x8 9x8; do cp "$work/$kind/$board/manifest.json" "$here/$kind/manifest-$board.json"; done
done

# the clones: the same network (fcn, width 32) and, but for tb05-s1, the same seed
common=(--encoder fcn --hidden 32 --threads 1)
$py -m beclone bc "${common[@]}" --data "$work/demos" --out "$work/bc5" --epochs 5 --patience 2
$py -m beclone bc "${common[@]}" --data "$work/demos" --out "$work/bc15" --epochs 15 --patience 3
$py -m beclone bc "${common[@]}" --data "$work/demos" --out "$work/tb05" --epochs 15 --patience 3 --type-balance 0.5
$py -m beclone bc "${common[@]}" --data "$work/demos" --out "$work/tb05-s1" --epochs 15 --patience 3 --type-balance 0.5 --seed 1
$py -m beclone bc "${common[@]}" --data "$work/demos-money" --out "$work/money-tb05" --epochs 15 --patience 3 --type-balance 0.5
$py -m beclone bc "${common[@]}" --data "$work/demos-money" --out "$work/money-tb10" --epochs 15 --patience 3 --type-balance 1.0
# more epochs, and a wider network (64 channels), with the money planes and type_balance 0.5
$py -m beclone bc "${common[@]}" --data "$work/demos-money" --out "$work/money-tb05-e30" --epochs 30 --patience 5 --type-balance 0.5
$py -m beclone bc "${common[@]}" --hidden 64 --data "$work/demos-money" --out "$work/money-tb05-w64" --epochs 15 --patience 3 --type-balance 0.5

gauntlet() {  # NAME TEMPLATE SUFFIX: one gauntlet of checkpoint NAME.pt
    sed "s/NAME/$1/g" "$here/$2" > "$here/gauntlet-$1$3.toml"
    $py -m beclone tournament run "$here/gauntlet-$1$3.toml" --workers 1 --out "$work/g-$1$3" --quiet
    mkdir -p "$here/g-$1$3" && cp "$work/g-$1$3/results.jsonl" "$work/g-$1$3/report.md" "$here/g-$1$3/"
}
for name in bc5 bc15 tb05 tb05-s1 money-tb05 money-tb10 money-tb05-e30 money-tb05-w64; do
    cp "$work/$name/final.pt" "$here/$name.pt"
    cp "$work/$name/metrics.csv" "$here/$name-metrics.csv"
    gauntlet "$name" gauntlet-template.toml ""
    data=demos
    case $name in money-*) data=demos-money ;; esac
    $py "$here/confusion.py" "$here/$name.pt" "$work/$data/9x8/shard-00001.npz" > "$here/confusion-$name.txt"
done
gauntlet tb05 gauntlet-template-sampled.toml -sampled
gauntlet money-tb05 gauntlet-template-sampled.toml -sampled
$py "$here/summarize.py" "$here"/g-bc5 "$here"/g-bc15 "$here"/g-tb05 "$here"/g-tb05-s1 "$here"/g-money-tb05 "$here"/g-money-tb10 \
    "$here"/g-money-tb05-e30 "$here"/g-money-tb05-w64 "$here"/g-tb05-sampled "$here"/g-money-tb05-sampled > "$here/summary.txt"
