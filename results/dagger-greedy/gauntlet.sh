#!/usr/bin/env bash
# The goal's two gauntlets from the exact starts for one network:
#     bash results/dagger-greedy/gauntlet.sh NAME CKPT [WORK]
# (the templates of results/clone-fit-exact/, the network greedy); games and reports into
# results/dagger-greedy/gauntlet-exact-NAME and gauntlet-exact-20-NAME.
set -euo pipefail
name=$1
ckpt=$2
work=${3:-runs/dagger-greedy}
py=${PYTHON:-python}
here=results/dagger-greedy
cfe=results/clone-fit-exact
for t in gauntlet-exact gauntlet-exact-20; do
    sed "s#NAME#$name#g; s#CKPT#$ckpt#" "$cfe/$t.toml" > "$work/$t-$name.toml"
    rm -rf "$work/$t-$name"
    $py -m beclone tournament run "$work/$t-$name.toml" --workers 2 --out "$work/$t-$name" --quiet
    mkdir -p "$here/$t-$name" && cp "$work/$t-$name/results.jsonl" "$work/$t-$name/report.md" "$here/$t-$name/"
done
