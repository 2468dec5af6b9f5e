#!/usr/bin/env bash
# Every figure of results/league-competition-a2c-focus/, from the repository root:
#     bash results/league-competition-a2c-focus/run.sh [WORK [CLONE]]
# WORK (default runs/league/competition-a2c-focus) is the league's folder; the league resumes there when
# killed. CLONE (default runs/league/competition-clone) is the folder of the clone plan's run
# (results/league-competition-clone/run.sh): same.py checks that this league's BC member, the A2C
# learners' start, is that network. With SHIP=1 the champion then replaces the packaged BeClone-competition
# and gets its evaluation. The committed figures were made with these commands one after another on the
# 2-core development machine.
set -euo pipefail
here=results/league-competition-a2c-focus
a2c=results/league-competition-a2c
work=${1:-runs/league/competition-a2c-focus}
clone=${2:-runs/league/competition-clone}
py=${PYTHON:-python}

# the league: demonstrations, BC, the BC member's gauntlet, then A2C generations on two of the three maps
# until the time limit, each snapshot judged by the same 198 games from the three maps' exact starts; its
# status, report, gauntlets, learning curve and the check of its start (the A2C folder's league.sh)
bash "$a2c/league.sh" tournaments/league-competition-a2c-focus.toml "$here" "$work" "$clone"

# the goal's test (366 games from the exact starts), greedy, of the league's champion and its last snapshot
read -r champ champ_pt last last_pt < <($py - "$work" <<'PY'
import json, sys
from pathlib import Path
from beclone.league.report import champion, member_rows
work = Path(sys.argv[1])
members = json.loads((work / "league.json").read_text())["members"]
best = champion(member_rows(work)[0])["name"]
ckpt = {m["name"]: m["checkpoint"] for m in members}
last = [m["name"] for m in members if m["kind"] == "snapshot"][-1]
print(best, work / ckpt[best], last, work / ckpt[last])
PY
)
{
    echo "# the champion: $champ; the last snapshot: $last"
    bash "$a2c/goal-test.sh" "$here" "$work" champion "$champ_pt" "$champ"
    [ "$last" = "$champ" ] || bash "$a2c/goal-test.sh" "$here" "$work" last "$last_pt" "$last"
} > "$here/goal.txt"

[ "${SHIP:-0}" = 1 ] || exit 0
# the champion as the packaged agent BeClone-competition, the agent shipped now kept in
# results/agent-evaluation/competition-a2c-g6/, its own evaluation, and its totals beside those of the clone
# and of the agent it replaces (the A2C folder's ship.sh)
bash "$a2c/ship.sh" "$work" "$here" results/agent-evaluation/competition-a2c-g6 \
    results/agent-evaluation/competition-clone-bc/evaluation.txt
