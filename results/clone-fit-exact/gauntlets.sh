#!/usr/bin/env bash
# The goal's two gauntlets from the exact starts for checkpoints HERE/NAME.pt, from the repository root:
#     bash results/clone-fit-exact/gauntlets.sh HERE WORK NAME [NAME ...]
# Fills this folder's templates (gauntlet-exact.toml, gauntlet-exact-20.toml) with each NAME and its
# checkpoint, plays them into WORK/<gauntlet>-NAME/ (2 workers) and copies the games and the report to
# HERE/<gauntlet>-NAME/. PYTHON (default python) runs beclone.
set -euo pipefail
fx=results/clone-fit-exact
here=$1
work=$2
shift 2
py=${PYTHON:-python}
for name in "$@"; do
    for g in gauntlet-exact gauntlet-exact-20; do
        sed "s#NAME#$name#g; s#CKPT#$here/$name.pt#" "$fx/$g.toml" > "$work/$g-$name.toml"
        $py -m beclone tournament run "$work/$g-$name.toml" --workers 2 --out "$work/$g-$name" --quiet
        mkdir -p "$here/$g-$name" && cp "$work/$g-$name/results.jsonl" "$work/$g-$name/report.md" "$here/$g-$name/"
    done
done
