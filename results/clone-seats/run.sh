#!/usr/bin/env bash
# Every figure of results/clone-seats/, from the repository root:
#     bash results/clone-seats/run.sh [WORK]
# WORK (default runs/clone-seats) gets the datasets, the BC runs and the gauntlets' folders; the
# checkpoints, metrics and games are copied here. The committed figures were made with these commands
# one by one (two or three at a time, one worker or thread each) on the 2-core development machine.
set -euo pipefail
here=results/clone-seats
fx=results/clone-fit-exact
work=${1:-runs/clone-seats}
py=${PYTHON:-python}
mkdir -p "$work" "$here/data"
maps=8x8/basesWorkers8x8A.xml,8x8/FourBasesWorkers8x8.xml,NoWhereToRun9x8.xml
rec=(--maps $maps --map-cycles 3000,3000,4000 --max-cycles 3000 --experts CompetitionExpert --seats 0,1
     --representation gridnet --utt 2 --conflicts cancel-both)
nine=WorkerRush,LightRush,HeavyRush,RangedRush,WorkerDefense,LightDefense,RandomBiased,CoacAI,Mayari

# The teacher's 180 games of results/clone-fit-exact/ (the leagues' 108, and 72 against CoacAI and Mayari)
# recorded three ways: turned for seat 1 (rotate, as there), not turned (plain), and turned with the
# seat plane (seat). Same games, same labels; only the planes differ.
declare -A opts=([rotate]=rotate=true,money=true [plain]=money=true [seat]=rotate=true,money=true,seat=true)
for view in rotate plain seat; do
    $py -m beclone demos --out "$work/$view-money" "${rec[@]}" --repr-options "${opts[$view]}" --opponents $nine --games 2 --seed 0
    $py -m beclone demos --out "$work/$view-winners" "${rec[@]}" --repr-options "${opts[$view]}" --opponents CoacAI,Mayari --games 6 --seed 5000
done
for set in plain-money plain-winners seat-money seat-winners; do
    for board in 8x8 9x8; do cp "$work/$set/$board/manifest.json" "$here/data/$set-$board.json"; done
done

# observations the data labels two ways (planes and masks alike)
{
    for view in rotate plain seat; do
        echo "# python $here/ambiguity.py WORK/$view-money WORK/$view-winners"
        $py "$here/ambiguity.py" "$work/$view-money" "$work/$view-winners"
    done
} > "$here/ambiguity.txt"

# the clones: 64 channels, --type-balance 0.5, as w64-winners(-s1) of results/clone-fit-exact/
bc=(--encoder fcn --hidden 64 --threads 1 --type-balance 0.5)
for seed in 0 1; do
    $py -m beclone bc "${bc[@]}" --patience 3 --seed $seed --data "$work/plain-money" --extra-data "$work/plain-winners" \
        --out "$work/plain-s$seed" --epochs 15
    $py -m beclone bc "${bc[@]}" --patience 3 --seed $seed --data "$work/seat-money" --extra-data "$work/seat-winners" \
        --out "$work/seat-s$seed" --epochs 15
done
$py -m beclone bc "${bc[@]}" --patience 3 --seed 2 --data "$work/seat-money" --extra-data "$work/seat-winners" \
    --out "$work/seat-s2" --epochs 15
# full-s1: w64-winners-s1 trained on, every game (none held out: the loss on the training games picks the
# epoch), learning rate 3e-4, 8 epochs
$py -m beclone bc "${bc[@]}" --seed 1 --init "$fx/w64-winners-s1.pt" --data "$work/rotate-money" \
    --extra-data "$work/rotate-winners" --out "$work/full-s1" --epochs 8 --patience 8 --val-fraction 0 --lr 0.0003
clones=(plain-s0 plain-s1 seat-s0 seat-s1 seat-s2 full-s1)
for name in "${clones[@]}"; do
    cp "$work/$name/final.pt" "$here/$name.pt"
    cp "$work/$name/metrics.csv" "$here/$name-metrics.csv"
done

# the goal's two gauntlets from the exact starts (the templates of results/clone-fit-exact/)
bash "$fx/gauntlets.sh" "$here" "$work" "${clones[@]}"
# the clones with the seat plane as one policy: seat-s0 and seat-s1 (seat-ensemble), and all three (seat-ensemble3)
for ens in seat-ensemble seat-ensemble3; do
    for g in gauntlet-exact gauntlet-exact-20; do
        $py -m beclone tournament run "$here/$g-$ens.toml" --workers 2 --out "$work/$g-$ens" --quiet
        mkdir -p "$here/$g-$ens" && cp "$work/$g-$ens/results.jsonl" "$work/$g-$ens/report.md" "$here/$g-$ens/"
    done
done
{
    for name in "${clones[@]}" seat-ensemble seat-ensemble3; do
        $py "$fx/goal.py" "$here/gauntlet-exact-$name" "$here/gauntlet-exact-20-$name" "$name"
    done
} > "$here/goal.txt"
# every gauntlet's wins per opponent and map, with the distinct games
$py results/dagger-exact/pairs.py "$here"/gauntlet-exact-*/ > "$here/pairs.txt"

# how closely each clone fits the games it was trained on, game by game
{
    echo "# python $here/fit.py $fx/w64-winners-s1.pt WORK/rotate-money WORK/rotate-winners"
    $py "$here/fit.py" "$fx/w64-winners-s1.pt" "$work/rotate-money" "$work/rotate-winners"
    echo "# python $here/fit.py $here/full-s1.pt WORK/rotate-money WORK/rotate-winners"
    $py "$here/fit.py" "$here/full-s1.pt" "$work/rotate-money" "$work/rotate-winners"
    for name in plain-s0 plain-s1 seat-s0 seat-s1 seat-s2; do
        echo "# python $here/fit.py $here/$name.pt WORK/${name%-s?}-money WORK/${name%-s?}-winners"
        $py "$here/fit.py" "$here/$name.pt" "$work/${name%-s?}-money" "$work/${name%-s?}-winners"
    done
} > "$here/fit.txt"
