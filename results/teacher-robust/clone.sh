#!/usr/bin/env bash
# The clones of the chosen setting, from the repository root:
#     bash results/teacher-robust/clone.sh [WORK]
# As results/clone-seats/run.sh's seat-s0, seat-s1 and seat-s2, with the chosen setting as the teacher: its 180
# games (2 per seat and map against the nine bots, game seeds 0 and 1; 6 against CoacAI and Mayari, game
# seeds 5000 to 5005) recorded turned with the seat plane; 64-channel clones, seeds 0, 1 and 2; the goal's two
# gauntlets from the exact starts. WORK (default runs/robust) gets the datasets, the BC runs and the
# gauntlets' folders; manifests, checkpoints, metrics and games are copied here. The committed files were
# made with these commands (the BC runs of seeds 0 and 1 at once, one thread each; seed 2 beside the CI
# check) on the 2-core development machine.
set -euo pipefail
here=results/teacher-robust
fx=results/clone-fit-exact
work=${1:-runs/robust}
py=${PYTHON:-python}
T="CompetitionExpert(alarm=1, hold=True, wave=4, rich=12)"
mkdir -p "$work" "$here/data"
rec=(--maps 8x8/basesWorkers8x8A.xml,8x8/FourBasesWorkers8x8.xml,NoWhereToRun9x8.xml --map-cycles 3000,3000,4000
     --max-cycles 3000 --experts "$T" --seats 0,1 --representation gridnet --utt 2 --conflicts cancel-both
     --repr-options rotate=true,money=true,seat=true --force)
nine=WorkerRush,LightRush,HeavyRush,RangedRush,WorkerDefense,LightDefense,RandomBiased,CoacAI,Mayari
$py -m beclone demos --out "$work/seat-money" "${rec[@]}" --opponents $nine --games 2 --seed 0
$py -m beclone demos --out "$work/seat-winners" "${rec[@]}" --opponents CoacAI,Mayari --games 6 --seed 5000
for set in seat-money seat-winners; do
    for board in 8x8 9x8; do cp "$work/$set/$board/manifest.json" "$here/data/$set-$board.json"; done
done
# the two teachers' own games: the unchanged teacher's of results/clone-seats/run.sh (its WORK is OLD,
# default runs/clone-seats) and the chosen setting's
old=${OLD:-runs/clone-seats}
{
    echo "# python results/teacher-margin/margin.py $old/seat-money $old/seat-winners $work/seat-money $work/seat-winners"
    $py results/teacher-margin/margin.py "$old/seat-money" "$old/seat-winners" "$work/seat-money" "$work/seat-winners"
} > "$here/teacher-games.txt"
bc=(--encoder fcn --hidden 64 --threads 1 --type-balance 0.5 --patience 3 --epochs 15)
for seed in 0 1 2; do
    $py -m beclone bc "${bc[@]}" --seed $seed --data "$work/seat-money" --extra-data "$work/seat-winners" \
        --out "$work/rseat-s$seed"
    cp "$work/rseat-s$seed/final.pt" "$here/rseat-s$seed.pt"
    cp "$work/rseat-s$seed/metrics.csv" "$here/rseat-s$seed-metrics.csv"
done
bash "$fx/gauntlets.sh" "$here" "$work" rseat-s0 rseat-s1 rseat-s2
{
    for name in rseat-s0 rseat-s1 rseat-s2; do
        $py "$fx/goal.py" "$here/gauntlet-exact-$name" "$here/gauntlet-exact-20-$name" "$name"
    done
} > "$here/goal.txt"
$py results/dagger-exact/pairs.py "$here"/gauntlet-exact-*/ > "$here/pairs.txt"
