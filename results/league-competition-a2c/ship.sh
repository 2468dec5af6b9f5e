#!/usr/bin/env bash
# Ship a competition league's champion as the packaged agent BeClone-competition, from the repository root:
#     bash results/league-competition-a2c/ship.sh WORK HERE ARCHIVE [EVALUATION ...]
# ARCHIVE, a folder that must not exist yet (or - for none), first keeps the agent shipped now: its
# agent.json, evaluation.txt and games (games.jsonl). The champion of the league in WORK is then exported
# (replacing the folder in beclone/trained/), named by the commit that ran the league (LEAGUE_COMMIT,
# default HEAD), its weights as trained (float32), and plays its own evaluation (the evaluation protocol:
# greedy and sampled, both seats, the maps it trained on and two it never saw, 10 games per bot, map and
# mode, 5 per seat, every game opened by 20 cycles of seeded random play). HERE/totals.txt puts its totals
# beside those of each EVALUATION file given (and of the archived agent).
set -euo pipefail
work=$1
here=$2
archive=$3
shift 3
py=${PYTHON:-python}
agent=beclone/trained/BeClone-competition
games=results/agent-evaluation/BeClone-competition-games.jsonl
evals=("$@")
if [ "$archive" != - ]; then
    if [ -e "$archive" ]; then
        echo "ship.sh: $archive already exists; name a new folder to keep the shipped agent in" >&2
        exit 2
    fi
    mkdir -p "$archive"
    cp "$agent/agent.json" "$agent/evaluation.txt" "$archive/"
    cp "$games" "$archive/games.jsonl"
    evals+=("$archive/evaluation.txt")
fi
commit=${LEAGUE_COMMIT:-$(git rev-parse --short HEAD)}
if ! $py -m beclone league export "$work" --name BeClone-competition --commit "$commit" --precision float32; then
    [ "$archive" = - ] || rm -rf "$archive"  # nothing was shipped: the agent shipped now stays where it is
    exit 1
fi
$py benchmarks/agent.py BeClone-competition --games 10 --workers 2 --opening 20 --records "$games" --out "$agent/evaluation.txt"
evals+=("$agent/evaluation.txt")
{ echo "# python results/league-competition-clone/totals.py ${evals[*]}"; $py results/league-competition-clone/totals.py "${evals[@]}"; } > "$here/totals.txt"
