"""What each game's random opening left the gauntlet's seat doing, beside how the game ended.

    python results/experts-competition-v3-opening/openings.py RESULTS.jsonl [GAUNTLET]

RESULTS.jsonl is a tournament's results (every record names its seed and opening); GAUNTLET
(default CompetitionExpert) the participant looked at. Each game's opening is played again on its
own: during the opening both seats are played by the opening's seeded random players whatever the
participants, so the state at its last cycle is the game's. Printed per map and opponent group
(CoacAI and Mayari; the others): wins-draws-losses of the games whose opening left the seat
building a barracks (all the starting money of a one-worker base on these maps), training a worker,
or neither.
"""

from __future__ import annotations

import collections
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from beclone.match import Match  # noqa: E402
from beclone.policy import make_policy  # noqa: E402


def opened_with(record: dict, seat: int) -> str:
    """``barracks``, ``worker`` or ``nothing``: what the seat's units were producing when the opening ended."""
    m = Match(
        record["map_path"],
        (make_policy("Idle"), make_policy("Idle")),
        max_cycles=record["max_cycles"],
        utt=2,
        conflicts="cancel-both",
        seed=record["seed"],
        opening=record["opening"],
    )
    while m.gs.time < record["opening"]:
        m.cycle_step([None, None])
    view = m.views[seat]
    making = set()
    for u in view.my_units():
        a = view.action_of(u)
        if a is not None and a[0].unit_type is not None:
            making.add(a[0].unit_type)
    return "barracks" if "Barracks" in making else ("worker" if "Worker" in making else "nothing")


def main() -> int:
    path = sys.argv[1]
    me = sys.argv[2] if len(sys.argv) > 2 else "CompetitionExpert"
    table: dict[tuple[str, str, str], collections.Counter] = collections.defaultdict(collections.Counter)
    records = [json.loads(x) for x in Path(path).read_text().splitlines() if x.strip()]
    for r in records:
        seat = 0 if r["p0"] == me else 1
        opp = r["p1"] if seat == 0 else r["p0"]
        group = "CoacAI, Mayari" if opp in ("CoacAI", "Mayari") else "the others"
        outcome = "W" if r["winner"] == seat else ("D" if r["winner"] == -1 else "L")
        table[r["map"], group, opened_with(r, seat)][outcome] += 1
    print(f"$ python results/experts-competition-v3-opening/openings.py {' '.join(sys.argv[1:])}")
    print(f"{len(records)} games of {me}; W-D-L by what its opening left it producing")
    print()
    print(f"{'map':<22}{'opponents':<16}{'opening':<10}{'games':>6}   W-D-L")
    for (game_map, group, opened), c in sorted(table.items()):
        n = sum(c.values())
        print(f"{game_map:<22}{group:<16}{opened:<10}{n:>6}   {c['W']}-{c['D']}-{c['L']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
