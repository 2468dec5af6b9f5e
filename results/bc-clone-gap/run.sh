#!/usr/bin/env bash
# Every figure of results/bc-clone-gap/, from the repository root:  bash results/bc-clone-gap/run.sh [WORK]
# WORK (default runs/bc-clone-gap) gets the demonstrations, the BC runs and the gauntlets' folders; the
# checkpoints and what the figures are read from are copied here. About 90 minutes on one core.
set -euo pipefail
here=results/bc-clone-gap
work=${1:-runs/bc-clone-gap}
py=${PYTHON:-python}
mkdir -p "$work"

# CompetitionExpert's demonstrations, as the competition leagues record them (the same shards)
$py -m beclone demos --out "$work/demos" --maps 8x8/basesWorkers8x8A.xml,8x8/FourBasesWorkers8x8.xml,NoWhereToRun9x8.xml \
    --map-cycles 3000,3000,4000 --max-cycles 3000 --experts CompetitionExpert \
    --opponents WorkerRush,LightRush,HeavyRush,RangedRush,WorkerDefense,LightDefense,RandomBiased,CoacAI,Mayari \
    --seats 0,1 --games 2 --seed 0 --representation gridnet --repr-options rotate=true --utt 2 --conflicts cancel-both
mkdir -p "$here/demos"
cp "$work/demos/settings.json" "$here/demos/settings.json"
for board in 8x8 9x8; do cp "$work/demos/$board/manifest.json" "$here/demos/manifest-$board.json"; done

# three clones of the same data, network and seed: the leagues' BC (5 epochs), 15 epochs, 15 epochs type-balanced
common=(--data "$work/demos" --encoder fcn --hidden 32 --threads 1)
$py -m beclone bc "${common[@]}" --out "$work/bc5" --epochs 5 --patience 2
$py -m beclone bc "${common[@]}" --out "$work/bc15" --epochs 15 --patience 3
$py -m beclone bc "${common[@]}" --out "$work/tb05" --epochs 15 --patience 3 --type-balance 0.5

for name in bc5 bc15 tb05; do
    cp "$work/$name/final.pt" "$here/$name.pt"
    cp "$work/$name/metrics.csv" "$here/$name-metrics.csv"
    sed "s/NAME/$name/g" "$here/gauntlet-template.toml" > "$here/gauntlet-$name.toml"
    $py -m beclone tournament run "$here/gauntlet-$name.toml" --workers 1 --out "$work/g-$name" --quiet
    mkdir -p "$here/g-$name" && cp "$work/g-$name/results.jsonl" "$here/g-$name/"
    $py "$here/confusion.py" "$here/$name.pt" "$work/demos/9x8/shard-00001.npz" > "$here/confusion-$name.txt"
done
$py "$here/summarize.py" "$here/g-bc5" "$here/g-bc15" "$here/g-tb05" > "$here/summary.txt"
