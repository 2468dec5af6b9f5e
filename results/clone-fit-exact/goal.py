"""The goal's verdict per bot and map, from two gauntlets of one clone played from the maps' exact starts.

    python results/clone-fit-exact/goal.py EXACT EXACT20 [LABEL]

EXACT holds a gauntlet against every bot (6 games per bot and map, seats swapped); EXACT20 one of 20
games per map against the bots that draw random numbers. A pair (a bot on a map) is read from EXACT20
where that bot is there, else from EXACT; it meets the goal when the clone wins at least 90% of its
games (against a deterministic bot, every game: both seats). Prints one line per map, the games
against CoacAI and Mayari (with the count of distinct games), and the count of pairs that meet the
goal.
"""

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "dagger-exact"))
from pairs import pairs  # noqa: E402


def seats(folder: Path) -> dict[tuple[str, str, int], list[int]]:
    """Wins and games of the clone per (opponent, map, the clone's seat)."""
    out: dict[tuple[str, str, int], list[int]] = {}
    for line in (folder / "results.jsonl").read_text().splitlines():
        if line.strip():
            r = json.loads(line)
            seat = 0 if r["p0"] == "Clone" else 1
            won = out.setdefault((r["p1"] if seat == 0 else r["p0"], Path(r["map"]).stem, seat), [0, 0])
            won[0] += int(r["winner"] == seat)
            won[1] += 1
    return out


def main(argv: list[str]) -> int:
    (exact, exact_digests, _), (exact20, exact20_digests, _) = pairs(Path(argv[0])), pairs(Path(argv[1]))
    label = argv[2] if len(argv) > 2 else Path(argv[0]).name
    chosen = dict(exact)
    chosen.update(exact20)
    digests = dict(exact_digests)
    digests.update(exact20_digests)
    by_seat = seats(Path(argv[0]))
    by_seat.update(seats(Path(argv[1])))
    maps = sorted({m for _, m in chosen})
    met, failed = 0, []
    print(f"{label}: pairs that meet the goal (wins/games; EXACT20 for the bots in it)")
    for m in maps:
        row = sorted((o, w, n) for (o, mm), (w, n) in chosen.items() if mm == m)
        ok = [o for o, w, n in row if w >= 0.9 * n]
        met += len(ok)
        for o, w, n in row:
            if w < 0.9 * n:
                per_seat = ", ".join(f"seat {s} {by_seat[o, m, s][0]}/{by_seat[o, m, s][1]}" for s in (0, 1))
                failed.append(f"{o} on {m} {w}/{n} ({per_seat})")
        wins, games = sum(w for _, w, _ in row), sum(n for _, _, n in row)
        print(f"  {m:<22} {len(ok)} of {len(row)} pairs, {wins}/{games} games")
    for bot in ("CoacAI", "Mayari"):
        w, n = (sum(v[i] for (o, _), v in chosen.items() if o == bot) for i in (0, 1))
        k = sum(len(d) for (o, _), d in digests.items() if o == bot)
        print(f"  against {bot}: {w}/{n} games ({k} distinct)")
    total = [sum(v[i] for v in chosen.values()) for i in (0, 1)]
    print(
        f"  all: {met} of {len(chosen)} pairs, {total[0]}/{total[1]} games; short of the goal: "
        + ("; ".join(failed) or "none")
        + "\n"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
