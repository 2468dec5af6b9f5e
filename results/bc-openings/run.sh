#!/usr/bin/env bash
# Every figure of results/bc-openings/, from the repository root:  bash results/bc-openings/run.sh [WORK]
# WORK (default runs/bc-openings) gets the demonstrations, the BC run and the gauntlets' folders.
#
# The question: the clones of results/bc-clone-gap/ learn from demonstrations that start at the maps'
# exact starting positions, and are judged on games opened by 20 cycles of random play, from which
# their teacher itself wins far less (results/experts-competition-v3-opening/). Does a clone taught
# from games opened the same way (beclone demos --opening 20) do better, and how far is its teacher?
set -euo pipefail
here=results/bc-openings
work=${1:-runs/bc-openings}
py=${PYTHON:-python}
mkdir -p "$work"

# the teacher itself in the clones' 132-game gauntlet (the same seeds, so the same openings)
sed 's/name = "clone-gap-NAME"/name = "bc-openings-teacher"/; s#spec = "checkpoint:results/bc-clone-gap/NAME.pt", kwargs = { greedy = true }#spec = "CompetitionExpert"#' \
    results/bc-clone-gap/gauntlet-template.toml > "$here/gauntlet-teacher.toml"
$py -m beclone tournament run "$here/gauntlet-teacher.toml" --workers 1 --out "$work/g-teacher" --quiet
mkdir -p "$here/g-teacher" && cp "$work/g-teacher/results.jsonl" "$work/g-teacher/report.md" "$here/g-teacher/"

# CompetitionExpert's demonstrations as results/bc-clone-gap/ records demos-money (108 games, the money
# planes), but every game opened by 20 cycles of seeded random play
$py -m beclone demos --out "$work/demos-money-op20" --maps 8x8/basesWorkers8x8A.xml,8x8/FourBasesWorkers8x8.xml,NoWhereToRun9x8.xml \
    --map-cycles 3000,3000,4000 --max-cycles 3000 --experts CompetitionExpert \
    --opponents WorkerRush,LightRush,HeavyRush,RangedRush,WorkerDefense,LightDefense,RandomBiased,CoacAI,Mayari \
    --seats 0,1 --games 2 --seed 0 --opening 20 --representation gridnet --repr-options rotate=true,money=true \
    --utt 2 --conflicts cancel-both
mkdir -p "$here/demos-money-op20"
cp "$work/demos-money-op20/settings.json" "$here/demos-money-op20/settings.json"
for board in 8x8 9x8; do cp "$work/demos-money-op20/$board/manifest.json" "$here/demos-money-op20/manifest-$board.json"; done

# the clone: as results/bc-clone-gap/'s money-tb05 (fcn, width 32, 15 epochs, type_balance 0.5, seed 0)
$py -m beclone bc --encoder fcn --hidden 32 --threads 1 --data "$work/demos-money-op20" --out "$work/money-op20-tb05" \
    --epochs 15 --patience 3 --type-balance 0.5
cp "$work/money-op20-tb05/final.pt" "$here/money-op20-tb05.pt"
cp "$work/money-op20-tb05/metrics.csv" "$here/money-op20-tb05-metrics.csv"
sed "s/NAME/money-op20-tb05/g; s#results/bc-clone-gap/#$here/#; s/clone-gap-/bc-openings-/" \
    results/bc-clone-gap/gauntlet-template.toml > "$here/gauntlet-money-op20-tb05.toml"
$py -m beclone tournament run "$here/gauntlet-money-op20-tb05.toml" --workers 1 --out "$work/g-money-op20-tb05" --quiet
mkdir -p "$here/g-money-op20-tb05" && cp "$work/g-money-op20-tb05/results.jsonl" "$work/g-money-op20-tb05/report.md" "$here/g-money-op20-tb05/"

# side by side with the clone of the exact-start demonstrations; the teacher plays the gauntlet's seat "Clone"
$py results/bc-clone-gap/summarize.py results/bc-clone-gap/g-money-tb05 "$here/g-money-op20-tb05" "$here/g-teacher" > "$here/summary.txt"
