"""One line per league member from the records of results/league-members-exact/run.sh.

    python results/league-members-exact/summarize.py results/league-members-exact

For each MEMBER-games.jsonl (benchmarks/agent.py --records): the member's wins of all games, per map,
against CoacAI and Mayari, the distinct games, and the bot-map pairs it won in at least 90% of their games.
"""

import json
import sys
from pathlib import Path

MEMBERS = ["bc", "bc-d1", "bc-d2", "bc-d3", "main-g1", "main-g2"]


def vs(games: list[dict], bot: str) -> str:
    """Wins of all games against ``bot``."""
    mine = [g for g in games if g["bot"] == bot]
    return f"{sum(1 for g in mine if g['outcome'] == 'win')}/{len(mine)}"


def main(folder: Path) -> int:
    head = f"{'member':<9}{'8x8A':>8}{'FourBases':>11}{'9x8':>8}{'all':>9}{'CoacAI':>8}{'Mayari':>8}{'distinct':>10}  pairs >= 90%"
    print(head)
    for m in MEMBERS:
        path = folder / f"{m}-games.jsonl"
        if not path.exists():
            continue
        games = [json.loads(x) for x in path.read_text().splitlines()[1:] if x.strip()]
        won = [g for g in games if g["outcome"] == "win"]
        per_map = {k: sum(1 for g in won if k in g["map"]) for k in ("8x8A", "FourBases", "NoWhereToRun")}
        n_map = {k: sum(1 for g in games if k in g["map"]) for k in per_map}
        pair: dict[tuple[str, str], list[int]] = {}
        for g in games:
            p = pair.setdefault((g["bot"], g["map"]), [0, 0])
            p[0] += g["outcome"] == "win"
            p[1] += 1
        good = sum(1 for w, n in pair.values() if w >= 0.9 * n)

        cells = [f"{per_map[k]}/{n_map[k]}" for k in per_map]
        print(
            f"{m:<9}{cells[0]:>8}{cells[1]:>11}{cells[2]:>8}{f'{len(won)}/{len(games)}':>9}{vs(games, 'CoacAI'):>8}"
            f"{vs(games, 'Mayari'):>8}{len({g['digest'] for g in games}):>10}  {good} of {len(pair)}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1])))
