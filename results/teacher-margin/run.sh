#!/usr/bin/env bash
# Every figure of results/teacher-margin/, from the repository root:
#     bash results/teacher-margin/run.sh [WORK]
# CompetitionExpert from the maps' exact starts with each command withheld with chance P (beclone demos
# --skip-prob P, seeded per game): against CoacAI and Mayari 10 games per seat and map (game seeds 6000 to
# 6009) for P = 0, 0.01, 0.02, 0.05; against the eight other bots of the pool but NaiveMCTS 4 per seat and
# map (seeds 6000 to 6003) for P = 0.02. WORK (default runs/teacher-margin) gets the datasets; margin.py's
# tables go to margin.txt here.
set -euo pipefail
here=results/teacher-margin
work=${1:-runs/teacher-margin}
py=${PYTHON:-python}
mkdir -p "$work"
rec=(--maps 8x8/basesWorkers8x8A.xml,8x8/FourBasesWorkers8x8.xml,NoWhereToRun9x8.xml --map-cycles 3000,3000,4000
     --max-cycles 3000 --experts CompetitionExpert --seats 0,1 --representation gridnet
     --repr-options rotate=true,money=true --utt 2 --conflicts cancel-both --seed 6000)
sets=()
for p in 0 0.01 0.02 0.05; do
    $py -m beclone demos --out "$work/winners-$p" "${rec[@]}" --opponents CoacAI,Mayari --games 10 --skip-prob $p
    sets+=("$work/winners-$p")
done
$py -m beclone demos --out "$work/others-0.02" "${rec[@]}" --games 4 --skip-prob 0.02 \
    --opponents WorkerRush,LightRush,HeavyRush,RangedRush,WorkerDefense,LightDefense,RandomBiased,Idle
sets+=("$work/others-0.02")
{
    echo "# python $here/margin.py ${sets[*]}"
    $py "$here/margin.py" "${sets[@]}"
} > "$here/margin.txt"
