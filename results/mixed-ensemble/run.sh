#!/usr/bin/env bash
# Every figure of results/mixed-ensemble/, from the repository root:
#     bash results/mixed-ensemble/run.sh [WORK]
# WORK (default runs/mixed-ensemble) gets the datasets, the BC run and the gauntlets' folders; the
# checkpoint, metrics, manifests and games are copied here. It needs the datasets of
# results/self-imitation/run.sh in SI (default runs/self-imitation). The committed figures were made
# with these commands, two at a time (two processes or workers each), on the 2-core development machine.
set -euo pipefail
here=results/mixed-ensemble
work=${1:-runs/mixed-ensemble}
si=${SI:-runs/self-imitation}
py=${PYTHON:-python}
mkdir -p "$work" "$here/data"
$py "$here/make.py"
gauntlet() {  # gauntlet NAME: plays $here/NAME.toml (2 workers), copies its games and report here
    $py -m beclone tournament run "$here/$1.toml" --workers 2 --out "$work/$1" --quiet
    mkdir -p "$here/$1" && cp "$work/$1/results.jsonl" "$work/$1/report.md" "$here/$1/"
}
verdict() {  # verdict NAME: the goal's verdict of an ensemble's two greedy gauntlets
    $py results/clone-fit-exact/goal.py "$here/gauntlet-exact-$1" "$here/gauntlet-exact-20-$1" "$1"
}

# the ensembles of make.py in the goal's two gauntlets, greedy
for ens in mix2 mix3 mix3w mix4 mix2-seeds mix3-seeds; do
    gauntlet "gauntlet-exact-$ens"
    gauntlet "gauntlet-exact-20-$ens"
done

# mix3 sampling its actions (results/mixed-ensemble/mix3.py) plays the two pairs it loses greedy:
# WorkerRush on basesWorkers8x8A from both seats and CoacAI on FourBasesWorkers8x8 from seat 1, 20 games
# each; the games it wins are kept, labelled with its actions in si-s0-t's view (the seat plane).
view=(--representation gridnet --repr-options rotate=true,money=true,seat=true --utt 2 --conflicts cancel-both)
won=(--experts "$here/mix3.py:Mix3" --keep-games won --seed 22000 "${view[@]}")
$py -m beclone demos --out "$work/mix3-won-A" --maps 8x8/basesWorkers8x8A.xml --max-cycles 3000 --seats 0,1 \
    --games 20 --opponents WorkerRush "${won[@]}"
$py -m beclone demos --out "$work/mix3-won-F1" --maps 8x8/FourBasesWorkers8x8.xml --max-cycles 3000 --seats 1 \
    --games 20 --opponents CoacAI "${won[@]}"
for part in A F1; do cp "$work/mix3-won-$part/manifest.json" "$here/data/mix3-won-$part.json"; done
{ echo "# python results/self-imitation/kept.py $here/data/mix3-won-*.json"; $py results/self-imitation/kept.py "$here"/data/mix3-won-*.json; } > "$here/kept.txt"
# si-mix3: si-s0-t trained again from its weights (2 epochs, learning rate 3e-4) on its own data and these
# games
$py -m beclone bc --encoder fcn --hidden 64 --threads 1 --type-balance 0.5 --seed 0 --lr 0.0003 --data "$si/teacher-money" \
    --init results/self-imitation/si-s0-t.pt \
    --extra-data "$si/teacher-winners,$si/si-s0-t-won-A1,$si/si-s0-t-won-N1,$work/mix3-won-A,$work/mix3-won-F1" \
    --out "$work/si-mix3" --epochs 2 --patience 2
cp "$work/si-mix3/final.pt" "$here/si-mix3.pt"
cp "$work/si-mix3/metrics.csv" "$here/si-mix3-metrics.csv"
# mix3b is mix3 with si-mix3 in si-s0-t's place, mix4b mix4 with it
for ens in mix3b mix4b; do
    gauntlet "gauntlet-exact-$ens"
    gauntlet "gauntlet-exact-20-$ens"
done

# mix3 beyond the goal's greedy gauntlets: sampling its actions, from opened starts, on two maps none of
# its networks trained on; and two of its members alone from the same opened starts (w64-winners-s1's
# are in results/clone-fit-exact/)
for g in gauntlet-exact-mix3-sampled gauntlet-exact-20-mix3-sampled gauntlet-opened-mix3 gauntlet-unseen-mix3; do
    gauntlet "$g"
done
for m in seat-s0:results/clone-seats/seat-s0.pt si-s0-t:results/self-imitation/si-s0-t.pt; do
    sed "s#NAME#${m%%:*}#g; s#CKPT#${m#*:}#" results/clone-fit-exact/gauntlet-opened.toml > "$here/gauntlet-opened-${m%%:*}.toml"
    gauntlet "gauntlet-opened-${m%%:*}"
done
{ for ens in mix2 mix3 mix3w mix4 mix3b mix4b mix2-seeds mix3-seeds; do verdict "$ens"; done; } > "$here/goal.txt"
$py results/clone-fit-exact/goal.py "$here/gauntlet-exact-mix3-sampled" "$here/gauntlet-exact-20-mix3-sampled" mix3-sampled \
    > "$here/goal-sampled.txt"
$py results/dagger-exact/pairs.py "$here"/gauntlet-*/ > "$here/pairs.txt"
