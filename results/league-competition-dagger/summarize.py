"""Each evaluated member's gauntlet, from a league folder's games/<member>/results.jsonl.

    python results/league-competition-dagger/summarize.py DIR

Per member (in the order they joined the pool): wins, draws and losses per map and opponent with the
member's result from each seat (seat 0 first), the distinct games (by digest), the wins per map, and the
worst-case win rate (the lowest share of games won against one opponent on one map). A last table is
the learning curve of that worst case over the members, with the opponent-map pairs won in every game.
Members with a sampled protocol evaluation (DIR/evaluation/sampled/<member>/) get the same tables for it.
"""

import json
import sys
from pathlib import Path

root = Path(sys.argv[1])
state = json.loads((root / "league.json").read_text())
members = [m["name"] for m in state["members"] if (root / "games" / m["name"] / "results.jsonl").is_file()]
scripted = {m["name"] for m in state["members"] if m["kind"] == "scripted"}


def summarize(name: str, path: Path, how: str) -> tuple:
    recs = [json.loads(x) for x in path.read_text().splitlines() if x.strip()]
    cells: dict[tuple[str, str], list[tuple[int, str]]] = {}
    for r in recs:
        seat = 0 if r["p0"] == name else 1
        opp = r["p1"] if seat == 0 else r["p0"]
        res = "W" if r["winner"] == seat else "D" if r["winner"] < 0 else "L"
        cells.setdefault((opp, r["map"]), []).append((seat, res))
    maps = sorted({m for _, m in cells})
    opps = list(dict.fromkeys(o for o, _ in cells))
    distinct = len({r["digest"] for r in recs})
    wins = sum(res == "W" for v in cells.values() for _, res in v)
    print(f"== {name}: {len(recs)} games, {distinct} distinct, {wins} won ({how})")
    width = max(len(o) for o in opps)
    print(f"  {'vs':<{width}}  " + "  ".join(f"{m:<22}" for m in maps))
    for o in opps:
        row = []
        for m in maps:
            v = sorted(cells.get((o, m), []))
            w, d, l_ = (sum(res == k for _, res in v) for k in "WDL")
            row.append(f"{w}-{d}-{l_} ({''.join(res for _, res in v)})".ljust(22))
        print(f"  {o:<{width}}  " + "  ".join(row))
    bots = {k: v for k, v in cells.items() if k[0] in scripted}  # the pool's scripted bots, not learned members
    per_map = []
    for m in maps:
        v = [res for (o, mm), lst in bots.items() if mm == m for _, res in lst]
        per_map.append(f"{m} {sum(x == 'W' for x in v)}/{len(v)}")
    worst = min(sum(res == "W" for _, res in v) / len(v) for v in bots.values())
    bad = sorted(f"{o} on {m}" for (o, m), v in bots.items() if sum(res == "W" for _, res in v) / len(v) == worst)
    print("  wins per map against the scripted bots: " + ", ".join(per_map))
    print(
        f"  worst case over the scripted bots: {worst:.0%} ({len(bad)} of {len(bots)} opponent-map pairs: {', '.join(bad)})\n"
    )
    full = sum(all(res == "W" for _, res in v) for v in bots.values())
    won = sum(res == "W" for v in bots.values() for _, res in v)
    n_bots = sum(len(v) for v in bots.values())
    return (name, worst, full, len(bots), won, n_bots, len(recs), distinct)


curve = [summarize(m, root / "games" / m / "results.jsonl", "greedy, the league's gauntlet") for m in members]
sampled = [m for m in members if (root / "evaluation" / "sampled" / m / "results.jsonl").is_file()]
sampled = [m for m in sampled if (root / "evaluation" / "sampled" / m / "results.jsonl").read_text().strip()]
for m in sampled:
    summarize(m, root / "evaluation" / "sampled" / m / "results.jsonl", "sampled, `league evaluate --modes sampled`")
print("learning curve over the scripted bots (worst-case win rate over opponent-map pairs, greedy gauntlets):")
for name, worst, full, pairs, won, n_bots, n, distinct in curve:
    print(
        f"  {name:<10} worst {worst:>4.0%}   pairs won in every game {full}/{pairs}   won {won}/{n_bots}"
        f"   (gauntlet {n} games, {distinct} distinct)"
    )
