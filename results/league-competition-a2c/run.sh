#!/usr/bin/env bash
# Every figure of results/league-competition-a2c/, from the repository root:
#     bash results/league-competition-a2c/run.sh [WORK [CLONE]]
# WORK (default runs/league/competition-a2c) is the league's folder; the league resumes there when killed.
# CLONE (default runs/league/competition-clone) is the folder of tournaments/league-competition-clone.toml's
# run (results/league-competition-clone/run.sh), whose BC member is the shipped BeClone-competition: same.py
# checks that this league's BC member, the A2C learners' start, is that network. The committed figures were
# made with these commands one after another on the 2-core development machine (the league beside a few
# short test runs).
set -euo pipefail
here=results/league-competition-a2c
work=${1:-runs/league/competition-a2c}
clone=${2:-runs/league/competition-clone}
py=${PYTHON:-python}

# the league: demonstrations, BC, the BC member's gauntlet, then A2C generations until the time limit,
# each snapshot judged by the same 198 games from the maps' exact starts; its status, report, gauntlets,
# learning curve and the check of its start (league.sh)
bash "$here/league.sh" tournaments/league-competition-a2c.toml "$here" "$work" "$clone"

# the goal's test (366 games from the exact starts), greedy, of the last A2C snapshot and the one before it
snaps=$($py -c "import json,sys; s=json.load(open(sys.argv[1])); print(' '.join(m['name'] for m in s['members'] if m['kind']=='snapshot'))" "$work/league.json")
last=${snaps##* }
rest=${snaps% *}
before=${rest##* }
{
    echo "# the last snapshot: $last; the one before it: $before"
    bash "$here/goal-test.sh" "$here" "$work" last "$work/snapshots/$last.pt" "$last"
    bash "$here/goal-test.sh" "$here" "$work" before "$work/snapshots/$before.pt" "$before"
} > "$here/goal.txt"

# the champion as the packaged agent BeClone-competition, its own evaluation, and its totals beside those of
# the two agents that shipped under its name before (ship.sh)
bash "$here/ship.sh" "$work" "$here" - results/agent-evaluation/competition-money-bc-d1/evaluation.txt \
    results/agent-evaluation/competition-clone-bc/evaluation.txt
