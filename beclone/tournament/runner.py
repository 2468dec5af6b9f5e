"""Running a tournament: games in worker processes (or on Ray), results appended as they finish.

:func:`run_tournament` is the whole phase: it checks that every participant can
be built, writes the resolved configuration to ``<out>/config.json``, skips the
games already in ``<out>/results.jsonl``, plays the rest through an executor,
appends one line per finished game (fsync'd, by this process alone) and
rebuilds the reports. Run it again after a Ctrl-C or a kill and it plays only
what is missing; on a finished tournament it only rebuilds the reports.

One game is :func:`play_game`: it builds both participants fresh with
:func:`beclone.policy.make_policy` and plays them with
:func:`beclone.match.play_match`, whatever kind of policy they are. Faults lose
the game for the faulty seat (microRTS's rule); the runner adds two more:

=====================  ========================================================
 game over its          the policy that was deciding when the wall-clock limit
 ``game_timeout_s``     (``timeout_s``) passed loses with reason ``timeout``; the
                        game is first interrupted in-process (SIGALRM) and, if
                        that does not stop it within a grace period, its worker
                        process is killed and replaced
 worker process dies    the policy that was deciding loses with reason ``crash``
                        (a draw with reason ``crash`` if no policy was deciding)
=====================  ========================================================

Executors (``backend``):

=========  ====================================================================
 local      ``workers`` processes started with "spawn" (``workers=0``: games run
            in this process, without protection against hangs or hard crashes)
 ray        Ray core tasks, one CPU each, on ``ray.init(address)`` (local when
            no address); needs ``pip install beclone[ray]``
=========  ====================================================================
"""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from multiprocessing.connection import wait as mp_wait
from pathlib import Path
from typing import Any

from beclone.errors import BecloneError
from beclone.tournament.config import ConfigError, TournamentConfig
from beclone.tournament.results import ResultStore, read_results, write_json_atomic
from beclone.tournament.schedule import GameSpec, build_schedule, file_hash, on_map

HARD_KILL_GRACE_S = 10.0
BACKENDS = ("local", "ray")


# --------------------------------------------------------------------------- one game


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


# --------------------------------------------------------------------------- executors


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


# --------------------------------------------------------------------------- the phase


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
