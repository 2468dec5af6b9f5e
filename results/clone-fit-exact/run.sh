#!/usr/bin/env bash
# Every figure of results/clone-fit-exact/, from the repository root:
#     bash results/clone-fit-exact/run.sh [WORK]
# WORK (default runs/clone-fit-exact) gets the datasets, the BC runs and the gauntlets' folders; the
# checkpoints, metrics and games are copied here. The committed figures were made with these commands
# one by one (two at a time) on the 2-core development machine.
set -euo pipefail
here=results/clone-fit-exact
work=${1:-runs/clone-fit-exact}
py=${PYTHON:-python}
mkdir -p "$work"
# the teacher's demonstrations: the leagues' 108 games and 72 more against CoacAI and Mayari
. "$here/teacher.sh"
# 144 (12 per seat and map, seeds 5000 to 5011; the 72 have seeds 5000 to 5005)
$py -m beclone demos --out "$work/demos-winners12" "${rec[@]}" --opponents CoacAI,Mayari --games 12 --seed 5000
# and one game per seat and map against Idle, which the leagues' demonstrations leave out
$py -m beclone demos --out "$work/demos-idle" "${rec[@]}" --opponents Idle --games 1 --seed 0

# one DAgger round driven by the 64-channel clone of results/bc-clone-gap: the league's 108 games (one
# greedy, one sampled per opponent, seat and map), and 48 against CoacAI and Mayari (2 greedy, 2 sampled)
drive=(--driver checkpoint:results/bc-clone-gap/money-tb05-w64.pt)
$py -m beclone demos --out "$work/dagger-all" "${rec[@]}" "${drive[@]}" --opponents $nine --games 2 \
    --driver-greedy-games 1 --seed 0
$py -m beclone demos --out "$work/dagger-winners" "${rec[@]}" "${drive[@]}" --opponents CoacAI,Mayari --games 4 \
    --driver-greedy-games 2 --seed 7000
mkdir -p "$here/data"
for set in demos-money demos-winners demos-winners12 demos-idle dagger-all dagger-winners; do
    for board in 8x8 9x8; do cp "$work/$set/$board/manifest.json" "$here/data/$set-$board.json"; done
done

# w64-winners (and w64-winners-s1, seed 1): a fresh 64-channel clone on the teacher's games, the 72
# against the winners included; w64-all: the same with the games against Idle; w64-dagger:
# money-tb05-w64 retrained 3 epochs on the teacher's games and the DAgger round (final.pt keeps the
# epoch of least validation loss, the first)
bc=(--encoder fcn --hidden 64 --threads 1 --patience 3 --type-balance 0.5)
$py -m beclone bc "${bc[@]}" --data "$work/demos-money" --extra-data "$work/demos-winners" \
    --out "$work/w64-winners" --epochs 15
$py -m beclone bc "${bc[@]}" --data "$work/demos-money" --extra-data "$work/demos-winners" \
    --out "$work/w64-winners-s1" --epochs 15 --seed 1
$py -m beclone bc "${bc[@]}" --data "$work/demos-money" --extra-data "$work/demos-winners,$work/demos-idle" \
    --out "$work/w64-all" --epochs 15
# w64-w12, w64-w12-s1: with the 144 games against the winners and those against Idle
for seed in 0 1; do
    name=w64-w12
    [ $seed = 1 ] && name=w64-w12-s1
    $py -m beclone bc "${bc[@]}" --data "$work/demos-money" --extra-data "$work/demos-winners12,$work/demos-idle" \
        --out "$work/$name" --epochs 15 --seed $seed
done
$py -m beclone bc "${bc[@]}" --init results/bc-clone-gap/money-tb05-w64.pt --data "$work/demos-money" \
    --extra-data "$work/demos-winners,$work/dagger-all,$work/dagger-winners" --out "$work/w64-dagger" --epochs 3
for name in w64-winners w64-winners-s1 w64-all w64-w12 w64-w12-s1 w64-dagger; do
    cp "$work/$name/final.pt" "$here/$name.pt"
    cp "$work/$name/metrics.csv" "$here/$name-metrics.csv"
done

gauntlet() {  # NAME CHECKPOINT TEMPLATE: one gauntlet of a checkpoint, its games copied here
    sed "s#NAME#$1#g; s#CKPT#$2#" "$here/$3.toml" > "$work/$3-$1.toml"
    $py -m beclone tournament run "$work/$3-$1.toml" --workers 2 --out "$work/$3-$1" --quiet
    mkdir -p "$here/$3-$1" && cp "$work/$3-$1/results.jsonl" "$work/$3-$1/report.md" "$here/$3-$1/"
}
# the clones of results/bc-clone-gap/: 32 channels (money-tb05), 30 epochs, 64 channels
for name in money-tb05 money-tb05-e30 money-tb05-w64; do
    gauntlet "$name" "results/bc-clone-gap/$name.pt" gauntlet-exact
done
for name in money-tb05 money-tb05-w64; do
    gauntlet "$name" "results/bc-clone-gap/$name.pt" gauntlet-exact-20
done
for name in w64-winners w64-winners-s1 w64-all w64-w12 w64-w12-s1 w64-dagger; do
    gauntlet "$name" "$here/$name.pt" gauntlet-exact
    gauntlet "$name" "$here/$name.pt" gauntlet-exact-20
done
# the five 64-channel clones as one policy
for g in exact exact-20 opened; do
    $py -m beclone tournament run "$here/gauntlet-$g-w64-ensemble.toml" --workers 2 --out "$work/gauntlet-$g-w64-ensemble" --quiet
    mkdir -p "$here/gauntlet-$g-w64-ensemble"
    cp "$work/gauntlet-$g-w64-ensemble/results.jsonl" "$work/gauntlet-$g-w64-ensemble/report.md" "$here/gauntlet-$g-w64-ensemble/"
done
# does the gain hold when the start moves? the opened gauntlet of results/bc-clone-gap/ (same seeds)
for name in w64-winners w64-winners-s1; do
    gauntlet "$name" "$here/$name.pt" gauntlet-opened
done

# w64-s1-dagger: a DAgger round driven by w64-winners-s1 against CoacAI and Mayari (48 games: 1 greedy and
# 3 sampled per seat and map), then 2 epochs from its weights on its data and that round (two threads;
# final.pt keeps the first epoch, of least validation loss)
$py -m beclone demos --out "$work/dagger-s1" "${rec[@]}" --driver "checkpoint:$here/w64-winners-s1.pt" \
    --opponents CoacAI,Mayari --games 4 --driver-greedy-games 1 --seed 7000
for board in 8x8 9x8; do cp "$work/dagger-s1/$board/manifest.json" "$here/data/dagger-s1-$board.json"; done
$py -m beclone bc "${bc[@]}" --threads 2 --seed 1 --init "$here/w64-winners-s1.pt" --data "$work/demos-money" \
    --extra-data "$work/demos-winners,$work/dagger-s1" --out "$work/w64-s1-dagger" --epochs 2
cp "$work/w64-s1-dagger/final.pt" "$here/w64-s1-dagger.pt"
cp "$work/w64-s1-dagger/metrics.csv" "$here/w64-s1-dagger-metrics.csv"
gauntlet w64-s1-dagger "$here/w64-s1-dagger.pt" gauntlet-exact
gauntlet w64-s1-dagger "$here/w64-s1-dagger.pt" gauntlet-exact-20

# the tables: every gauntlet's pairs, and the goal's verdict per clone
$py results/dagger-exact/pairs.py "$here"/gauntlet-exact-*/ "$here"/gauntlet-opened-*/ \
    results/bc-clone-gap/g-money-tb05 results/bc-clone-gap/g-money-tb05-w64 > "$here/pairs.txt"
{
    for name in money-tb05 money-tb05-w64 w64-winners w64-winners-s1 w64-all w64-w12 w64-w12-s1 w64-dagger w64-s1-dagger w64-ensemble; do
        $py "$here/goal.py" "$here/gauntlet-exact-$name" "$here/gauntlet-exact-20-$name" "$name"
    done
    $py "$here/goal.py" results/dagger-exact/g-r0 results/ensemble/g-exact-20-bc "the competition-money league's bc"
    $py "$here/goal.py" results/ensemble/g-exact results/ensemble/g-exact-20 "ensemble of six"
} > "$here/goal.txt"

# where w64-winners-s1 leaves its teacher against Mayari from seat 1 on basesWorkers8x8A (game seed 0):
# in the teacher's own game, and in the game the clone drives (the teacher labelling its states)
one=(--maps 8x8/basesWorkers8x8A.xml --max-cycles 3000 --experts CompetitionExpert --seats 1 --representation gridnet
     --repr-options rotate=true,money=true --utt 2 --conflicts cancel-both --opponents Mayari --games 1 --seed 0)
$py -m beclone demos --out "$work/teacher-mayari" "${one[@]}"
$py -m beclone demos --out "$work/diverge-mayari" "${one[@]}" --driver "checkpoint:$here/w64-winners-s1.pt" --driver-greedy-games 1
for set in teacher-mayari diverge-mayari; do cp "$work/$set/manifest.json" "$here/data/$set-8x8.json"; done
{ echo "# python $here/diverge.py $here/w64-winners-s1.pt WORK/teacher-mayari 12"
  $py "$here/diverge.py" "$here/w64-winners-s1.pt" "$work/teacher-mayari" 12; } > "$here/diverge-teacher.txt"
{ echo "# python $here/diverge.py $here/w64-winners-s1.pt WORK/diverge-mayari 20"
  $py "$here/diverge.py" "$here/w64-winners-s1.pt" "$work/diverge-mayari" 20; } > "$here/diverge-driven.txt"
