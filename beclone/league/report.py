"""What a league folder shows: ``beclone league status`` text and ``beclone league report`` files.

Everything is rebuilt from the folder: the state (members, payoff, history,
ratings after each gauntlet) and the stored evaluation games (``DIR/games/``,
and ``DIR/evaluation/`` for the protocol); it reads the league's state, never
the scheduler. Ratings are the tournament code's batch Bradley-Terry fit over
the distinct games (the last entry of the state's rating list; the report
refits them from the games).

``beclone league report DIR`` writes ``DIR/report/``:

=================  ====================================================================
 file               content
=================  ====================================================================
 ``report.md``      members (kind, generation, step, rating with 95% interval, games,
                    score, resources returned per game), each member's W-D-L and score
                    against every scripted bot, the ratings after each gauntlet, the
                    main agent's training curve by chunk, the current opponent mix,
                    each learned member's score per map and opponent (when the league
                    has several maps),
                    and the evaluation protocol of every member ``league evaluate``
                    played (greedy and sampled, per seat, trained and unseen maps,
                    distinct games; :mod:`beclone.league.evaluation`)
 ``ratings.png``    the rating (with its interval) of the BC start and every main
                    snapshot by generation, scripted bots as dashed lines; beside it
                    the resources returned per game against scripted members
 ``payoff.png``     the payoff matrix of all evaluation games: row's score against column
 ``training.png``   the main agent's training games by chunk: score and returned resources
 ``summary.json``   the tables above as data, with the evaluation protocol's
=================  ====================================================================
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from beclone.league.evaluation import (
    best_start,
    league_ratings,
    league_records,
    opening_problem,
    protocol_lines,
    protocol_summary,
    stored_protocol,
)
from beclone.league.payoff import Payoff
from beclone.league.pool import Pool
from beclone.league.sampling import exploiter_mix, main_mix
from beclone.league.state import load_state, stored_plan, write_atomic, write_json_atomic
from beclone.tournament.results import distinct, game_key


def _score(rec: dict[str, Any], seat: int) -> float:
    w = rec["winner"]
    return 0.5 if w == -1 else (1.0 if w == seat else 0.0)


def member_rows(folder: Path) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """One row per member (with evaluation figures), and the evaluation game records."""
    state = load_state(folder)
    plan = stored_plan(folder)
    records = league_records(Path(folder) / "games")
    ratings = league_ratings(plan, Path(folder) / "games") if records else {}
    pool = Pool.from_list(state.members)
    scripted = [m.name for m in pool.scripted()]
    rows = []
    for m in pool:
        games = wins = draws = 0
        points = 0.0
        returned: list[float] = []
        returned_vs_scripted: list[float] = []
        by_seat: list[list[float]] = [[], []]  # returned per game against scripted members, by seat
        vs: dict[str, list[int]] = {b: [0, 0, 0] for b in scripted if b != m.name}
        keys: set[tuple[str, str, str]] = set()
        unknown = 0
        vs_keys: dict[str, set[tuple[str, str, str]]] = {b: set() for b in vs}
        vs_unknown: dict[str, int] = dict.fromkeys(vs, 0)
        by_map: dict[str, dict[str, list[int]]] = {}  # map -> opponent -> [w, d, l]
        for r in records:
            for seat in (0, 1):
                if r[f"p{seat}"] != m.name or r[f"p{1 - seat}"] == m.name:
                    continue
                s = _score(r, seat)
                key = game_key(r)
                if key is None:
                    unknown += 1
                else:
                    keys.add(key)
                games += 1
                points += s
                wins += s == 1.0
                draws += s == 0.5
                players = r.get("players") or []
                if len(players) == 2:
                    returned.append(float(players[seat].get("returned", 0)))
                other = r[f"p{1 - seat}"]
                cell = by_map.setdefault(str(r.get("map", "")), {}).setdefault(other, [0, 0, 0])
                cell[0 if s == 1.0 else (1 if s == 0.5 else 2)] += 1
                if other in vs:
                    vs[other][0 if s == 1.0 else (1 if s == 0.5 else 2)] += 1
                    if key is None:
                        vs_unknown[other] += 1
                    else:
                        vs_keys[other].add(key)
                    if len(players) == 2:
                        returned_vs_scripted.append(float(players[seat].get("returned", 0)))
                        by_seat[seat].append(float(players[seat].get("returned", 0)))
        rt = ratings.get(m.name, {})
        rows.append(
            {
                "name": m.name,
                "kind": m.kind,
                "role": m.role,
                "generation": m.generation,
                "parent": m.parent,
                "step": m.step,
                "rating": rt.get("rating"),
                "ci95": rt.get("ci95"),
                "games": games,
                "distinct": len(keys),  # distinct games among those with a digest
                "unknown": unknown,  # games without a digest (an older folder): not told apart
                "score": points / games if games else None,
                "wins": wins,
                "draws": draws,
                "returned": sum(returned) / len(returned) if returned else None,
                "returned_vs_scripted": sum(returned_vs_scripted) / len(returned_vs_scripted)
                if returned_vs_scripted
                else None,
                "returned_vs_scripted_seat": [sum(x) / len(x) if x else None for x in by_seat],
                "vs_scripted": {b: {"w": c[0], "d": c[1], "l": c[2]} for b, c in vs.items()},
                "vs_scripted_distinct": {b: [len(vs_keys[b]), vs_unknown[b]] for b in vs},
                "by_map": {
                    mp: {o: {"w": c[0], "d": c[1], "l": c[2]} for o, c in sorted(opps.items())}
                    for mp, opps in sorted(by_map.items())
                },
            }
        )
    return rows, records


def map_table(row: dict[str, Any]) -> tuple[list[str], list[list[str]]]:
    """A member's evaluation games by map: header (opponent, then one column per map) and rows.

    A cell is the score (wins + half the draws) against that opponent on that map,
    with W-D-L; ``-`` where they did not meet there.
    """
    maps = sorted(row["by_map"])
    opponents = sorted({o for per in row["by_map"].values() for o in per})
    rows = []
    for o in opponents:
        cells = [o]
        for mp in maps:
            c = row["by_map"][mp].get(o)
            n = sum(c.values()) if c else 0
            cells.append(f"{100 * (c['w'] + 0.5 * c['d']) / n:.0f}% ({c['w']}-{c['d']}-{c['l']})" if n else "-")
        rows.append(cells)
    return ["vs", *maps], rows


def worst_pair(row: dict[str, Any]) -> dict[str, Any] | None:
    """A member's win rate in its worst (scripted bot, map) pair, and how many pairs it won every game of.

    ``{"rate", "pairs", "swept", "won", "games", "worst": [(bot, map), ...]}`` over its games
    against the scripted members, map by map; None when it met none.
    """
    scripted = set(row["vs_scripted"])
    cells = [(o, mp, c) for mp, per in row["by_map"].items() for o, c in per.items() if o in scripted]
    cells = [(o, mp, c, n) for o, mp, c in cells if (n := c["w"] + c["d"] + c["l"])]
    if not cells:
        return None
    rates = {(o, mp): c["w"] / n for o, mp, c, n in cells}
    low = min(rates.values())
    return {
        "rate": low,
        "pairs": len(cells),
        "swept": sum(c["w"] == n for _, _, c, n in cells),
        "won": sum(c["w"] for _, _, c, _ in cells),
        "games": sum(n for *_, n in cells),
        "worst": sorted(k for k, v in rates.items() if v == low),
    }


WORST_CASE_HEADER = ["member", "won", "worst pair", "pairs won in every game", "worst pairs"]


def worst_case_rows(rows: list[dict[str, Any]], shown: int | None = None) -> list[list[str]]:
    """The learning curve of the worst case, one row of :data:`WORST_CASE_HEADER` per learned member,
    in the order they joined the pool; ``shown`` caps the worst pairs named in a row."""
    table = []
    for r in rows:
        w = worst_pair(r) if r["kind"] != "scripted" else None
        if w is None:
            continue
        names = [f"{o} on {mp}" for o, mp in w["worst"]]
        pairs = ", ".join(names[:shown]) + (
            f" and {len(names) - shown} more" if shown is not None and len(names) > shown else ""
        )
        table.append(
            [r["name"], f"{w['won']}/{w['games']}", f"{100 * w['rate']:.0f}%", f"{w['swept']}/{w['pairs']}", pairs]
        )
    return table


def curve_lines(rows: list[dict[str, Any]]) -> list[str]:
    """The worst-case curve as ``league status`` prints it (at most 3 worst pairs named per member)."""
    table = worst_case_rows(rows, shown=3)
    if not table:
        return []
    return [
        "worst case against the scripted bots (wins in the worst bot-map pair), member by member:",
        *("  " + x for x in _table(WORST_CASE_HEADER, table)),
    ]


def worst_scripted_score(row: dict[str, Any]) -> float | None:
    """A member's lowest score (wins + half the draws) against any scripted bot it met, or None."""
    scores = [(c["w"] + 0.5 * c["d"]) / n for c in row["vs_scripted"].values() if (n := sum(c.values()))]
    return min(scores) if scores else None


def champion(rows: list[dict[str, Any]]) -> dict[str, Any] | None:
    """The strongest learned member against the scripted pool: best worst-case score, then rating.

    Among the BC members (the BC start and its DAgger rounds) and the main agent's
    snapshots, the one whose lowest score against a scripted bot is highest (ties:
    the higher rating, then the later one); None when none has met a scripted bot.
    The same rule picks the BC member the learners start from.
    """
    cands = [
        r
        for r in rows
        if (r["kind"] == "bc" or (r["kind"] == "snapshot" and r["role"] == "main"))
        and worst_scripted_score(r) is not None
    ]
    if not cands:
        return None
    scores = {
        r["name"]: {b: (c["w"] + 0.5 * c["d"]) / n for b, c in r["vs_scripted"].items() if (n := sum(c.values()))}
        for r in cands
    }
    scripted = sorted({b for v in scores.values() for b in v})
    name = best_start([r["name"] for r in cands], scores, scripted, {r["name"]: r["rating"] for r in cands})
    return next(r for r in cands if r["name"] == name)


def _champion_line(rows: list[dict[str, Any]]) -> str:
    c = champion(rows)
    if c is None:
        return "champion: none yet (no learned member has played the scripted bots)"
    return (
        f"champion: {c['name']} (lowest score against a scripted bot {100 * worst_scripted_score(c):.0f}%, "
        f"rating {_fmt(c['rating'])})"
    )


def _start_lines(state: Any, prefix: str) -> list[str]:
    """Which BC member the learners started from, when there was a choice (DAgger rounds)."""
    bcs = [m["name"] for m in state.members if m["kind"] == "bc"]
    if len(bcs) < 2:
        return []
    if not state.start:
        return [f"{prefix}BC members {', '.join(bcs)}; the learners' start is chosen after the last one"]
    return [
        f"{prefix}the learners started from {state.start}, of the BC members {', '.join(bcs)} "
        "(the best lowest score against a scripted bot)"
    ]


def current_mixes(folder: Path) -> dict[str, dict[str, Any]]:
    """The opponent mix each learner would draw from now (from the pool and the decayed payoff).

    None in a league whose plan has no A2C generations: no learner draws opponents there.
    """
    state = load_state(folder)
    plan = stored_plan(folder)
    if plan.league.generations == 0:
        return {}
    pool = Pool.from_list(state.members)
    payoff = Payoff.from_dict(state.payoff) if state.payoff else Payoff(plan.league.payoff_decay)
    out = {}
    if "main" in state.learners:
        out["main"] = main_mix(
            plan.mix, "main", pool, payoff, latest="self", max_snapshots=plan.pool.max_snapshots
        ).to_dict()
    if "exploiter" in state.learners and pool.snapshots("main"):
        out["exploiter"] = exploiter_mix(plan.exploiter, "exploiter", pool, payoff).to_dict()
    return out


def _distinct_text(n: int, unknown: int) -> str:
    """``"3 distinct"``, ``"3 distinct + 2 unknown"`` or ``"distinct unknown"`` (records without digests)."""
    if unknown and not n:
        return "distinct unknown"
    return f"{n} distinct" + (f" + {unknown} unknown" if unknown else "")


def _distinct_cell(n: int, unknown: int) -> str:
    if unknown and not n:
        return "?"
    return str(n) + (f" + {unknown}?" if unknown else "")


def _fmt(x: Any, spec: str = ".0f", empty: str = "-") -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return empty
    return format(x, spec)


def _table(header: list[str], rows: list[list[str]]) -> list[str]:
    widths = [max(len(h), *(len(r[i]) for r in rows)) if rows else len(h) for i, h in enumerate(header)]
    out = ["  ".join(h.ljust(w) for h, w in zip(header, widths))]
    out += ["  ".join(c.ljust(w) for c, w in zip(r, widths)) for r in rows]
    return out


def status_text(folder: Path) -> str:
    """What ``beclone league status DIR`` prints."""
    folder = Path(folder)
    state = load_state(folder)
    plan = stored_plan(folder)
    rows, _ = member_rows(folder)
    payoff = Payoff.from_dict(state.payoff) if state.payoff else Payoff()
    lines = [
        f"league {plan.league.name} in {folder}",
        f"stage {state.stage}, generation {state.generation} of {plan.league.generations}, "
        f"{state.elapsed_s:.0f} s run so far",
    ]
    for role, ls in state.learners.items():
        lines.append(f"learner {role}: {ls.steps} steps in {ls.chunk} chunks, weights {ls.checkpoint}")
    lines += _start_lines(state, "")
    lines.append("")
    header = [
        "member",
        "kind",
        "gen",
        "step",
        "rating",
        "95%",
        "games",
        "distinct",
        "score",
        "returned",
        "train games",
        "train win",
    ]
    table = []
    for r in rows:
        tg = payoff.games("main", r["name"])
        table.append(
            [
                r["name"],
                r["kind"] if r["kind"] != "snapshot" else r["role"],
                str(r["generation"]) if r["kind"] == "snapshot" else "-",
                str(r["step"]) if r["kind"] == "snapshot" else "-",
                _fmt(r["rating"]),
                "±" + _fmt(r["ci95"]) if r["ci95"] is not None else "-",
                str(r["games"]),
                _distinct_cell(r["distinct"], r["unknown"]),
                _fmt(None if r["score"] is None else 100 * r["score"], ".0f") + ("%" if r["score"] is not None else ""),
                _fmt(r["returned"], ".1f"),
                _fmt(tg, ".1f") if tg else "0",
                _fmt(100 * payoff.win_rate("main", r["name"]), ".0f") + "%" if tg else "-",
            ]
        )
    lines += _table(header, table)
    lines.append(
        "(rating: Elo scale over the distinct games, anchored at the first scripted member; distinct: games "
        "not repeating another move for move, ?: without a digest; train: decayed counts of the main agent)"
    )
    lines.append(_champion_line(rows))
    best = champion(rows)
    if best is not None and len(best["by_map"]) > 1:
        header, table = map_table(best)
        lines += ["", f"{best['name']} by map (score, W-D-L):", *("  " + x for x in _table(header, table))]
    curve = curve_lines(rows)
    if curve:
        lines += ["", *curve]
    for role, mix in current_mixes(folder).items():
        lines.append("")
        lines.append(f"opponent mix of {role}:")
        for b in mix["branches"]:
            cands = ", ".join(f"{c} {100 * p:.1f}%" for c, p in b["candidates"].items())
            lines.append(f"  {b['name']:<10} {100 * b['share']:5.1f}%  {cands}")
        probs = sorted(mix["probabilities"].items(), key=lambda kv: -kv[1])
        lines.append("  overall    " + ", ".join(f"{c} {100 * p:.1f}%" for c, p in probs))
    return "\n".join(lines)


# ------------------------------------------------------------------ the report files


def _ratings_png(rows: list[dict[str, Any]], start: str = "bc") -> bytes:
    import io

    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    line = [r for r in rows if r["name"] == start or (r["kind"] == "snapshot" and r["role"] == "main")]
    line.sort(key=lambda r: r["generation"])
    others = [r for r in rows if r["kind"] == "bc" and r["name"] != start]  # DAgger rounds not chosen as the start
    ex = [r for r in rows if r["kind"] == "snapshot" and r["role"] == "exploiter"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    try:
        ax = axes[0]
        pts = [r for r in line if r["rating"] is not None]
        if pts:
            ax.errorbar(
                [r["generation"] for r in pts],
                [r["rating"] for r in pts],
                yerr=[r["ci95"] or 0 for r in pts],
                marker="o",
                capsize=3,
                label=f"main (generation 0 = its start, {start})",
            )
        pts = [r for r in others if r["rating"] is not None]
        if pts:
            ax.errorbar(
                [0] * len(pts),
                [r["rating"] for r in pts],
                yerr=[r["ci95"] or 0 for r in pts],
                marker="o",
                linestyle="none",
                mfc="none",
                capsize=3,
                label="other BC members (" + ", ".join(r["name"] for r in pts) + ")",
            )
        pts = [r for r in ex if r["rating"] is not None]
        if pts:
            ax.errorbar(
                [r["generation"] for r in pts],
                [r["rating"] for r in pts],
                yerr=[r["ci95"] or 0 for r in pts],
                marker="s",
                linestyle=":",
                capsize=3,
                label="main exploiter",
            )
        for r in rows:
            if r["kind"] == "scripted" and r["rating"] is not None:
                ax.axhline(r["rating"], linestyle="--", linewidth=0.8, color="grey")
                ax.annotate(r["name"], (0, r["rating"]), fontsize=7, color="grey", va="bottom")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_xlabel("generation")
        ax.set_ylabel("rating (Elo scale, 95% interval)")
        ax.set_title("ratings by generation")
        ax.legend(fontsize=8)
        ax = axes[1]
        pts = [r for r in line if r["returned_vs_scripted"] is not None]
        if pts:
            ax.plot([r["generation"] for r in pts], [r["returned_vs_scripted"] for r in pts], marker="o", label="both")
            for seat, mk in ((0, "^"), (1, "v")):
                sp = [r for r in pts if r["returned_vs_scripted_seat"][seat] is not None]
                ax.plot(
                    [r["generation"] for r in sp],
                    [r["returned_vs_scripted_seat"][seat] for r in sp],
                    marker=mk,
                    linestyle=":",
                    label=f"seat {seat}",
                )
            ax.legend(fontsize=8)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_xlabel("generation")
        ax.set_ylabel("resources returned per game")
        ax.set_title("harvest against the scripted members")
        fig.tight_layout()
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=110)
    finally:
        plt.close(fig)
    return buf.getvalue()


def _training_png(history: list[dict[str, Any]]) -> bytes:
    import io

    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    main = [h for h in history if h["role"] == "main"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.0))
    try:
        xs, ys = [], []
        for h in main:
            pool_scores = [v for k, v in h["win_rate"].items() if k != "self"]
            if pool_scores:
                xs.append(h["steps"])
                ys.append(sum(pool_scores) / len(pool_scores))
        axes[0].plot(xs, ys, marker=".")
        axes[0].set_ylim(-0.05, 1.05)
        axes[0].set_xlabel("main agent steps")
        axes[0].set_ylabel("score against pool opponents (chunk mean)")
        pts = [(h["steps"], h["returned"]) for h in main if "returned" in h]
        if pts:
            axes[1].plot(*zip(*pts), marker=".")
        axes[1].set_xlabel("main agent steps")
        axes[1].set_ylabel("resources returned per training game")
        fig.tight_layout()
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=110)
    finally:
        plt.close(fig)
    return buf.getvalue()


def maps_text(plan) -> str:
    """The league's maps, each with its cycle limit when the maps do not all play to one."""
    limits = plan.maps_max_cycles()
    if len(set(limits)) == 1:
        return f"{', '.join(plan.league.maps)} (games to {limits[0]} cycles)"
    return ", ".join(f"{m} ({c} cycles)" for m, c in zip(plan.league.maps, limits))


def write_report(folder: Path) -> list[Path]:
    """Write ``DIR/report/`` (see the module docstring) and return the files written."""
    from beclone.tournament.report import heatmap_png
    from beclone.tournament.summary import summarize

    folder = Path(folder)
    state = load_state(folder)
    plan = stored_plan(folder)
    rows, records = member_rows(folder)
    out = folder / "report"
    written: list[Path] = []
    scripted = [r["name"] for r in rows if r["kind"] == "scripted"]

    md = [f"# League {plan.league.name}", ""]
    md.append(
        f"Stage `{state.stage}`, generation {state.generation} of {plan.league.generations}; "
        f"{state.elapsed_s:.0f} s of running; maps {maps_text(plan)}; "
        f"representation `{plan.a2c.representation}`; {len(records)} evaluation games "
        f"({plan.evaluation.games} per pairing and map, seats swapped), {_distinct_text(*distinct(records))}."
    )
    for role, ls in state.learners.items():
        md.append(f"- learner `{role}`: {ls.steps} steps in {ls.chunk} chunks")
    md += _start_lines(state, "- ")
    md += ["", "## Members", ""]
    md.append(
        "| member | kind | gen | step | rating | 95% | games | distinct | W-D-L | score | returned/game "
        "| vs scripted: seat 0 | seat 1 |"
    )
    md.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        md.append(
            f"| {r['name']} | {r['kind'] if r['kind'] != 'snapshot' else r['role']} "
            f"| {r['generation'] if r['kind'] == 'snapshot' else '-'} | {r['step'] if r['kind'] == 'snapshot' else '-'} "
            f"| {_fmt(r['rating'])} | ±{_fmt(r['ci95'])} | {r['games']} | {_distinct_cell(r['distinct'], r['unknown'])} "
            f"| {r['wins']}-{r['draws']}-{r['games'] - r['wins'] - r['draws']} "
            f"| {_fmt(None if r['score'] is None else 100 * r['score'])}% | {_fmt(r['returned'], '.1f')} "
            f"| {_fmt(r['returned_vs_scripted_seat'][0], '.1f')} | {_fmt(r['returned_vs_scripted_seat'][1], '.1f')} |"
        )
    md += [
        "",
        "Ratings: Bradley-Terry on the Elo scale over the distinct evaluation games (a game repeated move for "
        f"move counts once), anchored at `{plan.pool.scripted[0]}` = 0.",
    ]
    if scripted:
        md += ["", "## Against the scripted bots", ""]
        md.append("| member | " + " | ".join(scripted) + " |")
        md.append("|---|" + "---|" * len(scripted))
        for r in rows:
            if r["kind"] == "scripted":
                continue
            cells = []
            for b in scripted:
                c = r["vs_scripted"].get(b)
                n = sum(c.values()) if c else 0
                dn = _distinct_text(*r["vs_scripted_distinct"][b]) if n else ""
                cells.append(
                    f"{100 * (c['w'] + 0.5 * c['d']) / n:.0f}% ({c['w']}-{c['d']}-{c['l']}, {dn})" if n else "-"
                )
            md.append(f"| {r['name']} | " + " | ".join(cells) + " |")
        md += [
            "",
            "Score (wins + half the draws), W-D-L and how many distinct games they are (games repeated move for "
            "move count once there). The " + _champion_line(rows) + ".",
        ]
    learned = [r for r in rows if r["kind"] != "scripted" and r["by_map"]]
    if learned and len({mp for r in learned for mp in r["by_map"]}) > 1:
        md += ["", "## By map", ""]
        md.append(
            "Each learned member's evaluation games on each map: score (wins + half the draws) and W-D-L "
            "against every opponent it met there."
        )
        for r in learned:
            header, table = map_table(r)
            md += ["", f"`{r['name']}`:", "", "| " + " | ".join(header) + " |", "|---" * len(header) + "|"]
            md += ["| " + " | ".join(cells) + " |" for cells in table]
    worst = worst_case_rows(rows)
    if worst:
        md += ["", "## Worst case", ""]
        md.append(
            "Each learned member's win rate in its worst pair of scripted bot and map (a draw is not a win), "
            "the pairs whose every game it won, and its wins against the scripted bots, in the order the "
            "members joined: the learning curve of the worst case."
        )
        md += ["", "| " + " | ".join(WORST_CASE_HEADER) + " |", "|---" * len(WORST_CASE_HEADER) + "|"]
        md += ["| " + " | ".join(cells) + " |" for cells in worst]
    ev = plan.evaluation
    md += [
        "",
        f"Gauntlets: learned members {'greedy' if ev.greedy else 'sampled'} on the maps they trained on, "
        + (f"games opened by {ev.opening} cycles of random play." if ev.opening else "games from the map's start.")
        + (f" {opening_problem(plan).split(': ', 1)[1]}." if opening_problem(plan) else ""),
    ]
    md += ["", "## Evaluation protocol", ""]
    protocol = stored_protocol(folder)
    if protocol:
        md.append(
            "Each learned member evaluated by `beclone league evaluate`: greedy and sampled play, each seat apart, "
            "the maps it trained on apart from maps it never saw, and the distinct games behind every figure."
        )
        for member, by_mode in protocol.items():
            md += ["", *protocol_lines(member, by_mode, plan)]
    else:
        md.append("None played yet: `beclone league evaluate DIR --member champion` plays it (see the README).")
    md += ["", "## Ratings after each gauntlet", ""]
    for entry in state.ratings:
        top = sorted(entry["ratings"].items(), key=lambda kv: -kv[1]["rating"])
        md.append(
            f"- after `{entry['after']}` (generation {entry['generation']}): "
            + ", ".join(f"{n} {v['rating']:.0f}±{v['ci95']:.0f}" for n, v in top)
        )
    mixes = current_mixes(folder)
    md += ["", "## Opponent mix now", ""] if mixes else []
    for role, mix in mixes.items():
        probs = sorted(mix["probabilities"].items(), key=lambda kv: -kv[1])
        md.append(f"- `{role}`: " + ", ".join(f"{c} {100 * p:.1f}%" for c, p in probs))
    md += [
        "",
        "## Figures",
        "",
        "![ratings](ratings.png)",
        "",
        "![payoff](payoff.png)",
        "",
        "![training](training.png)",
    ]

    out.mkdir(parents=True, exist_ok=True)
    write_atomic(out / "ratings.png", _ratings_png(rows, state.start or "bc"))
    write_atomic(out / "training.png", _training_png(state.history))
    written += [out / "ratings.png", out / "training.png"]
    if records:
        order = [r["name"] for r in rows if r["games"]]
        write_atomic(out / "payoff.png", heatmap_png(summarize(records, order, anchor=None)))
        written.append(out / "payoff.png")
    write_atomic(out / "report.md", "\n".join(md) + "\n")
    summary = {
        "members": rows,
        "mix": current_mixes(folder),
        "protocol": {m: protocol_summary(m, by_mode, plan) for m, by_mode in protocol.items()},
    }
    write_json_atomic(out / "summary.json", json.loads(json.dumps(summary)))
    written += [out / "report.md", out / "summary.json"]
    return written
