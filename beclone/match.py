"""The one game loop: two seats on the engine, a cycle at a time; every face plays its games through it.

:class:`Match` is one game. Its :meth:`Match.cycle_step` is the loop's body,
and ``beclone play``, tournaments (:func:`play_match`), ``parallel_env``,
``VecEnv``, demonstration recording and the evaluations all call it, so a
rule of the loop lives here once:

1. seats played by a policy decide, each on its own view of the same state
   (player 0 does not see player 1's new orders, nor the other way round);
2. seat 0's commands are issued, then seat 1's; a seat given by the caller
   (a learner's decoded action, a recorder's filtered commands) is asked for
   its commands at its turn, so seat 1's decoding sees seat 0's reservations,
   as in gym-microrts;
3. the cycle runs; the game ends at game over or at the cycle limit, exactly
   as microRTS's ``Game`` loop.

**Seeds.** ``seed`` seeds the game's generator (random damage, cancel-random)
and, by one rule, :func:`player_seed`, the view of each player
(``seed * 2 + 1 + player``), from which a policy's ``rng`` is re-seeded at
reset. The same seed therefore plays the same game whichever face runs it.

**Skipping.** Every policy is asked every cycle, as microRTS asks its AIs.
When every seat is a policy marked ``acts_only_when_idle`` and nobody is
idle, the clock jumps straight to the next cycle in which an action finishes
(while nothing watches every cycle: no trace, no ``on_cycle``); that leaves
exactly the same game. (Asking such a policy only when it has an idle unit
would not: the abstraction-layer bots keep orders that they update every
cycle, and RangedRush against WorkerDefense on ``TwoBasesBarracks16x16``
then ends at cycle 525 instead of 545. The env's runners did that before they
played through this loop, so their bots could play other games than
``beclone play``.)

**Openings.** With ``opening=N`` the first ``N`` cycles of the game are played
by seeded uniformly random players (:class:`agents.random_ai.RandomAI`) in
place of the seats' policies, which are asked from cycle ``N`` on. Their seeds
derive from the game seed (:func:`opening_seed`), so every seed opens its own
game: deterministic players, who play one game whatever the seed, play one game
per opening, and the game does not start where games without an opening start
(evaluation games apart from training games). Seats played by the caller are
left alone.

**Faults** end the game against the faulty player, as in microRTS's
tournaments: a policy that raises (``crash``), returns something that is not
a list of ``(unit_id, UnitAction)`` pairs or, with ``strict``, commands units
that are not its own (``invalid``), or takes longer than ``time_budget``
seconds plus a 20 ms tolerance for one decision (``timeout``). Illegal
actions, actions for dead or busy units are not faults: the engine handles
them as the reference does and they are counted per player.

**The game's digest.** Every command that enters the game passes through one
method, :meth:`Match.record`, with the cycle and the seat, and is kept there
for an incremental hash (BLAKE2b, 128 bits; folded in bulk when the digest is
read or enough cycles have gathered, which hashes the same bytes): the map, the unit-type version
and the conflict policy, then per cycle in which a seat issued anything the
cycle, the seat and its ``(unit_id, action)`` list in order (as fixed-width
integers: cheap enough for the envs' hot path), and at the end
the final cycle, the winner, the reason, the faulty seat and each player's
money and totals (harvested, returned, produced, lost, killed, damage dealt),
so that a game whose random rolls differ under the same commands differs too.
:attr:`MatchResult.digest` is its hex form. The seed is left out on purpose:
two games whose players issued the same commands at the same cycles are one
game whatever their seeds (deterministic bots give the same game for every
seed), and counting distinct games means counting distinct digests. Cycles in
which nobody issued anything add nothing, so a game skipped through its quiet
cycles has the digest of the same game played cycle by cycle, and every face
(``beclone play``, tournaments, the envs, demonstrations) gets the same one.
"""

from __future__ import annotations

import hashlib
import struct
import time as _time
import traceback
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

from beclone.engine.actions import UnitAction
from beclone.engine.game import GameState, IssueReport
from beclone.engine.maps import GameMap, load_map
from beclone.engine.trace import TraceWriter
from beclone.engine.view import View
from beclone.policy import PolicyLike, policy_name

TIMEOUT_TOLERANCE_S = 0.020
#: The orders a caller gives a seat for one cycle (see :meth:`Match.cycle_step`).
Orders = list | Callable[[int], list] | None
REASONS = ("elimination", "time_limit", "crash", "timeout", "invalid")


@dataclass
class PlayerSummary:
    """Per-player figures of one game."""

    name: str
    harvested: int = 0
    returned: int = 0
    produced: int = 0
    lost: int = 0
    killed: int = 0
    illegal: int = 0
    invalid: int = 0
    decisions: int = 0
    mean_decision_ms: float = 0.0
    max_decision_ms: float = 0.0
    produced_by_type: dict[str, int] = field(default_factory=dict)


@dataclass
class MatchResult:
    """The outcome of one game."""

    map: str
    seed: int
    winner: int  # 0, 1, or -1 for a draw
    cycles: int
    reason: str
    players: list[PlayerSummary]
    fault_player: int = -1
    fault: str = ""
    #: the game's digest (see the module docstring): equal digests, the same game
    digest: str = ""

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


class Fault(Exception):
    """A seat's fault: ``player`` (0 or 1), ``reason`` (``"crash"``, ``"timeout"`` or ``"invalid"``) and ``message``.

    ``Match.decide`` raises it; a match that ends on it keeps it as ``Match.fault``.
    """

    def __init__(self, player: int, reason: str, message: str):
        super().__init__(message)
        self.player = player
        self.reason = reason
        self.message = message


def _validate(raw: Any, player: int, gs: GameState, strict: bool) -> list[tuple[int, UnitAction]]:
    if raw is None:
        return []
    if not isinstance(raw, (list, tuple)):
        raise Fault(player, "invalid", f"act() returned {type(raw).__name__}, expected a list of (unit_id, UnitAction)")
    out = []
    unit = gs.unit
    for item in raw:
        if type(item) is tuple and len(item) == 2 and type(item[0]) is int and type(item[1]) is UnitAction:
            uid = item[0]  # the usual case, tested by exact types; anything else gets the full tests below
        else:
            if not (isinstance(item, (list, tuple)) and len(item) == 2):
                raise Fault(player, "invalid", f"act() returned {item!r}, expected (unit_id, UnitAction) pairs")
            uid, action = item
            if isinstance(uid, bool) or not isinstance(uid, int) or not isinstance(action, UnitAction):
                raise Fault(player, "invalid", f"act() returned {item!r}, expected (int unit_id, UnitAction)")
            item = (uid, action)
        if strict:
            u = unit(uid)
            if u is not None and u.player != player:
                raise Fault(player, "invalid", f"act() commands unit {uid}, which belongs to player {u.player}")
        out.append(item)
    return out


_HEAD = struct.Struct("<qqq").pack
_COMMAND = struct.Struct("<qqqqqq").pack
#: unit types as numbers in the digest (other names are written out)
_TYPE_CODE = {None: 0, "Resource": 1, "Base": 2, "Barracks": 3, "Worker": 4, "Light": 5, "Heavy": 6, "Ranged": 7}


#: recorded cycles kept before they are folded into the hash (bounds what a long game holds)
_FOLD_EVERY = 64


def _encode(time: int, seat: int, commands: list | tuple) -> bytes:
    """One seat's commands of one cycle as digest bytes: fixed-width integers, or their text when they are not."""
    try:
        return _HEAD(time, seat, len(commands)) + b"".join(
            [_COMMAND(u, a[0], a[1], a[2], a[3], _TYPE_CODE[a[4]]) for u, a in commands]
        )
    except (struct.error, KeyError, TypeError):
        return f"{time} {seat}:{[(u, *a) for u, a in commands]!r}\n".encode()


def player_seed(game_seed: int, player: int) -> int:
    """The seed of ``player``'s view in the game seeded ``game_seed``: the one rule every face uses."""
    return game_seed * 2 + 1 + player


def opening_seed(game_seed: int, player: int) -> int:
    """The seed of ``player``'s random opening in the game seeded ``game_seed`` (apart from the views' seeds)."""
    h = hashlib.sha256(f"opening {game_seed} {player}".encode()).digest()
    return int.from_bytes(h[:8], "little") & 0x7FFFFFFFFFFFFFFF


class Match:
    """One game between two seats on the engine (see the module docstring).

    ``policies[p]`` plays seat ``p``, or is ``None`` for a seat whose commands
    the caller gives each cycle (a learner, a recorder). With ``events`` the
    engine's events of each cycle are kept in :attr:`events` (the env's
    rewards read them). ``trace`` writes a golden-format trace; ``on_cycle``
    is called with the game after every cycle.
    """

    def __init__(
        self,
        game_map: GameMap | str,
        policies: tuple[PolicyLike | None, PolicyLike | None] | list,
        *,
        max_cycles: int = 3000,
        utt: int = 2,
        conflicts: str | int = "cancel-both",
        seed: int = 0,
        partial: bool = False,
        time_budget: float | None = None,
        strict: bool = True,
        trace: str | None = None,
        on_cycle: Callable[[GameState], None] | None = None,
        names: tuple[str, str] | None = None,
        events: bool = False,
        opening: int = 0,
    ):
        self.map = load_map(game_map) if isinstance(game_map, str) else game_map
        self.seed = int(seed)
        self.max_cycles = int(max_cycles)
        self.time_budget = time_budget
        self.strict = strict
        self.on_cycle = on_cycle
        self.policies = tuple(policies)
        self.names = names or tuple(policy_name(p) if p is not None else "learner" for p in self.policies)
        self.gs = gs = self.map.new_game(utt, conflicts, self.seed)
        self.views = tuple(View(gs, p, partial, player_seed(self.seed, p)) for p in (0, 1))
        if isinstance(opening, bool) or not isinstance(opening, int) or opening < 0:
            raise ValueError(f"opening: expected 0 or more cycles of random play, got {opening!r}")
        self.opening = opening
        self._openers: tuple[Any, Any] = (None, None)
        if opening:
            from agents.random_ai import RandomAI

            openers = []
            for p in (0, 1):
                if self.policies[p] is None:
                    openers.append(None)
                    continue
                opener = RandomAI(seed=opening_seed(self.seed, p))
                opener.reset(p, self.views[p])
                openers.append(opener)
            self._openers = tuple(openers)
        self.events: list | None = [] if events else None
        self._events = events
        self.reports: list[IssueReport | None] = [None, None]
        self.quiet = False
        #: whether the last cycle ended the game by game over (``gs.gameover()`` after it)
        self.finished = False
        self.fault: Fault | None = None
        self.over = False
        self._dec_n = [0, 0]
        self._dec_sum = [0.0, 0.0]
        self._dec_max = [0.0, 0.0]
        self._writer = TraceWriter(trace) if trace else None
        self._hash = hashlib.blake2b(digest_size=16)
        self._hash.update(f"{self.map.name}|utt {utt}|conflicts {conflicts}\n".encode())
        self._unhashed: list[tuple[int, int, tuple]] = []  # recorded commands not yet folded into the hash
        watched = self._writer is not None or on_cycle is not None
        self._jump = not watched and all(
            p is not None and bool(getattr(p, "acts_only_when_idle", False)) for p in self.policies
        )
        try:
            for p in (0, 1):
                pol = self.policies[p]
                if pol is None:
                    continue
                try:
                    pol.reset(p, self.views[p])
                except (Exception, SystemExit) as e:  # a policy's sys.exit() is its crash, not the caller's exit
                    raise Fault(p, "crash", f"reset() raised {type(e).__name__}: {e}") from e
            if self._writer:
                self._writer.init(gs)
        except Fault as f:
            self._end(f)

    # ------------------------------------------------------------------ loop
    def decide(self, seat: int) -> list[tuple[int, UnitAction]]:
        """Ask seat ``seat``'s policy for its commands (timed, validated; a fault raises ``Fault``)."""
        gs = self.gs
        t0 = _time.perf_counter()
        try:
            raw = self.policies[seat].act(self.views[seat])
        except (Exception, SystemExit) as e:  # a policy's sys.exit() is its crash, not the caller's exit
            tb = traceback.format_exception_only(type(e), e)[-1].strip()
            raise Fault(seat, "crash", f"act() raised at t={gs.time}: {tb}") from e
        dt = _time.perf_counter() - t0
        self._dec_n[seat] += 1
        self._dec_sum[seat] += dt
        if dt > self._dec_max[seat]:
            self._dec_max[seat] = dt
        budget = self.time_budget
        if budget is not None and dt > budget + TIMEOUT_TOLERANCE_S:
            raise Fault(
                seat, "timeout", f"act() took {dt * 1000:.0f} ms at t={gs.time} (budget {budget * 1000:.0f} ms)"
            )
        return _validate(raw, seat, gs, self.strict)

    def record(self, seat: int, commands: list) -> None:
        """Every command entering the game passes here, once, before it is issued (see the module doc)."""
        if commands:
            # kept as they are (a copy of the list) and folded into the hash in bulk, when the digest is asked for
            # or enough have gathered: the bytes hashed, and so the digest, are those of one update per record
            pending = self._unhashed
            pending.append((self.gs.time, seat, tuple(commands)))
            if len(pending) >= _FOLD_EVERY:
                self._fold()
        if self._writer:
            self._writer.actions(self.gs.time, seat, commands)

    def _fold(self) -> None:
        """Fold the recorded commands not hashed yet into the digest's hash."""
        pending = self._unhashed
        if pending:
            self._hash.update(b"".join([_encode(t, seat, commands) for t, seat, commands in pending]))
            pending.clear()

    def cycle_step(self, orders: tuple[Orders, Orders] = (None, None)) -> bool:
        """Play one cycle; return whether the game has ended (game over, the cycle limit or a fault).

        ``orders[p]`` for a seat without a policy: its commands, a list, or a
        function of the seat called at the seat's turn to issue; ``None`` gives
        it nothing. A seat with a policy ignores ``orders`` unless given a list
        (what the caller decided for it, e.g. the expert's commands a recorder
        filtered). After the call, :attr:`reports` holds each seat's
        ``IssueReport`` (``None`` when nothing was issued), :attr:`quiet` says
        whether the cycle was quiet (nothing issued, nothing finished: the board
        is as before but the clock) and, with ``events``, :attr:`events` holds
        the cycle's events.
        """
        if self.over:
            return True
        gs = self.gs
        p0, p1 = self.policies
        c0, c1 = orders
        try:
            if self._jump and gs.idle_count(0) == 0 and gs.idle_count(1) == 0:
                gs.skip_quiet_cycles(self.max_cycles - 1)
            if gs.time < self.opening:
                o0, o1 = self._openers
                if o0 is not None and not isinstance(c0, list):
                    c0 = o0.act(self.views[0])
                if o1 is not None and not isinstance(c1, list):
                    c1 = o1.act(self.views[1])
            if p0 is not None and not isinstance(c0, list):
                c0 = self.decide(0)
            if p1 is not None and not isinstance(c1, list):
                c1 = self.decide(1)
        except Fault as f:
            self._end(f)
            return True
        events = self._events
        if events:
            gs.events = self.events = []
        reports = self.reports
        # seat 0 is issued before seat 1 is asked for its commands (a caller's function sees seat 0's orders)
        if c0 is None:
            c0 = []
        elif not isinstance(c0, list):
            c0 = c0(0) or []
        self.record(0, c0)
        reports[0] = gs.issue(0, c0) if c0 else None
        if c1 is None:
            c1 = []
        elif not isinstance(c1, list):
            c1 = c1(1) or []
        self.record(1, c1)
        reports[1] = gs.issue(1, c1) if c1 else None
        # (the next completion is only looked up when nothing was issued)
        self.quiet = (
            reports[0] is None and reports[1] is None and ((nxt := gs.next_completion()) is None or nxt > gs.time + 1)
        )
        self.finished = over = gs.cycle()
        if events:
            gs.events = None
        if self._writer:
            self._writer.after_cycle(gs)
        if self.on_cycle is not None:
            self.on_cycle(gs)
        if over or gs.time >= self.max_cycles:
            self._end(None)
            return True
        return False

    def play(self) -> MatchResult:
        """Play to the end; the result."""
        while not self.cycle_step():
            pass
        return self.result()

    def _end(self, fault: Fault | None) -> None:
        self.over = True
        self.fault = fault
        if self._writer:
            self._writer.close()
            self._writer = None

    def close(self) -> None:
        """End a game left unfinished (its trace, if any, is written as far as it went)."""
        if not self.over:
            self._end(None)

    # ---------------------------------------------------------------- result
    def digest(self) -> str:
        """The game's digest so far, closed by how it stands now (see the module docstring)."""
        gs = self.gs
        fault = self.fault
        if fault is not None:
            end = f"end {gs.time} winner {1 - fault.player} {fault.reason} fault {fault.player}"
        else:
            end = f"end {gs.time} winner {gs.winner()} {'elimination' if gs.gameover() else 'time_limit'} fault -1"
        for p in (0, 1):
            st = gs.stats[p]
            end += f" | {gs.res[p]} {st.harvested} {st.returned} {st.produced} {st.lost} {st.killed} {st.damage_dealt}"
        self._fold()
        h = self._hash.copy()
        h.update(end.encode())
        return h.hexdigest()

    def result(self) -> MatchResult:
        """The game's result (a game not over yet reads as at the cycle limit)."""
        gs = self.gs
        fault = self.fault
        if fault is not None:
            winner, reason = 1 - fault.player, fault.reason
        else:
            winner = gs.winner()
            reason = "elimination" if gs.gameover() else "time_limit"
        players = []
        for p in (0, 1):
            s = gs.stats[p]
            n = self._dec_n[p]
            players.append(
                PlayerSummary(
                    name=self.names[p],
                    harvested=s.harvested,
                    returned=s.returned,
                    produced=s.produced,
                    lost=s.lost,
                    killed=s.killed,
                    illegal=s.illegal,
                    invalid=s.invalid,
                    decisions=n,
                    mean_decision_ms=1000 * self._dec_sum[p] / n if n else 0.0,
                    max_decision_ms=1000 * self._dec_max[p],
                    produced_by_type=dict(s.produced_by_type),
                )
            )
        return MatchResult(
            map=self.map.name,
            seed=self.seed,
            winner=winner,
            cycles=gs.time,
            reason=reason,
            players=players,
            fault_player=fault.player if fault else -1,
            fault=fault.message if fault else "",
            digest=self.digest(),
        )


def play_match(
    game_map: GameMap | str,
    p0: PolicyLike,
    p1: PolicyLike,
    *,
    max_cycles: int = 3000,
    utt: int = 2,
    conflicts: str | int = "cancel-both",
    seed: int = 0,
    partial: bool = False,
    time_budget: float | None = None,
    strict: bool = True,
    trace: str | None = None,
    on_cycle: Callable[[GameState], None] | None = None,
    names: tuple[str, str] | None = None,
    opening: int = 0,
) -> MatchResult:
    """Play one game between two policies and return its result (a :class:`Match` played to its end)."""
    names = names or (policy_name(p0), policy_name(p1))
    match = Match(
        game_map,
        (p0, p1),
        max_cycles=max_cycles,
        utt=utt,
        conflicts=conflicts,
        seed=seed,
        partial=partial,
        time_budget=time_budget,
        strict=strict,
        trace=trace,
        on_cycle=on_cycle,
        names=names,
        opening=opening,
    )
    try:
        return match.play()
    finally:
        match.close()
