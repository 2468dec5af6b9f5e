"""Tournament reports, rebuilt from a run folder: ``report.md``, ``report.html`` and ``crosstable.png``.

Inputs are ``results.jsonl`` (the games) and, when present, ``config.json`` (the
configuration echo and the schedule: records of games that are not in the
schedule, left over from an earlier configuration, are left out and counted).
Without ``config.json`` the report is built from the results alone.

Sections, in order:

1. Configuration: participants with spec, arguments and version (package
   version, or sha256 of a checkpoint/file), maps with cycle limits, games per
   pairing per map, seeds, rules and limits.
2. Standings: games, wins, draws, losses, score %, and the Bradley-Terry/Elo
   rating with its 95% interval from one batch fit over the distinct games
   (see ratings.py): a game played again move for move (the same digest, see
   results.py) carries the weight of one.
3. Crosstables of score % with W-D-L: overall, row participant in seat 0,
   row participant in seat 1, then per map.
4. Reliability: average game length, crashes, timeouts, games lost to invalid
   output, illegal actions, mean and max decision time per participant.
5. Pairings: observed score and the model's win probability with its 95% interval.

``report.html`` is self-contained: inline CSS and the heatmap embedded as a
base64 PNG, no external resources.
"""

from __future__ import annotations

import base64
import html
import io
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from beclone.tournament.ratings import Ratings, fit_ratings
from beclone.tournament.results import (
    ResultsError,
    distinct,
    game_key,
    games_for_rating,
    read_results,
    score,
    write_text_atomic,
)


@dataclass
class Line:
    """Wins, draws and losses of one participant in some set of games, and how many distinct games they are."""

    w: int = 0
    d: int = 0
    l: int = 0  # noqa: E741
    keys: set = field(default_factory=set)  # game keys (results.game_key) of the games with a digest
    unknown: int = 0  # games without a digest

    @property
    def n(self) -> int:
        return self.w + self.d + self.l

    @property
    def distinct(self) -> int:
        """Distinct games among those with a digest (add :attr:`unknown` for an upper bound)."""
        return len(self.keys)

    def count(self, key: tuple | None) -> None:
        if key is None:
            self.unknown += 1
        else:
            self.keys.add(key)

    def merge(self, other: Line) -> None:
        self.w, self.d, self.l = self.w + other.w, self.d + other.d, self.l + other.l
        self.keys |= other.keys
        self.unknown += other.unknown

    @property
    def score(self) -> float:
        return (self.w + 0.5 * self.d) / self.n if self.n else math.nan

    def add(self, s: float) -> None:
        if s == 1:
            self.w += 1
        elif s == 0:
            self.l += 1
        else:
            self.d += 1

    def wdl(self) -> str:
        return f"{self.w}-{self.d}-{self.l}"

    def distinct_text(self) -> str:
        """``"3 distinct"``, ``"3 distinct + 2 unknown"`` or ``"distinct unknown"`` (no digests)."""
        if self.unknown and not self.keys:
            return "distinct unknown"
        return f"{self.distinct} distinct" + (f" + {self.unknown} unknown" if self.unknown else "")


@dataclass
class PlayerStats:
    """Totals of one participant over all its games (self-play included for reliability figures)."""

    line: Line = field(default_factory=Line)
    games: int = 0
    cycles: int = 0
    crashes: int = 0
    timeouts: int = 0
    invalid: int = 0
    illegal: int = 0
    decisions: int = 0
    decision_ms_sum: float = 0.0
    decision_ms_max: float = 0.0

    @property
    def mean_cycles(self) -> float:
        return self.cycles / self.games if self.games else math.nan

    @property
    def mean_decision_ms(self) -> float:
        return self.decision_ms_sum / self.decisions if self.decisions else math.nan


@dataclass
class Summary:
    """Everything the reports show, computed from the records."""

    names: list[str]
    records: list[dict[str, Any]]
    maps: list[str]
    stats: dict[str, PlayerStats]
    cross: dict[tuple[str | None, int | None], dict[tuple[str, str], Line]]
    ratings: Ratings
    order: list[str]
    distinct: int = 0  # distinct games among the records with a digest
    unknown: int = 0  # records without a digest

    @property
    def all_repeats(self) -> bool:
        """Every game repeats another: each pairing, map and seat order played one game, however many times."""
        groups = {(r["p0"], r["p1"], r["map"]) for r in self.records if game_key(r) is not None}
        return bool(groups) and not self.unknown and self.distinct == len(groups) < len(self.records)

    def distinct_note(self) -> str:
        """One sentence on how many distinct games stand behind the figures (empty without games)."""
        n = len(self.records)
        if not n:
            return ""
        if self.unknown == n:
            return (
                f"Distinct games: unknown: none of the {n} records has a game digest (results of an older "
                "version); every record is counted as a game of its own."
            )
        text = f"Distinct games: {self.distinct} of {n - self.unknown}"
        if self.unknown:
            text += f", and {self.unknown} records without a digest, each counted as a game of its own"
        text += "."
        if self.all_repeats:
            text += (
                " **Every game of this tournament is a repeat**: each pairing played one game per map and seat, "
                f"again and again, so its scores stand on {self.distinct} games, not {n}."
            )
        elif self.distinct < n - self.unknown:
            text += f" {n - self.unknown - self.distinct} games repeat an earlier game move for move."
        return text


def summarize(
    records: Sequence[dict[str, Any]], names: Sequence[str] | None = None, anchor: str | None = None
) -> Summary:
    """Standings, crosstables (keyed by (map or None, seat or None)) and ratings of a set of games."""
    if names is None:
        seen: list[str] = []
        for r in records:
            for k in ("p0", "p1"):
                if r[k] not in seen:
                    seen.append(r[k])
        names = seen
    names = list(names)
    maps: list[str] = []
    for r in records:
        if r["map"] not in maps:
            maps.append(r["map"])
    stats = {n: PlayerStats() for n in names}
    cross: dict[tuple[str | None, int | None], dict[tuple[str, str], Line]] = {}

    def cell(mp: str | None, seat: int | None, a: str, b: str) -> Line:
        return cross.setdefault((mp, seat), {}).setdefault((a, b), Line())

    for r in records:
        key = game_key(r)
        for seat in (0, 1):
            me, other = r[f"p{seat}"], r[f"p{1 - seat}"]
            if me not in stats:
                stats[me] = PlayerStats()
                names.append(me)
            st = stats[me]
            s = score(r, seat)
            st.games += 1
            st.cycles += int(r["cycles"])
            if r.get("fault_player", -1) == seat:
                if r["reason"] == "crash":
                    st.crashes += 1
                elif r["reason"] == "timeout":
                    st.timeouts += 1
                elif r["reason"] == "invalid":
                    st.invalid += 1
            players = r.get("players") or []
            if len(players) == 2:
                ps = players[seat]
                st.illegal += int(ps.get("illegal", 0))
                n_dec = int(ps.get("decisions", 0))
                st.decisions += n_dec
                st.decision_ms_sum += float(ps.get("mean_decision_ms", 0.0)) * n_dec
                st.decision_ms_max = max(st.decision_ms_max, float(ps.get("max_decision_ms", 0.0)))
            if me == other:
                if seat == 0:  # a self-play game counts once on the diagonal
                    for mp in (None, r["map"]):
                        c = cell(mp, None, me, me)
                        c.add(s)
                        c.count(key)
                continue
            st.line.add(s)
            st.line.count(key)
            for mp in (None, r["map"]):
                for sf in (None, seat):
                    c = cell(mp, sf, me, other)
                    c.add(s)
                    c.count(key)
    ratings = fit_ratings(games_for_rating(records), names, anchor=anchor)
    order = sorted(names, key=lambda n: (-ratings.rating[n], -_nz(stats[n].line.score), n))
    n_distinct, n_unknown = distinct(records)
    return Summary(names, list(records), maps, stats, cross, ratings, order, n_distinct, n_unknown)


def _nz(x: float) -> float:
    return -1.0 if math.isnan(x) else x


def load_run(out_dir: str | Path) -> tuple[dict[str, Any], list[dict[str, Any]], int]:
    """The saved configuration (or {}), the records of its schedule, and how many records were left out."""
    out = Path(out_dir)
    results = out / "results.jsonl"
    if not results.exists():
        raise ResultsError(f"{results}: no results file (expected the --out folder of `beclone tournament run`)")
    meta: dict[str, Any] = {}
    cfg_path = out / "config.json"
    if cfg_path.exists():
        try:
            meta = json.loads(cfg_path.read_text(encoding="utf-8"))
        except json.JSONDecodeError as e:
            raise ResultsError(f"{cfg_path}: not valid JSON ({e})") from None
    records = read_results(results)
    ids = meta.get("match_ids")
    if ids is None:
        return meta, records, 0
    idset = set(ids)
    kept = [r for r in records if r["match_id"] in idset]
    return meta, kept, len(records) - len(kept)


# --------------------------------------------------------------------------- formatting helpers


def _pct(x: float) -> str:
    return "–" if math.isnan(x) else f"{100 * x:.0f}%"


def _ms(x: float) -> str:
    return "–" if math.isnan(x) else f"{x:.2f}"


def _seeds_text(seeds: Sequence[int]) -> str:
    if len(seeds) <= 8:
        return ", ".join(str(s) for s in seeds)
    return f"{len(seeds)} seeds: {', '.join(str(s) for s in seeds[:6])}, …"


def _config_rows(meta: dict[str, Any], summary: Summary, left_out: int) -> list[tuple[str, str]]:
    cfg = meta.get("config", {})
    rows: list[tuple[str, str]] = []
    if cfg:
        rows.append(("tournament", f"{cfg.get('name', '')} ({cfg.get('source') or 'no file'})"))
        fmt = cfg.get("format", "round-robin")
        if fmt == "gauntlet":
            fmt += f" (challenger: {cfg.get('gauntlet')})"
        rows.append(("format", fmt + (", with self-play" if cfg.get("self_play") else "")))
        rows.append(
            (
                "games per pairing per map",
                f"{cfg.get('games')} ({cfg.get('games', 0) // 2} seed(s), each from both seats)",
            )
        )
        rows.append(("base seed", str(cfg.get("seed"))))
        rows.append(("game seeds", _seeds_text(meta.get("seeds", []))))
        rows.append(("unit types / conflicts", f"version {cfg.get('utt')} / {cfg.get('conflicts')}"))
        rows.append(("observability", "partial" if cfg.get("partial") else "full"))
        tb = cfg.get("time_budget_ms", 0) or 0
        rows.append(("decision budget", f"{tb:g} ms per cycle (+20 ms tolerance); over it loses" if tb else "none"))
        rows.append(("game wall-clock limit", f"{cfg.get('game_timeout_s', 0):g} s"))
        op = cfg.get("opening", 0) or 0
        rows.append(("opening", f"{op} cycles of seeded random play, then the participants" if op else "none"))
        n_sched = len(meta.get("match_ids", []))
        rows.append(("games", f"{len(summary.records)} finished of {n_sched} scheduled"))
    else:
        rows.append(("games", f"{len(summary.records)} (no config.json: built from the results alone)"))
    if left_out:
        rows.append(("left out", f"{left_out} results of games not in this schedule (an earlier configuration)"))
    if meta.get("beclone_version"):
        rows.append(("beclone", str(meta["beclone_version"])))
    if meta.get("command"):
        rows.append(("command", str(meta["command"])))
    return rows


def _participant_rows(meta: dict[str, Any], summary: Summary) -> list[tuple[str, str, str, str]]:
    cfg = meta.get("config", {})
    versions = meta.get("versions", {})
    if cfg.get("participants"):
        return [
            (
                p["name"],
                p["spec"],
                json.dumps(p.get("kwargs", {}), sort_keys=True) if p.get("kwargs") else "",
                versions.get(p["name"], ""),
            )
            for p in cfg["participants"]
        ]
    return [(n, "", "", "") for n in summary.names]


def _map_rows(meta: dict[str, Any], summary: Summary) -> list[tuple[str, str, str]]:
    cfg = meta.get("config", {})
    if cfg.get("maps"):
        out = []
        for m in cfg["maps"]:
            label = m["path"].replace("\\", "/").rsplit("/", 1)[-1].removesuffix(".xml")
            out.append((label, m["path"], str(m["max_cycles"])))
        return out
    return [(m, "", "") for m in summary.maps]


def _pairings(summary: Summary) -> list[tuple[str, str, Line, tuple[float, float, float]]]:
    out = []
    overall = summary.cross.get((None, None), {})
    for i, a in enumerate(summary.order):
        for b in summary.order[i + 1 :]:
            line = overall.get((a, b))
            if line is None or not line.n:
                continue
            out.append((a, b, line, summary.ratings.win_probability(a, b)))
    return out


# --------------------------------------------------------------------------- markdown


def _md_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    def esc(x: str) -> str:
        return str(x).replace("|", "\\|")

    lines = ["| " + " | ".join(esc(h) for h in header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(esc(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _cross_rows(summary: Summary, mp: str | None, seat: int | None) -> list[list[str]]:
    table = summary.cross.get((mp, seat), {})
    rows = []
    for a in summary.order:
        row = [a]
        total = Line()
        for b in summary.order:
            line = table.get((a, b))
            if line is None or not line.n:
                row.append("·" if a != b else "")
                continue
            row.append(f"{_pct(line.score)} {line.wdl()} ({line.distinct_text()})")
            if a != b:
                total.merge(line)
        row.append(f"{_pct(total.score)} {total.wdl()} ({total.distinct_text()})" if total.n else "")
        rows.append(row)
    return rows


_CROSS_TITLES = {
    None: "both seats",
    0: "row participant in seat 0 (player 0)",
    1: "row participant in seat 1 (player 1)",
}


def _standing_rows(summary: Summary) -> list[list[str]]:
    rows = []
    for rank, n in enumerate(summary.order, start=1):
        st, r = summary.stats[n], summary.ratings
        anchor = " (anchor)" if r.anchor == n else ""
        rows.append(
            [
                str(rank),
                n,
                str(st.line.n),
                _distinct_cell(st.line),
                str(st.line.w),
                str(st.line.d),
                str(st.line.l),
                _pct(st.line.score),
                f"{r.rating[n]:+.0f} ± {r.ci95[n]:.0f}{anchor}",
            ]
        )
    return rows


def _reliability_rows(summary: Summary) -> list[list[str]]:
    rows = []
    for n in summary.order:
        st = summary.stats[n]
        rows.append(
            [
                n,
                f"{st.mean_cycles:.0f}" if st.games else "–",
                str(st.crashes),
                str(st.timeouts),
                str(st.invalid),
                str(st.illegal),
                _ms(st.mean_decision_ms),
                _ms(st.decision_ms_max) if st.decisions else "–",
            ]
        )
    return rows


_STANDING_HEAD = ["#", "participant", "games", "distinct", "W", "D", "L", "score", "Elo ± 95%"]
_RELIABILITY_HEAD = [
    "participant",
    "avg length",
    "crashes",
    "timeouts",
    "invalid",
    "illegal actions",
    "mean ms",
    "max ms",
]
_PAIR_HEAD = ["A", "B", "games", "distinct", "A: W-D-L", "A score", "P(A beats B) [95%]"]


def _distinct_cell(line: Line) -> str:
    """The distinct games of a line for a table column: ``3``, ``3 + 2?`` or ``?`` (no digests)."""
    if line.unknown and not line.keys:
        return "?"
    return str(line.distinct) + (f" + {line.unknown}?" if line.unknown else "")


def render_markdown(meta: dict[str, Any], summary: Summary, left_out: int, png_name: str | None) -> str:
    cfg = meta.get("config", {})
    title = cfg.get("name") or "tournament"
    anchor_note = f"anchored at {summary.ratings.anchor} = 0" if summary.ratings.anchor else "mean 0"
    parts = [f"# Tournament report: {title}", ""]
    parts += ["## Configuration", "", _md_table(["", ""], _config_rows(meta, summary, left_out)), ""]
    parts += [_md_table(["participant", "spec", "kwargs", "version"], _participant_rows(meta, summary)), ""]
    parts += [_md_table(["map", "path", "cycle limit"], _map_rows(meta, summary)), ""]
    parts += [
        "## Standings",
        "",
        f"Ratings: Bradley-Terry/Elo, one batch fit over the distinct games ({anchor_note}): a game repeated "
        "move for move counts once; draws count half. Scores and W-D-L count every game played.",
        "",
        summary.distinct_note(),
        "",
        _md_table(_STANDING_HEAD, _standing_rows(summary)),
        "",
    ]
    head = ["", *summary.order, "total"]
    parts += [
        "## Crosstable",
        "",
        "Cells: the row participant's score % against the column, then its wins-draws-losses and how many "
        "distinct games they are (unknown: records without a game digest).",
        "",
    ]
    for seat in (None, 0, 1):
        parts += [f"### Overall, {_CROSS_TITLES[seat]}", "", _md_table(head, _cross_rows(summary, None, seat)), ""]
    if png_name:
        parts += [f"![crosstable heatmap]({png_name})", ""]
    for mp in summary.maps:
        for seat in (None, 0, 1):
            parts += [f"### Map {mp}, {_CROSS_TITLES[seat]}", "", _md_table(head, _cross_rows(summary, mp, seat)), ""]
    parts += ["## Reliability", "", _md_table(_RELIABILITY_HEAD, _reliability_rows(summary)), ""]
    parts += [
        "avg length: mean game length in cycles; crashes / timeouts / invalid: games lost by raising, by running over the "
        "time budget or the game's wall-clock limit, and by returning malformed actions; illegal actions: actions the "
        "engine replaced by a wait; mean/max ms: time per decision.",
        "",
    ]
    pr = _pairings(summary)
    if pr:
        rows = [
            [
                a,
                b,
                str(line.n),
                _distinct_cell(line),
                line.wdl(),
                _pct(line.score),
                f"{_pct(p)} [{_pct(lo)}, {_pct(hi)}]",
            ]
            for a, b, line, (p, lo, hi) in pr
        ]
        parts += ["## Pairings", "", _md_table(_PAIR_HEAD, rows), ""]
    return "\n".join(parts)


# --------------------------------------------------------------------------- heatmap and html


def heatmap_png(summary: Summary) -> bytes:
    """The overall crosstable (row's score % against column) as a PNG image."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    import numpy as np

    names = summary.order
    n = len(names)
    table = summary.cross.get((None, None), {})
    m = np.full((n, n), np.nan)
    for i, a in enumerate(names):
        for j, b in enumerate(names):
            line = table.get((a, b))
            if line is not None and line.n and a != b:
                m[i, j] = line.score
    size = max(3.5, 0.8 * n + 2.0)
    fig, ax = plt.subplots(figsize=(size + 1.2, size))
    try:
        cmap = plt.get_cmap("RdYlGn").with_extremes(bad="#e6e6e6")
        im = ax.imshow(np.ma.masked_invalid(m), cmap=cmap, vmin=0.0, vmax=1.0)
        ax.set_xticks(range(n), labels=names, rotation=45, ha="right")
        ax.set_yticks(range(n), labels=names)
        for i in range(n):
            for j in range(n):
                if not math.isnan(m[i, j]):
                    line = table[(names[i], names[j])]
                    ink = "white" if m[i, j] < 0.15 or m[i, j] > 0.85 else "black"
                    ax.text(
                        j, i, f"{100 * m[i, j]:.0f}%\n{line.wdl()}", ha="center", va="center", fontsize=8, color=ink
                    )
        ax.set_title("score % of row against column")
        fig.colorbar(im, ax=ax, fraction=0.046, pad=0.04)
        fig.tight_layout()
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=110)
    finally:
        plt.close(fig)
    return buf.getvalue()


_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;margin:2rem auto;max-width:1100px;color:#1d2330;
line-height:1.45;padding:0 1rem}
h1{font-size:1.6rem;margin-bottom:.2rem}h2{margin-top:2.2rem;border-bottom:2px solid #e3e7ef;padding-bottom:.2rem}
h3{font-size:1.05rem;margin-top:1.4rem;color:#3a4458}
table{border-collapse:collapse;margin:.6rem 0;font-size:.9rem}
th,td{border:1px solid #d9dee8;padding:.28rem .55rem;text-align:right;white-space:nowrap}
th{background:#f2f4f8;font-weight:600}td:first-child,th:first-child{text-align:left}
table.kv td{text-align:left;white-space:normal}table.kv td:first-child{color:#5a6478;width:14rem}
.note{color:#5a6478;font-size:.85rem;max-width:60rem}
.sub{color:#6b7488;font-size:.78rem;display:block}
img{max-width:100%;border:1px solid #e3e7ef;border-radius:6px;margin-top:.6rem}
tr:hover td{filter:brightness(.97)}
.scroll{overflow-x:auto}
"""


def _color(s: float) -> str:
    """Red (0) through pale yellow (0.5) to green (1) for a score cell."""
    if math.isnan(s):
        return "#f4f4f4"
    lo, mid, hi = (0xF2, 0x9B, 0x95), (0xFB, 0xF3, 0xC8), (0x8F, 0xD1, 0x9E)
    a, b, t = (lo, mid, s / 0.5) if s < 0.5 else (mid, hi, (s - 0.5) / 0.5)
    rgb = [round(x + (y - x) * t) for x, y in zip(a, b)]
    return "#" + "".join(f"{c:02x}" for c in rgb)


def _h(x: Any) -> str:
    return html.escape(str(x))


def _html_table(header: Sequence[str], rows: Sequence[Sequence[str]], cls: str = "") -> str:
    out = [f'<table class="{cls}">' if cls else "<table>"]
    if header:
        out.append("<tr>" + "".join(f"<th>{_h(c)}</th>" for c in header) + "</tr>")
    for row in rows:
        out.append("<tr>" + "".join(f"<td>{_h(c)}</td>" for c in row) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def _html_cross(summary: Summary, mp: str | None, seat: int | None) -> str:
    table = summary.cross.get((mp, seat), {})
    out = [
        '<div class="scroll"><table>',
        "<tr><th></th>" + "".join(f"<th>{_h(b)}</th>" for b in summary.order) + "<th>total</th></tr>",
    ]
    for a in summary.order:
        cells = [f"<td><b>{_h(a)}</b></td>"]
        total = Line()
        for b in summary.order:
            line = table.get((a, b))
            if line is None or not line.n:
                cells.append('<td style="background:#f4f4f4"></td>')
                continue
            if a != b:
                total.merge(line)
            cells.append(
                f'<td style="background:{_color(line.score)}">{_pct(line.score)}<span class="sub">{line.wdl()}</span>'
                f'<span class="sub">{_h(line.distinct_text())}</span></td>'
            )
        if total.n:
            cells.append(
                f'<td style="background:{_color(total.score)}">{_pct(total.score)}<span class="sub">{total.wdl()}</span>'
                f'<span class="sub">{_h(total.distinct_text())}</span></td>'
            )
        else:
            cells.append("<td></td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</table></div>")
    return "\n".join(out)


def render_html(meta: dict[str, Any], summary: Summary, left_out: int, png: bytes | None) -> str:
    cfg = meta.get("config", {})
    title = cfg.get("name") or "tournament"
    anchor_note = f"anchored at {summary.ratings.anchor} = 0" if summary.ratings.anchor else "mean 0"
    b: list[str] = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>Tournament report: {_h(title)}</title><style>{_CSS}</style></head><body>",
        f"<h1>Tournament report: {_h(title)}</h1>",
        f'<p class="note">{len(summary.records)} games, {len(summary.names)} participants, {len(summary.maps)} map(s).</p>',
        "<h2>Configuration</h2>",
        _html_table([], _config_rows(meta, summary, left_out), "kv"),
        _html_table(["participant", "spec", "kwargs", "version"], _participant_rows(meta, summary)),
        _html_table(["map", "path", "cycle limit"], _map_rows(meta, summary)),
        "<h2>Standings</h2>",
        f'<p class="note">Ratings: Bradley-Terry/Elo from one batch fit over the distinct games ({_h(anchor_note)}), '
        "with 95% intervals: a game repeated move for move counts once; draws count half. "
        "Scores and W-D-L count every game played.</p>",
        f'<p class="note">{_h(summary.distinct_note()).replace("**", "")}</p>',
    ]
    rows = []
    for row in _standing_rows(summary):
        rows.append(row)
    out = ["<table>", "<tr>" + "".join(f"<th>{_h(c)}</th>" for c in _STANDING_HEAD) + "</tr>"]
    for row, n in zip(rows, summary.order):
        sc = summary.stats[n].line.score
        tds = "".join(f"<td>{_h(c)}</td>" for c in row[:7])
        out.append(f'<tr>{tds}<td style="background:{_color(sc)}">{_h(row[7])}</td><td>{_h(row[8])}</td></tr>')
    out.append("</table>")
    b.append("\n".join(out))
    b.append("<h2>Crosstable</h2>")
    b.append(
        '<p class="note">Each cell: the row participant\'s score % against the column, with wins-draws-losses '
        "and how many distinct games they are.</p>"
    )
    if png:
        b.append(f'<img alt="crosstable heatmap" src="data:image/png;base64,{base64.b64encode(png).decode("ascii")}">')
    for seat in (None, 0, 1):
        b.append(f"<h3>Overall, {_h(_CROSS_TITLES[seat])}</h3>")
        b.append(_html_cross(summary, None, seat))
    for mp in summary.maps:
        b.append(f"<h3>Map {_h(mp)}, both seats</h3>")
        b.append(_html_cross(summary, mp, None))
        for seat in (0, 1):
            b.append(f"<h3>Map {_h(mp)}, {_h(_CROSS_TITLES[seat])}</h3>")
            b.append(_html_cross(summary, mp, seat))
    b.append("<h2>Reliability</h2>")
    b.append(_html_table(_RELIABILITY_HEAD, _reliability_rows(summary)))
    b.append(
        '<p class="note">avg length: mean game length in cycles. crashes / timeouts / invalid: games lost by raising, '
        "by running over the decision budget or the game's wall-clock limit, and by returning malformed actions. "
        "illegal actions: actions the engine replaced by a wait. mean / max ms: wall-clock time per decision.</p>"
    )
    pr = _pairings(summary)
    if pr:
        b.append("<h2>Pairings</h2>")
        b.append(
            '<p class="note">Observed score, and the rating model\'s probability that A beats B with its 95% interval.</p>'
        )
        b.append(
            _html_table(
                _PAIR_HEAD,
                [
                    [
                        a,
                        bb,
                        str(line.n),
                        _distinct_cell(line),
                        line.wdl(),
                        _pct(line.score),
                        f"{_pct(p)} [{_pct(lo)}, {_pct(hi)}]",
                    ]
                    for a, bb, line, (p, lo, hi) in pr
                ],
            )
        )
    b.append("</body></html>")
    return "\n".join(b) + "\n"


def write_reports(out_dir: str | Path, anchor: str | None = None) -> tuple[Path, ...]:
    """Rebuild ``report.md``, ``report.html`` and ``crosstable.png`` in a run folder from its files."""
    out = Path(out_dir)
    meta, records, left_out = load_run(out)
    names = [p["name"] for p in meta.get("config", {}).get("participants", [])] or None
    if anchor is not None and names is not None and anchor not in names:
        raise ResultsError(f"--anchor: expected one of the participants ({', '.join(names)}), got {anchor!r}")
    summary = summarize(records, names, anchor=anchor)
    png = heatmap_png(summary) if summary.names and records else None
    paths = []
    if png:
        write_text_atomic(out / "crosstable.png", png)
        paths.append(out / "crosstable.png")
    write_text_atomic(out / "report.md", render_markdown(meta, summary, left_out, "crosstable.png" if png else None))
    write_text_atomic(out / "report.html", render_html(meta, summary, left_out, png))
    return (out / "report.md", out / "report.html", *paths)
