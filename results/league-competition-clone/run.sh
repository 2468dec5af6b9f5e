#!/usr/bin/env bash
# Every figure of results/league-competition-clone/, from the repository root:
#     bash results/league-competition-clone/run.sh [WORK]
# WORK (default runs/league/competition-clone) is the league's folder; the league resumes there when
# killed. Its champion is exported as a package named BeClone-competition into WORK/package, and the
# gauntlets play its weights. It shipped as BeClone-competition until the champion of
# tournaments/league-competition-a2c.toml replaced it (results/league-competition-a2c/); its packaged
# evaluation, made by the last step below when it shipped, is kept in
# results/agent-evaluation/competition-clone-bc/. The committed figures were made with
# these commands one after another on the 2-core development machine (the first league's BC beside a
# few short test runs, everything else alone).
set -euo pipefail
here=results/league-competition-clone
work=${1:-runs/league/competition-clone}
py=${PYTHON:-python}
mkdir -p "$here"

# the league: demonstrations, BC and the BC member's gauntlet (the goal's 198 exact-start games); its
# status says the seconds it ran, summed over resumptions
$py -m beclone league run tournaments/league-competition-clone.toml --dir "$work"
$py -m beclone league status "$work" > "$here/status.txt"
$py -m beclone league report "$work"
cp "$work/report/report.md" "$here/report.md"
cp "$work/games/bc/results.jsonl" "$here/bc-gauntlet.jsonl"
cp "$work/demos/8x8/manifest.json" "$here/demos-8x8.json"
cp "$work/demos/9x8/manifest.json" "$here/demos-9x8.json"
cp "$work/bc/metrics.csv" "$here/bc-metrics.csv"

# the champion as the packaged agent, named by the commit that ran the league (LEAGUE_COMMIT, default
# HEAD), its weights stored as they were trained (float32); and, to compare, with its weights rounded
# to float16 (the export's default) into WORK/float16
commit=${LEAGUE_COMMIT:-$(git rev-parse --short HEAD)}
$py -m beclone league export "$work" --name BeClone-competition --commit "$commit" --precision float32 --out "$work/package"
$py -m beclone league export "$work" --name BeClone-competition --commit "$commit" --out "$work/float16"

# the goal's test and beyond, on the exported weights; the goal's greedy test of the float16 weights
$py "$here/make.py" "$work/package/BeClone-competition/model.pt" "$work/float16/BeClone-competition/model.pt" "$work-s1/bc/final.pt"
for g in gauntlet-exact gauntlet-exact-20 gauntlet-exact-sampled gauntlet-exact-20-sampled gauntlet-opened gauntlet-unseen \
    gauntlet-exact-float16 gauntlet-exact-20-float16; do
    rm -rf "$work/$g"  # played afresh: goal.py and pairs.py read every game of a results file
    $py -m beclone tournament run "$here/$g.toml" --workers 2 --out "$work/$g" --quiet
    mkdir -p "$here/$g" && cp "$work/$g/results.jsonl" "$work/$g/report.md" "$here/$g/"
done
{
    $py results/clone-fit-exact/goal.py "$here/gauntlet-exact" "$here/gauntlet-exact-20" BeClone-competition
    $py results/clone-fit-exact/goal.py "$here/gauntlet-exact-sampled" "$here/gauntlet-exact-20-sampled" \
        BeClone-competition-sampled
    $py results/clone-fit-exact/goal.py "$here/gauntlet-exact-float16" "$here/gauntlet-exact-20-float16" \
        BeClone-competition-float16
} > "$here/goal.txt"
$py results/dagger-exact/pairs.py "$here"/gauntlet-*/ > "$here/pairs.txt"

# the packaged agent's own evaluation, made while it shipped as BeClone-competition: benchmarks/agent.py plays
# a package by its name, so this step evaluates whatever ships under that name now, and is left out of a
# rerun (RUN_PACKAGED=1 runs it: after copying WORK/package/BeClone-competition into beclone/trained/).
# The committed output: results/agent-evaluation/competition-clone-bc/ (evaluation.txt, games.jsonl).
if [[ ${RUN_PACKAGED:-0} == 1 ]]; then
    $py benchmarks/agent.py BeClone-competition --games 10 --workers 2 --opening 20 \
        --records results/agent-evaluation/competition-clone-bc/games.jsonl --out results/agent-evaluation/competition-clone-bc/evaluation.txt
fi
evals="results/agent-evaluation/competition-money-bc-d1/evaluation.txt results/agent-evaluation/competition-clone-bc/evaluation.txt"
{ echo "# python $here/totals.py $evals"; $py "$here/totals.py" $evals; } > "$here/totals.txt"

# the spread of the recipe: the same plan with league.seed = 1 (the BC seed, and the seeds of the
# demonstrations' games, 1 to 8 where seed 0 has 0 to 7); its BC member in the goal's greedy test
sed 's/^seed = 0$/seed = 1/; s/^name = "competition-clone"/name = "competition-clone-s1"/' \
    tournaments/league-competition-clone.toml > "$work-s1.toml"
$py -m beclone league run "$work-s1.toml" --dir "$work-s1"
$py -m beclone league status "$work-s1" > "$here/status-s1.txt"
cp "$work-s1/bc/metrics.csv" "$here/bc-s1-metrics.csv"
cp "$work-s1/demos/8x8/manifest.json" "$here/demos-s1-8x8.json"
cp "$work-s1/demos/9x8/manifest.json" "$here/demos-s1-9x8.json"
for g in gauntlet-exact-s1 gauntlet-exact-20-s1; do
    rm -rf "$work/$g"  # played afresh: goal.py and pairs.py read every game of a results file
    $py -m beclone tournament run "$here/$g.toml" --workers 2 --out "$work/$g" --quiet
    mkdir -p "$here/$g" && cp "$work/$g/results.jsonl" "$work/$g/report.md" "$here/$g/"
done
$py results/clone-fit-exact/goal.py "$here/gauntlet-exact-s1" "$here/gauntlet-exact-20-s1" competition-clone-s1 >> "$here/goal.txt"
$py results/dagger-exact/pairs.py "$here"/gauntlet-*/ > "$here/pairs.txt"

# the same plan again from nothing, into WORK-again: the same seed gives the same demonstrations,
# network and gauntlet games (same.py exits 1 otherwise); its status times a run in one go
$py -m beclone league run tournaments/league-competition-clone.toml --dir "$work-again"
$py -m beclone league status "$work-again" > "$here/status-again.txt"
{ echo "# python $here/same.py WORK WORK-again"; $py "$here/same.py" "$work" "$work-again"; } > "$here/same.txt"
