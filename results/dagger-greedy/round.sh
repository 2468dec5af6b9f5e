#!/usr/bin/env bash
# One greedy DAgger round from the goal's exact starts:
#     bash results/dagger-greedy/round.sh K DRIVER.pt [WORK]
# The network DRIVER plays the teacher's seat (its likeliest actions in the first game of each opponent, seat
# and map, sampled in the second; against CoacAI and Mayari 4 games more, greedy, on game seeds 20000 on, not
# the goal test's 0 to 19), CompetitionExpert labels every state it reaches, and BC trains on the teacher's four
# datasets of results/clone-dart/ (WORK/demos-money, demos-winners, dart-money, dart-winners) and rounds 1 to K
# together, from DRIVER's weights, learning rate 3e-4, at most 3 epochs, the epoch of lowest validation loss
# kept. Writes WORK/round-K/ (data) and WORK/r<K>/ (the network).
set -euo pipefail
k=$1
driver=$2
work=${3:-runs/dagger-greedy}
py=${PYTHON:-python}
maps=8x8/basesWorkers8x8A.xml,8x8/FourBasesWorkers8x8.xml,NoWhereToRun9x8.xml
rec=(--maps $maps --map-cycles 3000,3000,4000 --max-cycles 3000 --experts CompetitionExpert --seats 0,1
     --representation gridnet --repr-options rotate=true,money=true --utt 2 --conflicts cancel-both)
seven=WorkerRush,LightRush,HeavyRush,RangedRush,WorkerDefense,LightDefense,RandomBiased
drv=(--driver "checkpoint:$driver")
if [ ! -f "$work/round-$k/pool/manifest.json" ]; then
    rm -rf "$work/round-$k/pool"
    $py -m beclone demos --out "$work/round-$k/pool" "${rec[@]}" "${drv[@]}" --driver-greedy-games 1 \
        --opponents "$seven,CoacAI,Mayari" --games 2 --seed $((10000 * k)) > "$work/round-$k-pool.log" 2>&1 &
fi
if [ ! -f "$work/round-$k/winners/manifest.json" ]; then
    rm -rf "$work/round-$k/winners"
    $py -m beclone demos --out "$work/round-$k/winners" "${rec[@]}" "${drv[@]}" --driver-greedy-games 4 \
        --opponents CoacAI,Mayari --games 4 --seed $((10000 * k + 20000)) > "$work/round-$k-winners.log" 2>&1 &
fi
wait
extra="$work/demos-winners,$work/dart-money,$work/dart-winners"
for r in $(seq 1 "$k"); do extra="$extra,$work/round-$r/pool,$work/round-$r/winners"; done
$py -m beclone bc --encoder fcn --hidden 64 --threads 2 --patience 3 --type-balance 0.5 --epochs 3 --lr 3e-4 \
    --seed 0 --data "$work/demos-money" --extra-data "$extra" --init "$driver" --out "$work/r$k" > "$work/r$k.log" 2>&1
