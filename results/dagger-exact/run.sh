#!/usr/bin/env bash
# DAgger rounds from the maps' exact starts, after a finished competition-money league:
#     bash results/dagger-exact/run.sh LEAGUE START ROUNDS [WORK]
# LEAGUE: the league folder (its demonstrations and DAgger datasets are aggregated); START: the member
# whose weights start the rounds (bc, or bc-dagger-K for bc-dK); ROUNDS: how many rounds; WORK (default
# runs/dagger-exact): datasets and BC runs.
#
# Each round, the last network plays CompetitionExpert's seat with sampled actions (never its likeliest
# ones, so no round plays the greedy games the gauntlets judge) from the exact starts, to each map's full
# cycle limit, against the 10 scripted bots of the gauntlet but NaiveMCTS (Idle included), 2 games per
# opponent, seat and map (120 games); CompetitionExpert labels every state. The network is then retrained
# for 2 epochs from its weights on everything so far (the league's data and every round), as the league
# retrains. Each round's network plays gauntlet-exact.toml: greedy, from the exact starts.
set -euo pipefail
here=results/dagger-exact
league=${1:?usage: run.sh LEAGUE START ROUNDS [WORK]}
start=${2:?usage: run.sh LEAGUE START ROUNDS [WORK]}
rounds=${3:?usage: run.sh LEAGUE START ROUNDS [WORK]}
work=${4:-runs/dagger-exact}
py=${PYTHON:-python}
mkdir -p "$work"

gauntlet() {  # NAME: gauntlet-exact.toml for checkpoint $here/NAME.pt
    sed "s/NAME/$1/g" "$here/gauntlet-exact.toml" > "$work/gauntlet-$1.toml"
    $py -m beclone tournament run "$work/gauntlet-$1.toml" --workers 2 --out "$work/g-$1" --quiet
    mkdir -p "$here/g-$1" && cp "$work/g-$1/results.jsonl" "$work/g-$1/report.md" "$here/g-$1/"
}

if [ "$start" = bc ]; then init="$league/bc/final.pt"; else init="$league/$start/bc/final.pt"; fi
cp "$init" "$here/r0.pt"
[ -d "$here/g-r0" ] || gauntlet r0
extra="$league/bc-dagger-1/demos,$league/bc-dagger-2/demos,$league/bc-dagger-3/demos"
for r in $(seq 1 "$rounds"); do
    prev="$here/r$((r - 1)).pt"
    $py -m beclone demos --out "$work/round-$r" --driver "checkpoint:$prev" --driver-greedy-games 0 \
        --maps 8x8/basesWorkers8x8A.xml,8x8/FourBasesWorkers8x8.xml,NoWhereToRun9x8.xml \
        --map-cycles 3000,3000,4000 --max-cycles 3000 --experts CompetitionExpert \
        --opponents Idle,WorkerRush,LightRush,HeavyRush,RangedRush,WorkerDefense,LightDefense,RandomBiased,CoacAI,Mayari \
        --seats 0,1 --games 2 --seed $((5000000 + 1000 * r)) --representation gridnet \
        --repr-options rotate=true,money=true --utt 2 --conflicts cancel-both
    mkdir -p "$here/round-$r"
    cp "$work/round-$r/settings.json" "$here/round-$r/"
    for board in 8x8 9x8; do cp "$work/round-$r/$board/manifest.json" "$here/round-$r/manifest-$board.json"; done
    extra="$extra,$work/round-$r"
    $py -m beclone bc --encoder fcn --hidden 32 --threads 1 --epochs 2 --patience 3 --type-balance 0.5 \
        --data "$league/demos" --extra-data "$extra" --init "$prev" --out "$work/bc-r$r"
    cp "$work/bc-r$r/final.pt" "$here/r$r.pt"
    cp "$work/bc-r$r/metrics.csv" "$here/r$r-metrics.csv"
    gauntlet "r$r"
done
