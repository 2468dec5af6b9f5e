"""Running a tournament: the whole phase, through an executor, results appended as they finish.

:func:`run_tournament` checks that every map loads and every participant can be
built, writes the resolved configuration to ``<out>/config.json``, skips the
games already in ``<out>/results.jsonl``, plays the rest through an executor
(executors.py; one game is game.py's :func:`~beclone.tournament.game.play_game`),
appends one line per finished game (fsync'd, by this process alone) and
rebuilds the reports. Run it again after a Ctrl-C or a kill and it plays only
what is missing; on a finished tournament it only rebuilds the reports.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from beclone.errors import BecloneError
from beclone.tournament.config import ConfigError, TournamentConfig
from beclone.tournament.executors import make_executor
from beclone.tournament.results import ResultStore, read_results, write_json_atomic
from beclone.tournament.schedule import build_schedule, file_hash, on_map


def participant_versions(cfg: TournamentConfig) -> dict[str, str]:
    """What each participant is: the package version, or the sha256 of the file its spec names."""
    import importlib.metadata

    import beclone

    out = {}
    for p in cfg.participants:
        per_map = {m.label: file_hash(on_map(p, m).spec) for m in cfg.maps}
        hashes = set(per_map.values())
        if hashes != {""}:
            if len(hashes) == 1:
                out[p.name] = f"sha256:{hashes.pop()}"
            else:
                out[p.name] = "; ".join(f"{label}: sha256:{h or '(missing)'}" for label, h in per_map.items())
            continue
        top = p.spec.split(":", 1)[0].split(".", 1)[0] if ":" in p.spec else ""
        if top and top not in ("beclone", "agents"):
            try:
                out[p.name] = f"{top} {importlib.metadata.version(top)}"
                continue
            except importlib.metadata.PackageNotFoundError:
                pass
        out[p.name] = f"beclone {beclone.__version__}"
    return out


def check_participants(cfg: TournamentConfig) -> None:
    """Build every participant once so that a bad spec stops the run before any game."""
    from beclone.policy import make_policy

    for i, p in enumerate(cfg.participants):
        for spec in sorted({on_map(p, m).spec for m in cfg.maps}):
            _check_one(cfg, i, p.name, spec, p.kwargs, make_policy)


def _check_one(cfg: TournamentConfig, i: int, name: str, spec: str, kwargs: dict[str, Any], make_policy: Any) -> None:
    where = f"{cfg.source or 'tournament'}: participants[{i}] ({name})"
    try:
        make_policy(spec, **kwargs)
    except BecloneError as e:
        raise ConfigError(f"{where}: {e}") from None
    except Exception as e:
        raise ConfigError(f"{where}: building {spec!r} raised {type(e).__name__}: {e}") from None


def check_maps(cfg: TournamentConfig) -> None:
    from beclone.engine.maps import load_map

    for i, m in enumerate(cfg.maps):
        try:
            load_map(m.path)
        except BecloneError as e:
            raise ConfigError(f"{cfg.source or 'tournament'}: maps[{i}]: {e}") from None


@dataclass
class TournamentRun:
    """What :func:`run_tournament` did: all records of the schedule, and how many were played now."""

    out_dir: Path
    records: list[dict[str, Any]]
    played: int
    skipped: int
    reports: tuple[Path, ...]


def run_tournament(
    cfg: TournamentConfig,
    out_dir: str | os.PathLike,
    *,
    workers: int | None = None,
    backend: str = "local",
    address: str | None = None,
    progress: bool = True,
    report: bool = True,
    anchor: str | None = None,
    command: str = "",
    on_record: Callable[[dict[str, Any]], None] | None = None,
) -> TournamentRun:
    """Play every game of ``cfg`` not yet in ``out_dir/results.jsonl``, then rebuild the reports."""
    out = Path(out_dir)
    executor = make_executor(backend, workers, address)
    check_maps(cfg)
    check_participants(cfg)
    schedule = build_schedule(cfg)
    if cfg.traces:
        schedule = [g.with_trace(str(out / "traces" / f"{g.match_id}.jsonl.gz")) for g in schedule]
    results_path = out / "results.jsonl"
    import beclone

    with ResultStore(results_path) as store:
        done = {r["match_id"] for r in read_results(results_path)}
        todo = [g for g in schedule if g.match_id not in done]
        write_json_atomic(
            out / "config.json",
            {
                "config": cfg.to_dict(),
                "versions": participant_versions(cfg),
                "beclone_version": beclone.__version__,
                "command": command,
                "match_ids": [g.match_id for g in schedule],
                "seeds": sorted({g.seed for g in schedule}),
            },
        )
        played = 0
        if todo:
            standings = _LiveStandings(cfg, read_results(results_path), {g.match_id for g in schedule})
            bar = _progress(len(schedule), len(schedule) - len(todo), progress)
            try:
                for rec in executor.run(todo):
                    store.append(rec)
                    played += 1
                    standings.add(rec)
                    if on_record is not None:
                        on_record(rec)
                    if bar is not None:
                        bar.set_postfix_str(standings.text(), refresh=False)
                        bar.update(1)
            finally:
                if bar is not None:
                    bar.close()
    ids = {g.match_id for g in schedule}
    records = [r for r in read_results(results_path) if r["match_id"] in ids]
    reports: tuple[Path, ...] = ()
    if report:
        from beclone.tournament.report import write_reports

        reports = write_reports(out, anchor=anchor)
    return TournamentRun(out, records, played, len(schedule) - len(todo), reports)


class _LiveStandings:
    """Score % per participant over the games so far, for the progress bar."""

    def __init__(self, cfg: TournamentConfig, records: Iterable[dict[str, Any]], ids: set[str]):
        self.points = {p.name: 0.0 for p in cfg.participants}
        self.games = {p.name: 0 for p in cfg.participants}
        for r in records:
            if r["match_id"] in ids:
                self.add(r)

    def add(self, rec: dict[str, Any]) -> None:
        from beclone.tournament.results import score

        for seat, key in ((0, "p0"), (1, "p1")):
            name = rec[key]
            if name in self.points and rec["p0"] != rec["p1"]:
                self.points[name] += score(rec, seat)
                self.games[name] += 1

    def text(self) -> str:
        rows = sorted(((self.points[n] / g, n) for n, g in self.games.items() if g), reverse=True)
        return " ".join(f"{n} {100 * s:.0f}%" for s, n in rows[:4])


def _progress(total: int, initial: int, enabled: bool) -> Any:
    if not enabled or not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit="game", dynamic_ncols=True, desc="games")
