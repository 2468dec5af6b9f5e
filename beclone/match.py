"""The game loop of two policies on the engine.

Each cycle both policies see the same state (player 0 does not see player 1's
new orders, nor the other way round), then player 0's actions are issued, then
player 1's, then the cycle runs; the game stops at game over or at the cycle
limit, exactly as microRTS's ``Game`` loop.

Faults end the game against the faulty player, as in microRTS's tournaments:
a policy that raises (``crash``), returns something that is not a list of
``(unit_id, UnitAction)`` pairs or, with ``strict``, commands units that are
not its own (``invalid``), or takes longer than ``time_budget`` seconds plus
a 20 ms tolerance for one decision (``timeout``). Illegal actions, actions for
dead or busy units are not faults: the engine handles them as the reference
does and they are counted per player.
"""

from __future__ import annotations

import time as _time
import traceback
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

from beclone.engine.actions import UnitAction
from beclone.engine.game import GameState
from beclone.engine.maps import GameMap, load_map
from beclone.engine.trace import TraceWriter
from beclone.engine.view import View
from beclone.policy import PolicyLike, policy_name

TIMEOUT_TOLERANCE_S = 0.020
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

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


class _Fault(Exception):
    def __init__(self, player: int, reason: str, message: str):
        super().__init__(message)
        self.player = player
        self.reason = reason
        self.message = message


def _validate(raw: Any, player: int, gs: GameState, strict: bool) -> list[tuple[int, UnitAction]]:
    if raw is None:
        return []
    if not isinstance(raw, (list, tuple)):
        raise _Fault(
            player, "invalid", f"act() returned {type(raw).__name__}, expected a list of (unit_id, UnitAction)"
        )
    out = []
    for item in raw:
        if not (isinstance(item, (list, tuple)) and len(item) == 2):
            raise _Fault(player, "invalid", f"act() returned {item!r}, expected (unit_id, UnitAction) pairs")
        uid, action = item
        if isinstance(uid, bool) or not isinstance(uid, int) or not isinstance(action, UnitAction):
            raise _Fault(player, "invalid", f"act() returned {item!r}, expected (int unit_id, UnitAction)")
        if strict:
            u = gs.unit(uid)
            if u is not None and u.player != player:
                raise _Fault(player, "invalid", f"act() commands unit {uid}, which belongs to player {u.player}")
        out.append((uid, action))
    return out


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
) -> MatchResult:
    """Play one game between two policies and return its result.

    ``seed`` seeds the game's generator (random damage, cancel-random) and the
    per-player seeds that random policies read from their view.
    """
    gmap = load_map(game_map) if isinstance(game_map, str) else game_map
    gs = gmap.new_game(utt, conflicts, seed)
    policies = (p0, p1)
    names = names or (policy_name(p0), policy_name(p1))
    views = (View(gs, 0, partial, seed * 2 + 1), View(gs, 1, partial, seed * 2 + 2))
    dec_n = [0, 0]
    dec_sum = [0.0, 0.0]
    dec_max = [0.0, 0.0]
    writer = TraceWriter(trace) if trace else None
    skippable = all(getattr(p, "acts_only_when_idle", False) for p in policies)
    fault: _Fault | None = None
    try:
        for p in (0, 1):
            try:
                policies[p].reset(p, views[p])
            except Exception as e:
                raise _Fault(p, "crash", f"reset() raised {type(e).__name__}: {e}") from e
        if writer:
            writer.init(gs)
        gameover = gs.gameover() and False  # microRTS runs at least one cycle
        while True:
            if skippable and writer is None and on_cycle is None:
                if gs.idle_count(0) == 0 and gs.idle_count(1) == 0:
                    gs.skip_quiet_cycles(max_cycles - 1)
            chosen = []
            for p in (0, 1):
                t0 = _time.perf_counter()
                try:
                    raw = policies[p].act(views[p])
                except Exception as e:
                    tb = traceback.format_exception_only(type(e), e)[-1].strip()
                    raise _Fault(p, "crash", f"act() raised at t={gs.time}: {tb}") from e
                dt = _time.perf_counter() - t0
                dec_n[p] += 1
                dec_sum[p] += dt
                if dt > dec_max[p]:
                    dec_max[p] = dt
                if time_budget is not None and dt > time_budget + TIMEOUT_TOLERANCE_S:
                    raise _Fault(
                        p,
                        "timeout",
                        f"act() took {dt * 1000:.0f} ms at t={gs.time} (budget {time_budget * 1000:.0f} ms)",
                    )
                chosen.append(_validate(raw, p, gs, strict))
            if writer:
                writer.actions(gs.time, 0, chosen[0])
                writer.actions(gs.time, 1, chosen[1])
            gs.issue(0, chosen[0])
            gs.issue(1, chosen[1])
            gameover = gs.cycle()
            if writer:
                writer.after_cycle(gs)
            if on_cycle is not None:
                on_cycle(gs)
            if gameover or gs.time >= max_cycles:
                break
    except _Fault as f:
        fault = f
    finally:
        if writer:
            writer.close()
    if fault is not None:
        winner, reason = 1 - fault.player, fault.reason
    else:
        winner = gs.winner()
        reason = "elimination" if gs.gameover() else "time_limit"
    players = []
    for p in (0, 1):
        s = gs.stats[p]
        players.append(
            PlayerSummary(
                name=names[p],
                harvested=s.harvested,
                returned=s.returned,
                produced=s.produced,
                lost=s.lost,
                killed=s.killed,
                illegal=s.illegal,
                invalid=s.invalid,
                decisions=dec_n[p],
                mean_decision_ms=1000 * dec_sum[p] / dec_n[p] if dec_n[p] else 0.0,
                max_decision_ms=1000 * dec_max[p],
                produced_by_type=dict(s.produced_by_type),
            )
        )
    return MatchResult(
        map=gmap.name,
        seed=seed,
        winner=winner,
        cycles=gs.time,
        reason=reason,
        players=players,
        fault_player=fault.player if fault else -1,
        fault=fault.message if fault else "",
    )
