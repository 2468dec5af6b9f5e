"""Game traces in the golden JSON-lines schema, and replay of a trace on a map.

Schema (one JSON object per line)::

    {"t":0,"tag":"init","res":[r0,r1],"units":[UNIT,...]}
    {"t":T,"issue_player":0,"actions":[[unitID,"action"],...]}   actions as returned
    {"t":T,"issue_player":1,"actions":[...]}                      by the policies
    {"t":T+1,"tag":"after_cycle","res":[r0,r1],"units":[...]}      state after the cycle

    UNIT = [ID, "Type", player, x, y, hitpoints, carried, "action@issue_time" or "-"]

Unit IDs in a trace need not be the engine's: :func:`replay` pairs units by
creation (type, owner and the cell where they first appear), so traces of the
reference engine whose IDs have gaps replay too.

Files ending in ``.gz`` are gzip-compressed. Writers write to a temporary file
and rename it on close, so an interrupted game leaves no trace that looks
complete.
"""

from __future__ import annotations

import gzip
import io
import json
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

from beclone.engine.actions import UnitAction, parse_action
from beclone.engine.game import GameState
from beclone.errors import BecloneError
from beclone.fsutil import PendingFile


def unit_records(gs: GameState) -> list[list]:
    """The state's units in the trace's unit layout."""
    out = []
    pending = gs.pending
    for u in gs.units:
        a = pending.get(u.id)
        out.append([u.id, u.type.name, u.player, u.x, u.y, u.hp, u.resources, f"{a.action}@{a.time}" if a else "-"])
    return out


def state_record(gs: GameState, tag: str) -> dict:
    return {"t": gs.time, "tag": tag, "res": list(gs.res), "units": unit_records(gs)}


def _open(path: Path, mode: str) -> IO[str]:
    if path.name.endswith(".gz"):
        return gzip.open(path, mode + "t", encoding="utf-8")
    return open(path, mode, encoding="utf-8")


class TraceWriter:
    """Writes a trace line by line; the file appears only when :meth:`close` succeeds."""

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        self._file = PendingFile(self.path)  # beside the trace, put in place by close()
        raw: IO[bytes] = self._file.file
        if self.path.name.endswith(".gz"):
            raw = gzip.GzipFile(filename=self.path.name, mode="wb", fileobj=raw)
        self._fh: io.TextIOWrapper | None = io.TextIOWrapper(raw, encoding="utf-8")

    def _line(self, obj: dict) -> None:
        self._fh.write(json.dumps(obj, separators=(",", ":")) + "\n")

    def init(self, gs: GameState) -> None:
        self._line(state_record(gs, "init"))

    def actions(self, time: int, player: int, actions) -> None:
        self._line({"t": time, "issue_player": player, "actions": [[uid, _action_text(a)] for uid, a in actions]})

    def after_cycle(self, gs: GameState) -> None:
        self._line(state_record(gs, "after_cycle"))

    def _detach(self) -> None:
        fh, self._fh = self._fh, None
        fh.flush()
        inner = fh.detach()
        if inner is not self._file.file:
            inner.close()  # the gzip stream: its trailer (the file beneath stays open)

    def close(self) -> None:
        if self._fh is not None:
            try:
                self._detach()
            except BaseException:
                self._file.abort()
                raise
            self._file.commit()

    def abort(self) -> None:
        if self._fh is not None:
            try:
                self._detach()
            finally:
                self._file.abort()

    def __enter__(self) -> TraceWriter:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()


def _action_text(a) -> str:
    return str(a) if isinstance(a, UnitAction) else repr(a)


class TraceError(BecloneError, ValueError):
    """A trace file that does not follow the schema."""


def read_trace(path: str | os.PathLike) -> Iterator[dict]:
    """The trace's records, one dict per line."""
    path = Path(path)
    try:
        with _open(path, "r") as fh:
            for n, line in enumerate(fh, 1):
                if not line.strip():
                    continue
                try:
                    rec = json.loads(line)
                except json.JSONDecodeError as e:
                    raise TraceError(f"{path}: line {n} is not JSON ({e.msg})") from None
                if not isinstance(rec, dict):
                    raise TraceError(f"{path}: line {n} is not a JSON object (expected a trace record)")
                yield rec
    except (OSError, EOFError) as e:
        raise TraceError(f"{path}: cannot read trace ({e})") from None


@dataclass
class ReplayResult:
    """Outcome of a replay: ``identical`` or the first difference found.

    ``ids`` pairs each trace unit ID with the engine's ID for the same unit
    (see :func:`replay`); ``renumbered`` counts the pairs whose IDs differ.
    """

    identical: bool
    cycles: int
    message: str
    time: int | None = None
    unit_id: int | None = None
    ids: dict[int, int] = field(default_factory=dict)

    @property
    def renumbered(self) -> int:
        return sum(1 for a, b in self.ids.items() if a != b)

    def __str__(self) -> str:
        return self.message


class _Pairing:
    """Trace unit IDs and engine unit IDs of the same units, paired by creation.

    A unit is paired the first time a state record lists it: with the engine
    unit, not paired yet, of the same type and owner on the same cell. The
    reference draws IDs from one counter shared by every state in the process,
    so a bot that simulates on copies leaves gaps; pairing by creation makes
    such traces comparable.
    """

    __slots__ = ("to_engine", "to_trace")

    def __init__(self) -> None:
        self.to_engine: dict[int, int] = {}
        self.to_trace: dict[int, int] = {}

    def update(self, gs: GameState, units: list) -> None:
        fresh = None
        for rec in units:
            try:
                tid = rec[0]
            except (TypeError, IndexError):
                continue
            if tid in self.to_engine:
                continue
            if fresh is None:
                fresh = [u for u in gs.units if u.id not in self.to_trace]
            for u in fresh:
                if rec[1:5] == [u.type.name, u.player, u.x, u.y]:
                    self.to_engine[tid] = u.id
                    self.to_trace[u.id] = tid
                    fresh.remove(u)
                    break

    def engine_id(self, tid: int) -> int:
        """The engine's ID of a trace unit; an ID no engine unit has when the trace's unit is unknown."""
        eid = self.to_engine.get(tid)
        return eid if eid is not None else -1 - abs(tid)


def replay(path: str | os.PathLike, gs: GameState, on_state: Callable[[GameState], None] | None = None) -> ReplayResult:
    """Re-simulate the actions of a trace on ``gs`` and compare every recorded state.

    Units are matched by creation, not by ID value (see :class:`_Pairing`):
    actions are given to the paired engine unit, and states are compared with
    the engine's IDs written as the trace's. ``on_state``, if given, is called
    with ``gs`` after each recorded state that matched.
    """
    path = Path(path)
    cycles = 0
    ids = _Pairing()
    for n, rec in enumerate(read_trace(path), 1):
        if "issue_player" in rec:
            try:
                player = int(rec["issue_player"])
                actions = [(ids.engine_id(int(uid)), parse_action(text)) for uid, text in rec["actions"]]
            except (KeyError, TypeError, ValueError) as e:
                raise TraceError(f"{path}: line {n}: malformed actions record ({e})") from None
            if rec.get("t") != gs.time:
                return ReplayResult(
                    False,
                    cycles,
                    f"line {n}: actions for t={rec.get('t')} but the game is at t={gs.time}",
                    gs.time,
                    ids=ids.to_engine,
                )
            gs.issue(player, actions)
            continue
        tag = rec.get("tag")
        if tag == "after_cycle":
            gs.cycle()
            cycles += 1
        elif tag != "init":
            raise TraceError(f"{path}: line {n}: record has neither 'issue_player' nor a known 'tag'")
        units = rec.get("units")
        if isinstance(units, list):
            ids.update(gs, units)
        diff = compare_state(gs, rec, ids.to_trace)
        if diff is not None:
            return ReplayResult(False, cycles, diff[0], gs.time, diff[1], ids=ids.to_engine)
        if on_state is not None:
            on_state(gs)
    return ReplayResult(True, cycles, "identical", ids=ids.to_engine)


def compare_state(gs: GameState, rec: dict, trace_ids: dict[int, int] | None = None) -> tuple[str, int | None] | None:
    """None if ``gs`` matches a state record, else (message, unit ID or None).

    ``trace_ids`` maps engine unit IDs to the trace's; without it IDs must be equal.
    """
    if rec.get("t") != gs.time:
        return f"t={rec.get('t')}: the game is at t={gs.time}", None
    if list(rec.get("res", [])) != list(gs.res):
        return f"t={gs.time}: resources {gs.res} but the trace has {rec.get('res')}", None
    mine = unit_records(gs)
    if trace_ids:
        for r in mine:
            r[0] = trace_ids.get(r[0], r[0])
    theirs = rec.get("units", [])
    for a, b in zip(mine, theirs):
        if a != b:
            uid = b[0] if b else a[0]
            return f"t={gs.time}: unit {uid}: engine has {a}, trace has {b}", uid
    if len(mine) != len(theirs):
        if len(mine) > len(theirs):
            extra = mine[len(theirs)]
            return f"t={gs.time}: unit {extra[0]}: engine has {extra}, trace has no such unit", extra[0]
        extra = theirs[len(mine)]
        return f"t={gs.time}: unit {extra[0]}: trace has {extra}, engine has no such unit", extra[0]
    return None
