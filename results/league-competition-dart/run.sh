#!/usr/bin/env bash
# Every figure of results/league-competition-dart/, from the repository root:
#     bash results/league-competition-dart/run.sh [WORK]
# WORK (default runs/league/competition-dart) is the league's folder; the league resumes there when killed.
# The committed figures were made with these commands one after another on the 2-core development machine
# (the league beside a few short test runs, the rest alone).
set -euo pipefail
here=results/league-competition-dart
a2c=results/league-competition-a2c
work=${1:-runs/league/competition-dart}
py=${PYTHON:-python}
mkdir -p "$here/gauntlets" "$here/data"

# the league: its four datasets, three BC members at once and each member's gauntlet (the goal's 198
# exact-start games); its status says the seconds it ran
$py -m beclone league run tournaments/league-competition-dart.toml --dir "$work"
$py -m beclone league status "$work" > "$here/status.txt"
$py -m beclone league report "$work"
cp "$work/report/report.md" "$here/report.md"
for k in 0 1 2; do cp "$work/bc-s$k/metrics.csv" "$here/bc-s$k-metrics.csv"; done
for f in "$work"/games/*/results.jsonl; do cp "$f" "$here/gauntlets/$(basename "$(dirname "$f")").jsonl"; done
for d in demos demos-1 demos-2 demos-3; do
    for board in 8x8 9x8; do cp "$work/$d/$board/manifest.json" "$here/data/$d-$board.json"; done
done
# the same datasets and networks as results/clone-dart/'s, recorded and trained there by the CLI
{ echo "# python $here/same.py WORK"; $py "$here/same.py" "$work"; } > "$here/same.txt"

# the goal's test of the champion (366 games from the exact starts): greedy, then sampling its actions
read -r name checkpoint < <($py "$here/champion.py" "$work")
{
    echo "# the league's champion: $name"
    bash "$a2c/goal-test.sh" "$here" "$work" champion "$checkpoint" "$name"
    for g in gauntlet-exact gauntlet-exact-20; do
        sed 's/kwargs = { greedy = true }/kwargs = { greedy = false }/; s/its likeliest actions/its actions sampled/;
             s/^name = "\(.*\)-champion"/name = "\1-champion-sampled"/' "$here/$g-champion.toml" > "$here/$g-champion-sampled.toml"
        rm -rf "${work:?}/$g-champion-sampled"
        $py -m beclone tournament run "$here/$g-champion-sampled.toml" --workers 2 --out "$work/$g-champion-sampled" --quiet >&2
        mkdir -p "$here/$g-champion-sampled"
        cp "$work/$g-champion-sampled/results.jsonl" "$work/$g-champion-sampled/report.md" "$here/$g-champion-sampled/"
    done
    $py results/clone-fit-exact/goal.py "$here/gauntlet-exact-champion-sampled" "$here/gauntlet-exact-20-champion-sampled" "$name-sampled"
} > "$here/goal.txt"

# the champion replaces the packaged agent BeClone-competition when, greedy, it meets more of the goal's
# pairs than the agent shipped now (main-g6 of results/league-competition-a2c/goal.txt), or as many and
# wins more of the 366 games; then the agent it replaces is kept in
# results/agent-evaluation/competition-a2c-main-g6/, and the champion plays its own evaluation, its totals
# beside those of the three agents that shipped under that name before
verdict() {  # GOAL_FILE NAME -> "PAIRS GAMES"
    sed -n "/^$2: pairs/,/^  all:/s/^  all: \([0-9]*\) of 33 pairs, \([0-9]*\)\/366 games.*/\1 \2/p" "$1"
}
read -r new_pairs new_games < <(verdict "$here/goal.txt" "$name")
read -r old_pairs old_games < <(verdict "$a2c/goal.txt" main-g6)
echo "$name: $new_pairs pairs, $new_games games; shipped main-g6: $old_pairs pairs, $old_games games"
if ((new_pairs < old_pairs || (new_pairs == old_pairs && new_games <= old_games))); then
    echo "$name does not replace BeClone-competition"
    exit 0
fi
bash "$a2c/ship.sh" "$work" "$here" results/agent-evaluation/competition-a2c-main-g6 \
    results/agent-evaluation/competition-money-bc-d1/evaluation.txt \
    results/agent-evaluation/competition-clone-bc/evaluation.txt
