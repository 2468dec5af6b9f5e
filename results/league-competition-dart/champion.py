"""The champion of a finished league and its checkpoint, as ``beclone league export`` picks it.

    python results/league-competition-dart/champion.py WORK

Prints ``NAME CHECKPOINT`` (the checkpoint's path inside WORK): the learned member with the best lowest
score against a scripted bot, then the higher rating (:func:`beclone.league.report.champion`).
"""

import sys
from pathlib import Path

from beclone.league.pool import Pool
from beclone.league.report import champion, member_rows
from beclone.league.state import load_state


def main(work: Path) -> int:
    best = champion(member_rows(work)[0])
    if best is None:
        print(f"champion.py: {work}: no learned member has played the scripted bots", file=sys.stderr)
        return 1
    member = Pool.from_list(load_state(work).members)[best["name"]]
    print(best["name"], work / member.checkpoint)
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1])))
