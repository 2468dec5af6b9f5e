"""The learning curve of a league with A2C generations: its training games and every member's gauntlet.

    python results/league-competition-a2c/curve.py LEAGUE_DIR [--chunks | --most-pairs]

Training (the league's ``league.json`` history), one line per generation: the A2C steps at its end,
its chunks and training games, and the learner's score (win 1, draw 1/2) against CoacAI, Mayari and
the other scripted bots, each the mean over the generation's chunks of the chunk's score (the other
bots: the mean over them). The learner samples its actions there.

Gauntlets (``games/<member>/results.jsonl``), one line per member in the order they joined: the
games it won, the bot-map pairs it won in every game, its worst pair (the lowest share of games won
against one bot on one map) and the games won against CoacAI and Mayari. Gauntlet members play their
likeliest actions from the maps' exact starts; the first member is the BC start of the A2C learner.

``--chunks`` prints instead one line per training chunk: its steps, games, score against CoacAI and
Mayari, and the last update's KL to the BC member, entropy and value loss, the mean length of its
games and its seconds; then the totals over the chunks (steps, games, seconds of training, steps per
second of it).

``--most-pairs`` prints instead the name and checkpoint of the learned member whose gauntlet wins the
most bot-map pairs in every game (the first to join, on a tie).
"""

import json
import sys
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "dagger-exact"))
from pairs import pairs  # noqa: E402


def training(state: dict) -> list[str]:
    """Per generation: its last step count, its chunks, and the mean over its chunks of each chunk's score
    against CoacAI, Mayari and the other bots (a chunk's history entry keeps its score per opponent)."""
    rows: dict[int, dict] = {}
    for h in state["history"]:
        if h.get("role") != "main":
            continue
        g = rows.setdefault(h["generation"], {"steps": 0, "chunks": 0, "games": 0, "score": defaultdict(list)})
        g["steps"] = h["steps"]
        g["chunks"] += 1
        g["games"] += h["games"]
        others = [rate for opp, rate in h["win_rate"].items() if opp not in ("CoacAI", "Mayari")]
        for key in ("CoacAI", "Mayari"):
            if key in h["win_rate"]:
                g["score"][key].append(h["win_rate"][key])
        if others:
            g["score"]["others"].append(sum(others) / len(others))
    out = ["generation  steps at end  chunks  games  vs CoacAI  vs Mayari  vs the others"]
    for gen in sorted(rows):
        r = rows[gen]
        cells = [f"{sum(v) / len(v):.2f}" if (v := r["score"].get(k)) else "-" for k in ("CoacAI", "Mayari", "others")]
        out.append(
            f"{gen:<10}  {r['steps']:<12}  {r['chunks']:<6}  {r['games']:<5}  {cells[0]:<9}  {cells[1]:<9}  {cells[2]}"
        )
    return out


def gauntlet(folder: Path, member: str) -> str:
    table, _, _ = pairs(folder, member)  # (opponent, map) -> [won, games]
    won = sum(w for w, _ in table.values())
    games = sum(n for _, n in table.values())
    full = sum(w == n for w, n in table.values())
    worst = min(w / n for w, n in table.values())
    winners = {b: sum(w for (o, _), (w, _) in table.items() if o == b) for b in ("CoacAI", "Mayari")}
    totals = {b: sum(n for (o, _), (_, n) in table.items() if o == b) for b in ("CoacAI", "Mayari")}
    return (
        f"{member:<10}  {won:>3}/{games:<5}  {full:>2}/{len(table):<11}  {worst:>4.0%}        "
        f"{winners['CoacAI']}/{totals['CoacAI']:<9}  {winners['Mayari']}/{totals['Mayari']}"
    )


def chunks(state: dict) -> list[str]:
    out = ["chunk  steps    games  vs CoacAI  vs Mayari  kl     entropy  value loss  mean length  seconds"]
    for h in state["history"]:
        if h.get("role") != "main":
            continue
        rate = {k: f"{h['win_rate'][k]:.2f}" if k in h["win_rate"] else "-" for k in ("CoacAI", "Mayari")}
        out.append(
            f"{h['chunk']:<5}  {h['steps']:<7}  {h['games']:<5}  {rate['CoacAI']:<9}  {rate['Mayari']:<9}  "
            f"{h.get('losses/kl', 0.0):<5.3f}  {h.get('losses/entropy', 0.0):<7.3f}  {h.get('losses/value_loss', 0.0):<10.3f}  "
            f"{h.get('episode_length', 0.0):<11.0f}  {h['seconds']:.0f}"
        )
    main = [h for h in state["history"] if h.get("role") == "main"]
    if main:
        seconds = sum(h["seconds"] for h in main)
        out.append(
            f"all {len(main)} chunks: {main[-1]['steps']} steps, {sum(h['games'] for h in main)} games "
            f"({sum(h.get('distinct_games') or 0 for h in main)} distinct within their chunks), "
            f"{seconds:.0f} s of training, {main[-1]['steps'] / seconds:.0f} steps/s"
        )
    return out


def judged(folder: Path, state: dict) -> list[dict]:
    """The learned members that have a gauntlet, in the order they joined."""
    games = folder / "games"
    return [
        m for m in state["members"] if m.get("kind") != "scripted" and (games / m["name"] / "results.jsonl").is_file()
    ]


def main(argv: list[str]) -> int:
    folder = Path(argv[0])
    state = json.loads((folder / "league.json").read_text())
    if "--chunks" in argv[1:]:
        print("\n".join(chunks(state)))
        return 0
    if "--most-pairs" in argv[1:]:
        full = {
            m["name"]: sum(w == n for w, n in pairs(folder / "games" / m["name"], m["name"])[0].values())
            for m in judged(folder, state)
        }
        best = next(m for m in judged(folder, state) if full[m["name"]] == max(full.values()))
        print(best["name"], folder / best["checkpoint"])
        return 0
    lines = ["training games (the learner samples its actions)", *training(state), ""]
    lines.append("gauntlets (greedy, exact starts, 6 games per bot and map, seats swapped)")
    lines.append("member      won         pairs all won  worst pair  CoacAI     Mayari")
    for m in judged(folder, state):
        lines.append(gauntlet(folder / "games" / m["name"], m["name"]))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
