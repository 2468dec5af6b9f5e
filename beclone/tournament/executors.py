"""Where a tournament's games run: in this process, in worker processes, or on Ray.

An executor takes scheduled games and yields their records as they finish (in
any order); :func:`beclone.tournament.runner.run_tournament` appends them.

=========  ====================================================================
 local      ``workers`` processes started with "spawn" (``workers=0``: games run
            in this process, without protection against hangs or hard crashes)
 ray        Ray core tasks, one CPU each, on ``ray.init(address)`` (local when
            no address); needs ``pip install beclone[ray]``
=========  ====================================================================

Besides the faults a game records itself (see game.py), the executors add:

=====================  ========================================================
 game over its          if the in-process interruption does not stop it within
 ``game_timeout_s``     a grace period, its worker process is killed and
                        replaced; the policy that was deciding loses with
                        reason ``timeout``
 worker process dies    the policy that was deciding loses with reason ``crash``
                        (a draw with reason ``crash`` if no policy was deciding)
=====================  ========================================================

Records of such games have no digest (``null``): which game it was is unknown.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import time
import traceback
from collections.abc import Iterator
from dataclasses import dataclass
from multiprocessing.connection import wait as mp_wait
from typing import Any

from beclone.errors import BecloneError
from beclone.tournament.config import ConfigError
from beclone.tournament.game import fault_record, play_game
from beclone.tournament.schedule import GameSpec

HARD_KILL_GRACE_S = 10.0
BACKENDS = ("local", "ray")


class Executor:
    """Plays games and yields their records as they finish (in any order)."""

    def run(self, games: list[GameSpec]) -> Iterator[dict[str, Any]]:
        raise NotImplementedError


class InProcessExecutor(Executor):
    """Games one after another in this process (no hang protection beyond SIGALRM)."""

    def run(self, games: list[GameSpec]) -> Iterator[dict[str, Any]]:
        for g in games:
            yield play_game(g)


def _worker_main(conn: Any, flag: Any, started: Any) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    while True:
        try:
            spec = conn.recv()
        except (EOFError, OSError):
            return
        if spec is None:
            return
        started.value = time.monotonic()  # the system-wide clock the parent reads too
        try:
            rec = play_game(spec, flag)
        except BaseException as e:  # a bug outside any policy: report it as a draw, keep the worker
            rec = fault_record(
                spec, "crash", -1, f"runner error: {''.join(traceback.format_exception_only(type(e), e)).strip()}"
            )
        try:
            conn.send(rec)
        except (EOFError, OSError):
            return


@dataclass
class _Slot:
    proc: Any
    conn: Any
    flag: Any
    clock: Any  # when the worker began the current game (0: not yet)
    spec: GameSpec | None = None
    sent: float = 0.0

    def elapsed(self, now: float) -> float:
        """Seconds the current game has run (0 while a fresh worker is still starting up)."""
        began = self.clock.value
        return now - began if began > 0 else 0.0


class LocalExecutor(Executor):
    """``workers`` spawned processes, one game at a time each; hung games are killed, dead workers replaced."""

    def __init__(self, workers: int = 1, grace_s: float = HARD_KILL_GRACE_S):
        if workers < 1:
            raise ConfigError(f"--workers: expected at least 1 worker process, got {workers}")
        self.workers = workers
        self.grace_s = grace_s
        self._ctx = mp.get_context("spawn")

    def _start(self) -> _Slot:
        parent, child = self._ctx.Pipe()
        flag = self._ctx.RawValue("i", -1)
        clock = self._ctx.RawValue("d", 0.0)
        proc = self._ctx.Process(target=_worker_main, args=(child, flag, clock), daemon=True)
        proc.start()
        child.close()
        return _Slot(proc, parent, flag, clock)

    @staticmethod
    def _stop(slot: _Slot, kill: bool = False) -> None:
        try:
            if kill:
                slot.proc.kill()
            else:
                try:
                    slot.conn.send(None)
                except (OSError, EOFError):
                    pass
            slot.proc.join(2.0)
            if slot.proc.is_alive():
                slot.proc.kill()
                slot.proc.join(2.0)
        finally:
            slot.conn.close()

    def run(self, games: list[GameSpec]) -> Iterator[dict[str, Any]]:
        pending = list(reversed(games))
        slots: list[_Slot | None] = [self._start() for _ in range(min(self.workers, len(games)))]
        try:
            while pending or any(s is not None and s.spec is not None for s in slots):
                for k, s in enumerate(slots):
                    if s is None and pending:
                        s = slots[k] = self._start()
                    if s is not None and s.spec is None and pending:
                        s.spec = pending.pop()
                        s.sent = time.monotonic()
                        s.flag.value = -1
                        s.clock.value = 0.0
                        s.conn.send(s.spec)
                busy = [s for s in slots if s is not None and s.spec is not None]
                ready = mp_wait([s.conn for s in busy] + [s.proc.sentinel for s in busy], timeout=0.5)
                now = time.monotonic()
                for k, s in enumerate(slots):
                    if s is None or s.spec is None:
                        continue
                    spec = s.spec
                    rec = None
                    replace = False
                    if s.conn in ready:
                        try:
                            rec = s.conn.recv()
                        except (EOFError, OSError):
                            rec = None
                    if rec is None and (s.proc.sentinel in ready or not s.proc.is_alive()):
                        s.proc.join(1.0)
                        if s.clock.value <= 0:
                            raise BecloneError(
                                f"a worker process exited (code {s.proc.exitcode}) before starting its game; "
                                "try --workers 0 to see the error in this process"
                            )
                        seat = s.flag.value
                        who = (
                            f"while {(spec.p0, spec.p1)[seat].name} was deciding"
                            if seat in (0, 1)
                            else "outside any policy"
                        )
                        rec = fault_record(
                            spec,
                            "crash",
                            seat,
                            f"worker process died (exit code {s.proc.exitcode}) {who}",
                            0,
                            s.elapsed(now),
                        )
                        replace = True
                    elif rec is None and s.elapsed(now) > spec.timeout_s + self.grace_s:
                        seat = s.flag.value
                        who = (
                            f"{(spec.p0, spec.p1)[seat].name} was deciding"
                            if seat in (0, 1)
                            else "no policy was deciding"
                        )
                        msg = f"game killed after {s.elapsed(now):.0f} s of wall-clock time (limit {spec.timeout_s:g} s; {who})"
                        rec = fault_record(spec, "timeout", seat, msg, 0, s.elapsed(now))
                        replace = True
                        self._stop(s, kill=True)
                    if rec is None:
                        continue
                    if replace:  # the worker is dead or was killed: start a fresh one if there is work left
                        if s.proc.is_alive():
                            self._stop(s, kill=True)
                        else:
                            s.conn.close()
                        slots[k] = None
                    else:
                        s.spec = None
                    yield rec
        finally:
            for s in slots:
                if s is not None:
                    self._stop(s, kill=s.spec is not None)


def _ray_play(spec: GameSpec) -> dict[str, Any]:
    return play_game(spec)


class RayExecutor(Executor):
    """Ray core tasks (one CPU each); at most ``workers`` in flight (default: the cluster's CPUs)."""

    def __init__(self, workers: int | None = None, address: str | None = None, grace_s: float = HARD_KILL_GRACE_S):
        self.ray = import_ray()
        self.workers = workers
        self.address = address
        self.grace_s = grace_s

    def run(self, games: list[GameSpec]) -> Iterator[dict[str, Any]]:
        ray = self.ray
        if not ray.is_initialized():
            ray.init(address=self.address or None)
        remote = ray.remote(num_cpus=1, max_retries=0)(_ray_play)
        limit = self.workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
        pending = list(reversed(games))
        flight: dict[Any, tuple[GameSpec, float]] = {}
        try:
            while pending or flight:
                while pending and len(flight) < limit:
                    g = pending.pop()
                    flight[remote.remote(g)] = (g, time.monotonic())
                done, _ = ray.wait(list(flight), num_returns=1, timeout=0.5)
                now = time.monotonic()
                for ref in done:
                    g, t0 = flight.pop(ref)
                    try:
                        yield ray.get(ref)
                    except Exception as e:  # the task's worker died or the task failed outside play_game
                        yield fault_record(g, "crash", -1, f"ray task failed: {type(e).__name__}: {e}", 0, now - t0)
                for ref, (g, t0) in list(flight.items()):
                    if now - t0 > g.timeout_s + self.grace_s:
                        ray.cancel(ref, force=True)
                        flight.pop(ref)
                        yield fault_record(
                            g,
                            "timeout",
                            -1,
                            f"ray task cancelled after {now - t0:.0f} s (limit {g.timeout_s:g} s)",
                            0,
                            now - t0,
                        )
        finally:
            for ref in flight:
                ray.cancel(ref, force=True)


def import_ray() -> Any:
    """The ``ray`` module, or a clear error telling how to install it."""
    try:
        import ray  # type: ignore[import-not-found]
    except ImportError:
        raise BecloneError("--backend ray needs Ray, an optional extra: pip install 'beclone[ray]'") from None
    return ray


def make_executor(backend: str = "local", workers: int | None = None, address: str | None = None) -> Executor:
    """The executor for a backend name (see the module docstring)."""
    if backend == "local":
        n = (os.cpu_count() or 1) if workers is None else workers
        if n < 0:
            raise ConfigError(f"--workers: expected 0 (in this process) or more worker processes, got {n}")
        return InProcessExecutor() if n == 0 else LocalExecutor(n)
    if backend == "ray":
        if workers is not None and workers < 1:
            raise ConfigError(f"--workers: expected at least 1 Ray task in flight, got {workers}")
        return RayExecutor(workers, address)
    raise ConfigError(f"--backend: expected one of {', '.join(BACKENDS)}, got {backend!r}")
