#!/usr/bin/env bash
# Every figure of results/clone-more-winners/, from the repository root:
#     bash results/clone-more-winners/run.sh [WORK]
# results/clone-seats/'s seat-plane clones (the unchanged teacher's 180 games), trained on 144 more of the
# teacher's games against CoacAI and Mayari: 12 per seat and map, game seeds 5006 to 5017 (the 180 games use
# 0, 1 and 5000 to 5005). SEATS (default runs/clone-seats) is results/clone-seats/run.sh's WORK, which holds
# the 180 games (seat-money, seat-winners). WORK (default runs/more) gets the new games, the BC runs and
# the gauntlets' folders; manifests, checkpoints, metrics and games are copied here. The committed files
# were made with these commands (the two BC runs at once, one thread each) on the 2-core development machine.
set -euo pipefail
here=results/clone-more-winners
fx=results/clone-fit-exact
work=${1:-runs/more}
seats=${SEATS:-runs/clone-seats}
py=${PYTHON:-python}
mkdir -p "$work" "$here/data"
$py -m beclone demos --out "$work/seat-winners-b" --maps 8x8/basesWorkers8x8A.xml,8x8/FourBasesWorkers8x8.xml,NoWhereToRun9x8.xml \
    --map-cycles 3000,3000,4000 --max-cycles 3000 --experts CompetitionExpert --seats 0,1 --representation gridnet \
    --utt 2 --conflicts cancel-both --repr-options rotate=true,money=true,seat=true --opponents CoacAI,Mayari \
    --games 12 --seed 5006
for board in 8x8 9x8; do cp "$work/seat-winners-b/$board/manifest.json" "$here/data/seat-winners-b-$board.json"; done
{
    echo "# python results/teacher-margin/margin.py WORK/seat-winners-b"
    $py results/teacher-margin/margin.py "$work/seat-winners-b"
} > "$here/teacher-games.txt"
bc=(--encoder fcn --hidden 64 --threads 1 --type-balance 0.5 --patience 3 --epochs 12)
for seed in 0 1; do
    $py -m beclone bc "${bc[@]}" --seed $seed --data "$seats/seat-money" \
        --extra-data "$seats/seat-winners,$work/seat-winners-b" --out "$work/more-s$seed"
    cp "$work/more-s$seed/final.pt" "$here/more-s$seed.pt"
    cp "$work/more-s$seed/metrics.csv" "$here/more-s$seed-metrics.csv"
done
bash "$fx/gauntlets.sh" "$here" "$work" more-s0 more-s1
{
    for name in more-s0 more-s1; do
        $py "$fx/goal.py" "$here/gauntlet-exact-$name" "$here/gauntlet-exact-20-$name" "$name"
    done
} > "$here/goal.txt"
$py results/dagger-exact/pairs.py "$here"/gauntlet-exact-*/ > "$here/pairs.txt"
