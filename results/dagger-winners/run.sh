#!/usr/bin/env bash
# Every figure of results/dagger-winners/, from the repository root:
#     bash results/dagger-winners/run.sh LEAGUE [WORK]
# LEAGUE: a folder of `beclone league run tournaments/league-competition-money.toml` that has finished its
# third DAgger round (its demonstrations, DAgger datasets and bc-d3 are read; bc-d2.pt here is its
# bc-dagger-2/bc/final.pt). WORK (default runs/dagger-winners) gets the new dataset, BC run and gauntlets.
#
# The question: a DAgger round of the same size (108 games) spent on CoacAI and Mayari only, against the
# league's own third round spread over its 9 demonstration opponents. Both start from the league's bc-d2,
# aggregate the same earlier data and train as the league does (2 epochs, type_balance 0.5).
set -euo pipefail
here=results/dagger-winners
league=${1:?usage: run.sh LEAGUE [WORK]}
work=${2:-runs/dagger-winners}
py=${PYTHON:-python}
mkdir -p "$work"

# the targeted round: bc-d2 plays the expert's seat, CompetitionExpert labels every state; 9 games per
# opponent, seat and map (108 in all), the first 4 with the clone's likeliest actions, the rest sampled
$py -m beclone demos --out "$work/targeted" --driver "checkpoint:$here/bc-d2.pt" --driver-greedy-games 4 \
    --maps 8x8/basesWorkers8x8A.xml,8x8/FourBasesWorkers8x8.xml,NoWhereToRun9x8.xml \
    --map-cycles 1500,1500,1500 --max-cycles 3000 --experts CompetitionExpert --opponents CoacAI,Mayari \
    --seats 0,1 --games 9 --seed 3000003 --representation gridnet --repr-options rotate=true,money=true \
    --utt 2 --conflicts cancel-both
mkdir -p "$here/targeted"
cp "$work/targeted/settings.json" "$here/targeted/settings.json"
for board in 8x8 9x8; do cp "$work/targeted/$board/manifest.json" "$here/targeted/manifest-$board.json"; done

# retrain from bc-d2 on everything the league had after round 2, plus the targeted round
$py -m beclone bc --encoder fcn --hidden 32 --threads 1 --epochs 2 --patience 3 --type-balance 0.5 \
    --data "$league/demos" --extra-data "$league/bc-dagger-1/demos,$league/bc-dagger-2/demos,$work/targeted" \
    --init "$here/bc-d2.pt" --out "$work/bc-targeted"
cp "$work/bc-targeted/final.pt" "$here/bc-targeted.pt"
cp "$work/bc-targeted/metrics.csv" "$here/bc-targeted-metrics.csv"
cp "$league/bc-dagger-3/bc/final.pt" "$here/bc-d3.pt"
mkdir -p "$here/league-round-3"
for board in 8x8 9x8; do cp "$league/bc-dagger-3/demos/$board/manifest.json" "$here/league-round-3/manifest-$board.json"; done

gauntlet() {  # NAME: the 132-game gauntlet of results/bc-clone-gap/ for checkpoint NAME.pt
    sed "s/NAME/$1/g; s#results/bc-clone-gap/#$here/#; s/clone-gap-/dagger-winners-/" \
        results/bc-clone-gap/gauntlet-template.toml > "$here/gauntlet-$1.toml"
    $py -m beclone tournament run "$here/gauntlet-$1.toml" --workers 1 --out "$work/g-$1" --quiet
    mkdir -p "$here/g-$1" && cp "$work/g-$1/results.jsonl" "$work/g-$1/report.md" "$here/g-$1/"
}
for name in bc-d2 bc-d3 bc-targeted; do gauntlet "$name"; done
$py results/bc-clone-gap/summarize.py "$here"/g-bc-d2 "$here"/g-bc-d3 "$here"/g-bc-targeted > "$here/summary.txt"
