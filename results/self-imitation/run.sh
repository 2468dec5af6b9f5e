#!/usr/bin/env bash
# Every figure of results/self-imitation/, from the repository root:
#     bash results/self-imitation/run.sh [WORK]
# WORK (default runs/self-imitation) gets the datasets, the BC runs and the gauntlets' folders; the
# checkpoints, metrics, manifests and games are copied here. The committed figures were made with these
# commands one by one, two at a time (one process, worker or thread each), on the 2-core development machine.
set -euo pipefail
here=results/self-imitation
work=${1:-runs/self-imitation}
py=${PYTHON:-python}
mkdir -p "$work" "$here/data"
pool=WorkerRush,LightRush,HeavyRush,RangedRush,WorkerDefense,LightDefense,RandomBiased,CoacAI,Mayari
view=(--representation gridnet --repr-options rotate=true,money=true,seat=true --utt 2 --conflicts cancel-both)

# The teacher's 180 games, recorded as results/clone-seats/run.sh records them (turned, money and seat planes)
rec=(--maps 8x8/basesWorkers8x8A.xml,8x8/FourBasesWorkers8x8.xml,NoWhereToRun9x8.xml --map-cycles 3000,3000,4000
     --max-cycles 3000 --experts CompetitionExpert --seats 0,1 "${view[@]}")
$py -m beclone demos --out "$work/teacher-money" "${rec[@]}" --opponents $pool --games 2 --seed 0
$py -m beclone demos --out "$work/teacher-winners" "${rec[@]}" --opponents CoacAI,Mayari --games 6 --seed 5000

# seat-s0 of results/clone-seats/ plays, sampling its actions, from the exact starts against the pool but
# Idle and NaiveMCTS; the games it wins are kept, with its own actions as labels. The 8x8 maps: 10 games per
# opponent and map from each seat (the two seats at once); NoWhereToRun9x8: 4 per opponent and seat.
start=results/clone-seats/seat-s0.pt
won=(--experts "checkpoint:$start" --opponents $pool --keep-games won "${view[@]}")
for seat in 0 1; do
    $py -m beclone demos --out "$work/si-s0-r1-won-seat$seat" --maps 8x8/basesWorkers8x8A.xml,8x8/FourBasesWorkers8x8.xml \
        --map-cycles 3000,3000 --max-cycles 3000 --seats $seat --games 10 --seed 20000 "${won[@]}" &
done
wait
$py -m beclone demos --out "$work/si-s0-r1-won-9x8" --maps NoWhereToRun9x8.xml --max-cycles 4000 --seats 0,1 \
    --games 4 --seed 20000 "${won[@]}"
for seat in 0 1; do cp "$work/si-s0-r1-won-seat$seat/manifest.json" "$here/data/si-s0-r1-won-seat$seat-8x8.json"; done
cp "$work/si-s0-r1-won-9x8/manifest.json" "$here/data/si-s0-r1-won-9x8.json"
{ echo "# python $here/kept.py $here/data/si-s0-r1-*.json"; $py "$here/kept.py" "$here"/data/si-s0-r1-*.json; } > "$here/kept.txt"

# seat-s0 trained again from its own weights (learning rate 3e-4) on the teacher's games and its won games:
# si-s0-r1 with the 8x8 games (4 epochs), si-s0-r1b with the 9x8 games as well (2 epochs)
bc=(--encoder fcn --hidden 64 --threads 1 --type-balance 0.5 --seed 0 --lr 0.0003
    --data "$work/teacher-money")
eight=$work/teacher-winners,$work/si-s0-r1-won-seat0,$work/si-s0-r1-won-seat1
$py -m beclone bc "${bc[@]}" --init "$start" --extra-data "$eight" --out "$work/si-s0-r1" --epochs 4 --patience 4
$py -m beclone bc "${bc[@]}" --init "$start" --extra-data "$eight,$work/si-s0-r1-won-9x8" --out "$work/si-s0-r1b" --epochs 2 --patience 2
# si-s0-t, targeted: only the pairs seat-s0 loses with its likeliest actions (results/clone-seats/goal.txt), from
# seat 1: basesWorkers8x8A against 5 classic bots and CoacAI, 20 games each; NoWhereToRun9x8 against CoacAI and
# RandomBiased, 10 each. Trained from seat-s0 on these and the teacher's games, 2 epochs.
$py -m beclone demos --out "$work/si-s0-t-won-A1" --maps 8x8/basesWorkers8x8A.xml --max-cycles 3000 --seats 1 \
    --games 20 --seed 20000 "${won[@]}" --opponents WorkerRush,LightRush,RangedRush,WorkerDefense,LightDefense,CoacAI
$py -m beclone demos --out "$work/si-s0-t-won-N1" --maps NoWhereToRun9x8.xml --max-cycles 4000 --seats 1 \
    --games 10 --seed 20000 "${won[@]}" --opponents CoacAI,RandomBiased
for part in A1 N1; do cp "$work/si-s0-t-won-$part/manifest.json" "$here/data/si-s0-t-won-$part.json"; done
{ echo "# python $here/kept.py $here/data/si-s0-t-*.json"; $py "$here/kept.py" "$here"/data/si-s0-t-*.json; } > "$here/kept-targeted.txt"
$py -m beclone bc "${bc[@]}" --init "$start" --extra-data "$work/teacher-winners,$work/si-s0-t-won-A1,$work/si-s0-t-won-N1" \
    --out "$work/si-s0-t" --epochs 2 --patience 2
clones=(si-s0-r1 si-s0-r1b si-s0-t)
for name in "${clones[@]}"; do
    cp "$work/$name/final.pt" "$here/$name.pt"
    cp "$work/$name/metrics.csv" "$here/$name-metrics.csv"
done
# si-s0-t2, a second targeted round: si-s0-t plays, from seat 1, the pairs it loses with its likeliest
# actions (goal.txt): basesWorkers8x8A against WorkerRush, WorkerDefense and CoacAI and FourBasesWorkers8x8
# against CoacAI, 20 games each; NoWhereToRun9x8 against CoacAI and Mayari, 10 each. Trained from si-s0-t
# on the teacher's games and both targeted rounds' won games, 2 epochs.
won2=(--experts "checkpoint:$here/si-s0-t.pt" --seats 1 --seed 21000 --keep-games won "${view[@]}")
$py -m beclone demos --out "$work/si-s0-t2-won-A1" --maps 8x8/basesWorkers8x8A.xml --max-cycles 3000 --games 20 \
    --opponents WorkerRush,WorkerDefense,CoacAI "${won2[@]}"
$py -m beclone demos --out "$work/si-s0-t2-won-F1" --maps 8x8/FourBasesWorkers8x8.xml --max-cycles 3000 --games 20 \
    --opponents CoacAI "${won2[@]}"
$py -m beclone demos --out "$work/si-s0-t2-won-N1" --maps NoWhereToRun9x8.xml --max-cycles 4000 --games 10 \
    --opponents CoacAI,Mayari "${won2[@]}"
for part in A1 F1 N1; do cp "$work/si-s0-t2-won-$part/manifest.json" "$here/data/si-s0-t2-won-$part.json"; done
{ echo "# python $here/kept.py $here/data/si-s0-t2-*.json"; $py "$here/kept.py" "$here"/data/si-s0-t2-*.json; } > "$here/kept-targeted-2.txt"
t2=$work/teacher-winners,$work/si-s0-t-won-A1,$work/si-s0-t-won-N1,$work/si-s0-t2-won-A1,$work/si-s0-t2-won-F1,$work/si-s0-t2-won-N1
$py -m beclone bc "${bc[@]}" --init "$here/si-s0-t.pt" --extra-data "$t2" --out "$work/si-s0-t2" --epochs 2 --patience 2
cp "$work/si-s0-t2/final.pt" "$here/si-s0-t2.pt"
cp "$work/si-s0-t2/metrics.csv" "$here/si-s0-t2-metrics.csv"
clones+=(si-s0-t2)

# the goal's two gauntlets from the exact starts (the templates of results/clone-fit-exact/)
bash results/clone-fit-exact/gauntlets.sh "$here" "$work" "${clones[@]}"
# seat-s0 and a self-imitation clone as one policy, their logits averaged (results/ensemble/ensemble.py)
ensembles=(si-ensemble si-ensemble-t)
for ens in "${ensembles[@]}"; do
    for g in gauntlet-exact gauntlet-exact-20; do
        $py -m beclone tournament run "$here/$g-$ens.toml" --workers 2 --out "$work/$g-$ens" --quiet
        mkdir -p "$here/$g-$ens" && cp "$work/$g-$ens/results.jsonl" "$work/$g-$ens/report.md" "$here/$g-$ens/"
    done
done
# si-ensemble-t sampling its actions, in the games of both gauntlets
for g in gauntlet-exact-sampled gauntlet-exact-20-sampled; do
    $py -m beclone tournament run "$here/$g-si-ensemble-t.toml" --workers 2 --out "$work/$g-si-ensemble-t" --quiet
    mkdir -p "$here/$g-si-ensemble-t"
    cp "$work/$g-si-ensemble-t/results.jsonl" "$work/$g-si-ensemble-t/report.md" "$here/$g-si-ensemble-t/"
done
$py results/clone-fit-exact/goal.py "$here/gauntlet-exact-sampled-si-ensemble-t" "$here/gauntlet-exact-20-sampled-si-ensemble-t" \
    si-ensemble-t-sampled > "$here/goal-sampled.txt"
{
    for name in "${clones[@]}" "${ensembles[@]}"; do
        $py results/clone-fit-exact/goal.py "$here/gauntlet-exact-$name" "$here/gauntlet-exact-20-$name" "$name"
    done
} > "$here/goal.txt"
$py results/dagger-exact/pairs.py "$here"/gauntlet-exact-*/ > "$here/pairs.txt"
