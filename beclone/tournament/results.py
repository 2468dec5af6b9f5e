"""The results store: one JSON line per finished game, appended and fsync'd, never rewritten.

A record (one line of ``results.jsonl``) holds:

================  =============================================================
 match_id          deterministic id of the game (see schedule.py)
 tournament        the tournament's name
 round             the pairing's round (0-based)
 map, map_path     the map's short name and its path
 seed              the game's seed
 p0, p1            display names of the participants in seat 0 and seat 1
 winner            0, 1, or -1 for a draw
 reason            elimination, time_limit, crash, timeout or invalid
 cycles            game length in cycles
 fault_player      the seat that faulted (crash/timeout/invalid), else -1
 fault             what the faulty policy did, else ""
 wall_s            wall-clock seconds the game took
 players           per seat: harvested, returned, produced, lost, killed, illegal,
                   invalid, decisions, mean_decision_ms, max_decision_ms, ...
 trace             path of the game's trace, or ""
 opening           cycles of random play that opened the game (0: none)
 digest            the game's digest (:attr:`beclone.match.MatchResult.digest`):
                   equal digests, the same game whatever the seed; ``null`` for a
                   game that ended outside the game loop (a hang, a dead worker, a
                   policy that could not be built), and absent from the records of
                   older versions: both count as *unknown* (see :func:`distinct`)
================  =============================================================

A line is only complete once it ends in a newline; a run killed in the middle of
a write leaves a partial last line, which :meth:`ResultStore.open` cuts off (it
was never a finished result). A broken line anywhere else is an error that names
the file and the line. Only one process may append at a time (an advisory lock).
"""

from __future__ import annotations

import fcntl
import json
import os
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import IO, Any

from beclone.errors import BecloneError
from beclone.fsutil import write_atomic

REQUIRED = ("match_id", "map", "seed", "p0", "p1", "winner", "reason", "cycles")
REASONS = ("elimination", "time_limit", "crash", "timeout", "invalid")


class ResultsError(BecloneError, ValueError):
    """A results file that cannot be read, or one another run is writing."""


def _check(rec: Any, path: Path, lineno: int) -> dict[str, Any]:
    if not isinstance(rec, dict):
        raise ResultsError(f"{path}: line {lineno}: expected a JSON object per line")
    missing = [k for k in REQUIRED if k not in rec]
    if missing:
        raise ResultsError(
            f"{path}: line {lineno}: field {missing[0]!r} missing (a game record needs {', '.join(REQUIRED)})"
        )
    if rec["winner"] not in (0, 1, -1):
        raise ResultsError(f"{path}: line {lineno}: field 'winner': expected 0, 1 or -1, got {rec['winner']!r}")
    d = rec.get("digest")
    if d is not None and not isinstance(d, str):
        raise ResultsError(f"{path}: line {lineno}: field 'digest': expected a hex string or null, got {d!r}")
    if rec["reason"] not in REASONS:
        raise ResultsError(
            f"{path}: line {lineno}: field 'reason': expected one of {', '.join(REASONS)}, got {rec['reason']!r}"
        )
    return rec


def read_results(path: str | os.PathLike) -> list[dict[str, Any]]:
    """All complete records of a results file, first occurrence of each match id, in file order."""
    p = Path(path)
    if not p.exists():
        return []
    data = p.read_bytes()
    end = data.rfind(b"\n") + 1  # anything after the last newline is a torn write
    out: list[dict[str, Any]] = []
    seen: set[str] = set()
    for lineno, raw in enumerate(data[:end].split(b"\n")[:-1], start=1):
        if not raw.strip():
            continue
        try:
            rec = json.loads(raw)
        except (json.JSONDecodeError, UnicodeDecodeError) as e:
            raise ResultsError(f"{p}: line {lineno}: not a JSON game record ({e})") from None
        rec = _check(rec, p, lineno)
        if rec["match_id"] in seen:
            continue
        seen.add(rec["match_id"])
        out.append(rec)
    return out


class ResultStore:
    """Append-only writer of a results file; use as a context manager."""

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        self._fh: IO[bytes] | None = None

    def open(self) -> ResultStore:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fh = open(self.path, "a+b")
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.close()
            raise ResultsError(
                f"{self.path}: another run is writing this results file (wait for it, or use another --out)"
            ) from None
        fh.seek(0)
        data = fh.read()
        keep = data.rfind(b"\n") + 1
        if keep != len(data):  # cut off a torn last line
            fh.truncate(keep)
            os.fsync(fh.fileno())
        fh.seek(0, os.SEEK_END)
        self._fh = fh
        return self

    def append(self, record: dict[str, Any]) -> None:
        """Write one finished game durably (flushed and fsync'd before returning)."""
        if self._fh is None:
            raise RuntimeError("ResultStore.append before open()")
        line = json.dumps(record, sort_keys=True, separators=(",", ":")) + "\n"
        self._fh.write(line.encode("utf-8"))
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def close(self) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None

    def __enter__(self) -> ResultStore:
        return self.open()

    def __exit__(self, *exc: object) -> None:
        self.close()


def score(record: dict[str, Any], seat: int) -> float:
    """The points of ``seat`` in a game: 1 for a win, 0.5 for a draw, 0 for a loss."""
    w = record["winner"]
    return 0.5 if w == -1 else (1.0 if w == seat else 0.0)


def digest_of(record: dict[str, Any]) -> str | None:
    """The record's game digest, or None when unknown (an older results file, a game ended outside the loop)."""
    d = record.get("digest")
    return d if isinstance(d, str) and d else None


def game_key(record: dict[str, Any]) -> tuple[str, str, str] | None:
    """What makes a game the same game: the two seats' participants and the digest (None: unknown)."""
    d = digest_of(record)
    return None if d is None else (record["p0"], record["p1"], d)


def distinct(records: Iterable[dict[str, Any]]) -> tuple[int, int]:
    """``(distinct games among the records with a digest, records without one)``."""
    keys: set[tuple[str, str, str]] = set()
    unknown = 0
    for r in records:
        k = game_key(r)
        if k is None:
            unknown += 1
        else:
            keys.add(k)
    return len(keys), unknown


def distinct_records(records: Iterable[dict[str, Any]]) -> Iterator[dict[str, Any]]:
    """The first record of every distinct game, in order; records without a digest are all kept (unknown)."""
    seen: set[tuple[str, str, str]] = set()
    for r in records:
        k = game_key(r)
        if k is not None:
            if k in seen:
                continue
            seen.add(k)
        yield r


def games_for_rating(records: Iterable[dict[str, Any]], repeats: bool = False) -> Iterator[tuple[str, str, float]]:
    """``(p0, p1, score of p0)`` per distinct game, self-play games left out (they say nothing of strength).

    A game played again (same seats, same digest) carries the weight of one; with
    ``repeats`` every record counts. Records without a digest cannot be told apart
    and each counts as a game of its own.
    """
    for r in records if repeats else distinct_records(records):
        if r["p0"] != r["p1"]:
            yield r["p0"], r["p1"], score(r, 0)


def write_json_atomic(path: str | os.PathLike, obj: Any) -> None:
    """Write JSON to a temporary file beside ``path``, then rename it into place."""
    write_atomic(path, json.dumps(obj, indent=2, sort_keys=True, default=str) + "\n")


def write_text_atomic(path: str | os.PathLike, text: str | bytes) -> None:
    write_atomic(path, text)
