"""One scheduled game of a tournament, played to its record.

:func:`play_game` builds both participants fresh with
:func:`beclone.policy.make_policy` and plays them with
:func:`beclone.match.play_match`, whatever kind of policy they are, and returns
the game's record (see results.py). Faults lose the game for the faulty seat
(microRTS's rule); a game over its wall-clock limit (``timeout_s``) is
interrupted in-process (SIGALRM) and lost, with reason ``timeout``, by the
policy that was deciding. :func:`fault_record` is the record of a game that
ended outside the game loop (the executors use it for killed and dead workers).
"""

from __future__ import annotations

import signal
import sys
import threading
import time
from pathlib import Path
from typing import Any

from beclone.tournament.schedule import GameSpec


class _Deciding:
    """Which seat is inside reset()/act() right now (-1: none); a shared value in workers."""

    def __init__(self) -> None:
        self.value = -1


class _Tracked:
    """A policy wrapper that marks who is deciding and the last cycle it saw."""

    def __init__(self, policy: Any, seat: int, flag: Any, clock: list[int]):
        self._policy = policy
        self._seat = seat
        self._flag = flag
        self._clock = clock
        self.acts_only_when_idle = bool(getattr(policy, "acts_only_when_idle", False))

    # The mark is cleared only on a normal return: after an exception the game is over
    # anyway, and an interruption must still find who was deciding.
    def reset(self, player: int, view: Any) -> None:
        self._flag.value = self._seat
        self._policy.reset(player, view)
        self._flag.value = -1

    def act(self, view: Any) -> Any:
        self._clock[0] = view.time
        self._flag.value = self._seat
        out = self._policy.act(view)
        self._flag.value = -1
        return out


class _GameTimeout(BaseException):
    """Raised inside a game that ran past its wall-clock limit (not an Exception: play_match lets it through)."""


def _empty_players(spec: GameSpec) -> list[dict[str, Any]]:
    from beclone.match import PlayerSummary

    return [
        PlayerSummary(spec.p0.name).__dict__ | {"produced_by_type": {}},
        PlayerSummary(spec.p1.name).__dict__ | {"produced_by_type": {}},
    ]


def fault_record(
    spec: GameSpec, reason: str, seat: int, message: str, cycles: int = 0, wall_s: float = 0.0
) -> dict[str, Any]:
    """The record of a game that ended outside play_match (hang, dead worker, unbuildable policy)."""
    rec = base_record(spec)
    rec.update(
        winner=(1 - seat) if seat in (0, 1) else -1,
        reason=reason,
        cycles=cycles,
        fault_player=seat,
        fault=message,
        wall_s=round(wall_s, 3),
        players=_empty_players(spec),
        digest=None,  # the game ended outside the game loop: which game it was is unknown
    )
    return rec


def base_record(spec: GameSpec) -> dict[str, Any]:
    return {
        "match_id": spec.match_id,
        "tournament": spec.tournament,
        "round": spec.round,
        "map": spec.map_label,
        "map_path": spec.map_path,
        "seed": spec.seed,
        "p0": spec.p0.name,
        "p1": spec.p1.name,
        "max_cycles": spec.max_cycles,
        "trace": spec.trace,
        "opening": spec.opening,
    }


def play_game(spec: GameSpec, flag: Any = None) -> dict[str, Any]:
    """Play one scheduled game and return its record (see results.py); never raises for a policy's fault.

    The wall-clock limit ``spec.timeout_s`` covers building the policies and the game.
    """
    flag = flag if flag is not None else _Deciding()
    clock = [0]
    t0 = time.perf_counter()
    alarm = threading.current_thread() is threading.main_thread() and hasattr(signal, "setitimer")
    old_handler = None
    if alarm:

        def _on_alarm(signum: int, frame: Any) -> None:
            raise _GameTimeout()

        old_handler = signal.signal(signal.SIGALRM, _on_alarm)
        signal.setitimer(signal.ITIMER_REAL, spec.timeout_s)
    try:
        return _play(spec, flag, clock, t0)
    except _GameTimeout:
        seat = flag.value
        flag.value = -1
        who = f"{(spec.p0, spec.p1)[seat].name} was deciding" if seat in (0, 1) else "no policy was deciding"
        msg = f"game stopped after {spec.timeout_s:g} s of wall-clock time at cycle {clock[0]} ({who})"
        return fault_record(spec, "timeout", seat, msg, clock[0], time.perf_counter() - t0)
    finally:
        if alarm:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, old_handler)


def _play(spec: GameSpec, flag: Any, clock: list[int], t0: float) -> dict[str, Any]:
    from beclone.match import play_match
    from beclone.policy import make_policy

    policies = []
    for seat, part in enumerate((spec.p0, spec.p1)):
        flag.value = seat
        try:
            policy = make_policy(part.spec, **part.kwargs)
        except Exception as e:
            flag.value = -1
            msg = f"building {part.name} failed: {type(e).__name__}: {e}"
            return fault_record(spec, "crash", seat, msg, 0, time.perf_counter() - t0)
        flag.value = -1
        policies.append(_Tracked(policy, seat, flag, clock))
    if "torch" in sys.modules:
        sys.modules["torch"].set_num_threads(1)
    if spec.trace:
        Path(spec.trace).parent.mkdir(parents=True, exist_ok=True)
    result = play_match(
        spec.map_path,
        policies[0],
        policies[1],
        max_cycles=spec.max_cycles,
        utt=spec.utt,
        conflicts=spec.conflicts,
        seed=spec.seed,
        partial=spec.partial,
        time_budget=spec.time_budget,
        trace=spec.trace or None,
        names=(spec.p0.name, spec.p1.name),
        opening=spec.opening,
    )
    rec = base_record(spec)
    d = result.to_dict()
    rec.update(
        winner=d["winner"],
        reason=d["reason"],
        cycles=d["cycles"],
        fault_player=d["fault_player"],
        fault=d["fault"],
        wall_s=round(time.perf_counter() - t0, 3),
        players=d["players"],
        digest=d["digest"],
    )
    return rec
