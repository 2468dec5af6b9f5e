"""What a tournament's records add up to: standings, crosstables, distinct games and ratings.

:func:`summarize` reduces result records (results.py) to a :class:`Summary`:
per participant its W-D-L over the games against others and its reliability
totals (:class:`ParticipantStats`, self-play included), crosstables keyed by
``(map or None, seat or None)``, the distinct games behind every cell (a game
repeated move for move, the same digest, counts once there), and the
Bradley-Terry ratings fitted on the distinct games (ratings.py).
:func:`load_run` reads a run folder's configuration echo and the records of its
schedule. report.py renders a summary.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from beclone.tournament.ratings import Ratings, fit_ratings
from beclone.tournament.results import ResultsError, distinct, game_key, games_for_rating, read_results, score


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
class ParticipantStats:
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
    stats: dict[str, ParticipantStats]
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
    stats = {n: ParticipantStats() for n in names}
    cross: dict[tuple[str | None, int | None], dict[tuple[str, str], Line]] = {}

    def cell(mp: str | None, seat: int | None, a: str, b: str) -> Line:
        return cross.setdefault((mp, seat), {}).setdefault((a, b), Line())

    for r in records:
        key = game_key(r)
        for seat in (0, 1):
            me, other = r[f"p{seat}"], r[f"p{1 - seat}"]
            if me not in stats:
                stats[me] = ParticipantStats()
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
