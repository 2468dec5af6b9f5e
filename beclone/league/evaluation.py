"""How a league's learned members are evaluated: gauntlets, ratings, the champion's rule and the protocol.

Every evaluation game goes through the tournament runner (:mod:`beclone.tournament`),
so it is a ``results.jsonl`` record with the game's digest, and every figure
here says how many distinct games stand behind it (a deterministic player can
play the same game under many seeds; see :mod:`beclone.match`).

**Gauntlets** (during ``league run``): each new member plays the pool,
``evaluation.games`` games per opponent and map (seats swapped), into
``DIR/games/<member>/``; the ratings and the champion come from them.

**The evaluation protocol** (``beclone league evaluate`` and
``benchmarks/league.py``; ``beclone league report`` shows what was played):
a member plays every scripted bot of the pool

==================  ==========================================================================
 what                how
==================  ==========================================================================
 both modes          ``greedy`` (the likeliest action) and ``sampled`` (drawn from the policy,
                     seeded by the game's seed), reported side by side
 both seats          half of the games from each seat, reported per seat
 trained and         the league's maps (``league.maps``, the ones it trained on) and the
 unseen maps         plan's ``evaluation.unseen_maps`` (same board size, never trained on),
                     reported apart
 distinct games      next to every figure, the number of distinct games behind it
 away from training  every game opens with ``evaluation.opening`` cycles of seeded random
                     play (both seats), so that no evaluation game starts where the training
                     games start: DAgger's greedy games and the demonstrations start from the
                     map's start, and their seeds are other seeds
==================  ==========================================================================

The games of one mode are one gauntlet tournament in
``DIR/evaluation/<mode>/<member>/results.jsonl`` (resumable game by game); the
report shows the games of the last evaluation's settings (its ``config.json``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from beclone.league.plan import Plan, PlanError
from beclone.policy import split_spec
from beclone.tournament.results import game_key, read_results, score

MODES = ("greedy", "sampled")
PROTOCOL_DIR = "evaluation"


# ------------------------------------------------------------------ gauntlets and ratings


def gauntlet_participants(
    plan: Plan, challenger: tuple[str, str], opponents: list[tuple[str, str]], greedy: bool | None = None
) -> tuple:
    """The tournament entrants of a gauntlet; learned members play greedily with ``greedy`` (default: the plan's)."""
    from beclone.tournament.config import Participant

    greedy = plan.evaluation.greedy if greedy is None else greedy

    def entrant(name: str, spec: str) -> Participant:
        learned = spec.startswith("checkpoint:")
        if learned:
            return Participant(name, spec, {"greedy": greedy} if greedy else {})
        return Participant(name, *split_spec(spec))

    return (entrant(*challenger), *(entrant(n, s) for n, s in opponents))


def gauntlet_scores(records: list[dict[str, Any]], name: str) -> dict[str, float]:
    """``name``'s score (wins + half the draws) against each opponent over evaluation records."""
    tally: dict[str, list[float]] = {}
    for r in records:
        for seat in (0, 1):
            if r[f"p{seat}"] == name and r[f"p{1 - seat}"] != name:
                tally.setdefault(r[f"p{1 - seat}"], []).append(score(r, seat))
    return {k: sum(v) / len(v) for k, v in sorted(tally.items())}


def league_records(games_dir: Path) -> list[dict[str, Any]]:
    """Every evaluation game of a league, gauntlet by gauntlet."""
    out: list[dict[str, Any]] = []
    for f in sorted(Path(games_dir).glob("*/results.jsonl")):
        out.extend(read_results(f))
    return out


def league_ratings(plan: Plan, games_dir: Path) -> dict[str, dict[str, float]]:
    """Ratings with 95% intervals of every member that played, fitted on the distinct games."""
    from beclone.tournament.ratings import fit_ratings
    from beclone.tournament.results import games_for_rating

    records = league_records(games_dir)
    games = list(games_for_rating(records))
    if not games:
        return {}
    names = sorted({n for a, b, _ in games for n in (a, b)})
    anchor = plan.pool.scripted[0] if plan.pool.scripted[0] in names else None
    r = fit_ratings(games, names, anchor=anchor)
    return {n: {"rating": r.rating[n], "ci95": r.ci95[n], "games": r.games[n]} for n in names}


def best_start(
    candidates: list[str],
    scores: dict[str, dict[str, float]],
    scripted: list[str],
    ratings: dict[str, float] | None = None,
) -> str:
    """The candidate with the highest lowest score against a scripted bot, then the higher rating, then the later.

    The rule of the league's champion (:func:`beclone.league.report.champion`) and
    of the BC member the learners start from. Candidates without gauntlet scores
    against the scripted bots rank below those with them; when none has any, the
    last candidate wins.
    """
    ratings = ratings or {}
    best, key = candidates[-1], None
    for i, name in enumerate(candidates):
        vs = [v for k, v in scores.get(name, {}).items() if k in scripted]
        r = ratings.get(name)
        k = (min(vs) if vs else -1.0, r if r is not None else -math.inf, i)
        if key is None or k > key:
            best, key = name, k
    return best


def opening_problem(plan: Plan) -> str:
    """Why the plan's gauntlets would replay training games (empty when they do not).

    Greedy learned members against deterministic bots play one game per map and
    seat whatever the seed; DAgger's greedy games are such games from the map's
    start, so a gauntlet without an opening would evaluate on them.
    """
    if plan.evaluation.greedy and plan.bc.dagger_rounds and plan.bc.dagger_greedy_games and not plan.evaluation.opening:
        return (
            f"{plan.source}: evaluation.opening is 0 while the gauntlets play greedily and DAgger plays "
            f"{plan.bc.dagger_greedy_games} greedy game(s) per opponent and seat from the map's start: the gauntlets "
            "would replay DAgger's games; set evaluation.opening to some cycles of random opening (e.g. 20)"
        )
    return ""


# ------------------------------------------------------------------ the protocol


def protocol_folder(folder: Path, mode: str, member: str) -> Path:
    return Path(folder) / PROTOCOL_DIR / mode / member


def check_unseen_maps(plan: Plan, maps: Iterable[str]) -> tuple[str, ...]:
    """The unseen maps, checked: they load, are not league maps and have the league's board size.

    A plan whose networks are fully convolutional (``[bc] options.encoder = "fcn"``)
    reads boards of any size, so its unseen maps may have other sizes.
    """
    from beclone.engine.maps import load_map
    from beclone.errors import BecloneError

    trained = [load_map(m) for m in plan.league.maps]
    size = (trained[0].width, trained[0].height)
    any_size = plan.bc.options.get("encoder") == "fcn"
    out = []
    for i, m in enumerate(maps):
        where = f"{plan.source}: evaluation.unseen_maps[{i}]"
        if m in plan.league.maps:
            raise PlanError(f"{where}: {m!r} is one of league.maps, which the agents train on")
        try:
            gm = load_map(m)
        except BecloneError as e:
            raise PlanError(f"{where}: {e}") from None
        if (gm.width, gm.height) != size and not any_size:
            raise PlanError(
                f"{where}: {m!r} is {gm.width}x{gm.height}; the league's networks play {size[0]}x{size[1]} boards "
                '(a plan with [bc] options.encoder = "fcn" reads any size)'
            )
        out.append(m)
    return tuple(out)


def play_protocol(
    folder: Path,
    plan: Plan,
    member: str,
    spec: str,
    bots: list[tuple[str, str]],
    *,
    games: int,
    workers: int,
    seed: int,
    modes: Iterable[str] = MODES,
    unseen_maps: Iterable[str] | None = None,
    opening: int | None = None,
    progress: bool = False,
) -> dict[str, list[dict[str, Any]]]:
    """Play the protocol's games of ``member`` against ``bots`` (see the module docstring); the records by mode.

    ``games`` per bot, mode and map, seats swapped; ``unseen_maps`` and ``opening``
    default to the plan's. A rerun plays only what is missing.
    """
    from beclone.tournament.config import MapEntry, TournamentConfig, validate
    from beclone.tournament.runner import run_tournament

    unseen = check_unseen_maps(plan, plan.evaluation.unseen_maps if unseen_maps is None else unseen_maps)
    opening = plan.evaluation.opening if opening is None else opening
    out: dict[str, list[dict[str, Any]]] = {}
    for mode in modes:
        if mode not in MODES:
            raise PlanError(f"modes: expected {' or '.join(MODES)}, got {mode!r}")
        cfg = TournamentConfig(
            name=f"{plan.league.name}:{member}:{mode}",
            participants=gauntlet_participants(plan, (member, spec), bots, greedy=mode == "greedy"),
            maps=tuple(MapEntry(m, plan.eval_map_max_cycles(m)) for m in (*plan.league.maps, *unseen)),
            format="gauntlet",
            gauntlet=member,
            games=games,
            seed=seed,
            utt=plan.league.utt,
            conflicts=plan.league.conflicts,
            source=plan.source,
            opening=opening,
        )
        validate(cfg)
        where = protocol_folder(folder, mode, member)
        res = run_tournament(
            cfg, where, workers=workers, progress=progress, report=False, command="beclone league evaluate"
        )
        out[mode] = res.records  # the games of this schedule (a folder may hold games of other settings too)
    return out


@dataclass
class Cell:
    """W-D-L of one side of some games, and how many distinct games they are."""

    w: int = 0
    d: int = 0
    l: int = 0  # noqa: E741
    keys: set = field(default_factory=set)
    unknown: int = 0

    @property
    def n(self) -> int:
        return self.w + self.d + self.l

    @property
    def score(self) -> float | None:
        return (self.w + 0.5 * self.d) / self.n if self.n else None

    def add(self, s: float, key: tuple | None) -> None:
        if s == 1:
            self.w += 1
        elif s == 0:
            self.l += 1
        else:
            self.d += 1
        if key is None:
            self.unknown += 1
        else:
            self.keys.add(key)

    def text(self) -> str:
        if not self.n:
            return "-"
        dn = "distinct ?" if self.unknown and not self.keys else f"{len(self.keys)} distinct"
        if self.unknown and self.keys:
            dn += f" + {self.unknown} unknown"
        return f"{100 * self.score:.0f}% ({self.w}-{self.d}-{self.l}, {dn})"

    def to_dict(self) -> dict[str, Any]:
        return {
            "w": self.w,
            "d": self.d,
            "l": self.l,
            "games": self.n,
            "score": self.score,
            "distinct": len(self.keys),
            "unknown": self.unknown,
        }


def protocol_table(
    records_by_mode: dict[str, list[dict[str, Any]]], member: str, trained_maps: Iterable[str]
) -> dict[tuple[str, str, str], dict[str, Cell]]:
    """``(opponent, mode, "trained" | "unseen") -> {"seat 0", "seat 1", "both"} -> Cell`` for ``member``."""
    trained = {_label(m) for m in trained_maps}
    table: dict[tuple[str, str, str], dict[str, Cell]] = {}
    for mode, records in records_by_mode.items():
        for r in records:
            for seat in (0, 1):
                if r[f"p{seat}"] != member or r[f"p{1 - seat}"] == member:
                    continue
                maps = "trained" if r["map"] in trained else "unseen"
                row = table.setdefault(
                    (r[f"p{1 - seat}"], mode, maps), {k: Cell() for k in ("seat 0", "seat 1", "both")}
                )
                s, key = score(r, seat), game_key(r)
                row[f"seat {seat}"].add(s, key)
                row["both"].add(s, key)
    return table


def _label(path: str) -> str:
    return path.replace("\\", "/").rsplit("/", 1)[-1].removesuffix(".xml")


def stored_protocol(folder: Path) -> dict[str, dict[str, list[dict[str, Any]]]]:
    """``member -> mode -> records`` of every protocol evaluation stored in the league folder."""
    from beclone.tournament.summary import load_run

    out: dict[str, dict[str, list[dict[str, Any]]]] = {}
    root = Path(folder) / PROTOCOL_DIR
    for mode in MODES:
        for f in sorted(root.glob(f"{mode}/*/results.jsonl")):
            out.setdefault(f.parent.name, {})[mode] = load_run(f.parent)[1]  # the last evaluation's schedule
    return out


def protocol_lines(
    member: str, records_by_mode: dict[str, list[dict[str, Any]]], plan: Plan, opening: int | None = None
) -> list[str]:
    """The protocol's Markdown table of one member (rows: bot, mode, maps; columns: seat 0, seat 1, both)."""
    table = protocol_table(records_by_mode, member, plan.league.maps)
    all_records = [r for recs in records_by_mode.values() for r in recs]
    maps = sorted({r["map"] for r in all_records})
    trained = {_label(m) for m in plan.league.maps}
    openings = sorted({int(r.get("opening", 0) or 0) for r in all_records})
    lines = [
        f"`{member}`: maps trained on {', '.join(m for m in maps if m in trained) or '-'}; "
        f"unseen {', '.join(m for m in maps if m not in trained) or '- (none played)'}; "
        f"opening {', '.join(str(o) for o in openings)} cycles of random play; modes played "
        f"{', '.join(m for m in MODES if m in records_by_mode)}.",
        "",
        "| bot | mode | maps | seat 0 | seat 1 | both seats |",
        "|---|---|---|---|---|---|",
    ]
    bots = sorted({k[0] for k in table})
    for b in bots:
        for mode in MODES:
            for maps_kind in ("trained", "unseen"):
                row = table.get((b, mode, maps_kind))
                if row is None:
                    continue
                lines.append(
                    f"| {b} | {mode} | {maps_kind} | {row['seat 0'].text()} | {row['seat 1'].text()} "
                    f"| {row['both'].text()} |"
                )
    missing = [m for m in MODES if m not in records_by_mode]
    if missing:
        lines += ["", f"Not played: {', '.join(missing)} (`beclone league evaluate DIR --member {member}`)."]
    return lines


def protocol_summary(member: str, records_by_mode: dict[str, list[dict[str, Any]]], plan: Plan) -> list[dict]:
    """The protocol table as data (``summary.json``)."""
    table = protocol_table(records_by_mode, member, plan.league.maps)
    return [
        {"bot": b, "mode": mode, "maps": maps, **{k: c.to_dict() for k, c in row.items()}}
        for (b, mode, maps), row in sorted(table.items())
    ]
