"""The game state of microRTS and its two rule-bearing operations: issue and cycle.

:meth:`GameState.issue` is microRTS's ``issueSafe`` followed by ``issue``. It
takes a player action's ``(unit_id, action)`` pairs in order:

1. an action for a unit that does not exist or belongs to the other player is
   ignored and counted;
2. an action that is not in the unit's legal list becomes ``wait`` of the
   illegal action's own duration;
3. the action's reservations (the target cell of a move or produce, the cost of
   a produce) are checked pairwise against every pending action of both
   players, in issue order. Against an action issued in the same cycle, the
   conflict policy decides and a cancelled action becomes
   ``wait(min(d_old, d_new))``; against an action from an earlier cycle only the
   new one is cancelled, into ``wait(-1)`` (idle again after the next cycle);
4. the action is stored under its unit. A unit that already has a pending
   action (a second action for it in the same player action, or a unit still
   busy with an action from an earlier cycle) has that action *replaced*: the
   checks of step 3 ran against it like against any other, then the old
   action, its reservations and its scheduled completion are gone. The new
   action keeps the old one's place in issue order, as a re-``put`` in
   microRTS's ``LinkedHashMap`` of unit actions does.

With ``busy_units="refuse"`` (not microRTS) step 4 instead ignores and counts
an action for a unit that has a pending action; see :class:`IssueReport`.

:meth:`GameState.cycle` is microRTS's ``cycle``: the clock ticks first, then every
action whose duration has elapsed takes effect, in issue order, even the
action of a unit killed earlier in the same cycle.

Work is proportional to events: pending actions are indexed by the cycle they
finish in, cells by an occupancy list, and reservations by a cell map and a
per-player table of pending productions.
"""

from __future__ import annotations

import random
from collections.abc import Callable
from dataclasses import dataclass, field
from numbers import Integral
from operator import attrgetter

from beclone.engine import legal as _legal
from beclone.engine.actions import (
    ATTACK,
    DX,
    DY,
    HARVEST,
    MOVE,
    NONE,
    PRODUCE,
    RETURN,
    UnitAction,
)
from beclone.engine.legal import ResourceUsage
from beclone.engine.state import (
    Assignment,
    Unit,
    _set_x,
    _set_y,
    copy_unit,
    mark_removed,
    move_unit,
    set_hp,
    set_resources,
)
from beclone.engine.units import UnitType, UnitTypeTable, unit_type_table

_new_ledger = object.__new__
_cost_of = attrgetter("cost")

CANCEL_BOTH, CANCEL_RANDOM, CANCEL_ALTERNATING = 1, 2, 3
CONFLICT_POLICIES = {
    "cancel-both": CANCEL_BOTH,
    "cancel-random": CANCEL_RANDOM,
    "alternating": CANCEL_ALTERNATING,
}

# Event kinds (tuples appended to GameState.events when it is a list).
EV_ISSUE = "issue"  # (kind, player, unit_id, effective action, requested action)
EV_HARVEST = "harvest"  # (kind, player, unit_id, amount)
EV_RETURN = "return"  # (kind, player, unit_id, amount)
EV_PRODUCE = "produce"  # (kind, player, new unit_id, type name)
EV_ATTACK = "attack"  # (kind, player, unit_id, target_id, target_player, damage)
EV_DEATH = "death"  # (kind, player, unit_id, type name)


BUSY_UNITS = ("replace", "refuse")


def conflict_policy_id(policy: str | int) -> int:
    """Accept 'cancel-both' | 'cancel-random' | 'alternating' or microRTS's 1, 2, 3."""
    if isinstance(policy, int) and policy in (1, 2, 3):
        return policy
    try:
        return CONFLICT_POLICIES[str(policy)]
    except KeyError:
        raise ValueError(f"conflict policy must be one of {', '.join(CONFLICT_POLICIES)}, not {policy!r}") from None


@dataclass
class PlayerStats:
    """What happened to one player over a game: completed effects, and the sums of its :class:`IssueReport` counts."""

    harvested: int = 0
    returned: int = 0
    produced: int = 0
    lost: int = 0
    killed: int = 0
    damage_dealt: int = 0
    illegal: int = 0
    unknown_unit: int = 0
    foreign_unit: int = 0
    busy_unit: int = 0
    cancelled: int = 0
    replaced: int = 0
    duplicate: int = 0
    produced_by_type: dict[str, int] = field(default_factory=dict)

    @property
    def invalid(self) -> int:
        """Actions the engine did not carry out as asked."""
        return self.illegal + self.unknown_unit + self.foreign_unit + self.busy_unit

    def copy(self) -> PlayerStats:
        c = PlayerStats.__new__(PlayerStats)
        c.__dict__.update(self.__dict__)
        c.produced_by_type = dict(self.produced_by_type)
        return c


@dataclass
class IssueReport:
    """What happened to the actions of one ``issue`` call.

    ``issued`` counts the actions stored under a unit (step 4 of ``issue``);
    ``unknown_unit``, ``foreign_unit`` and ``busy_unit`` count the ones ignored
    (``busy_unit`` only with ``busy_units="refuse"``); ``illegal`` counts issued
    actions that became ``wait``, ``cancelled`` the conflict cancellations
    (new and old actions alike). ``replaced`` counts issued actions that took
    the place of a pending action from before this call (a unit still busy),
    ``duplicate`` those that took the place of an action given to the same unit
    earlier in this call. Replacing is microRTS's rule, not a fault, so
    :attr:`invalid` leaves those two out.
    """

    issued: int = 0
    illegal: int = 0
    unknown_unit: int = 0
    foreign_unit: int = 0
    busy_unit: int = 0
    cancelled: int = 0
    replaced: int = 0
    duplicate: int = 0

    @property
    def invalid(self) -> int:
        """Actions not carried out as asked: illegal ones and ignored ones."""
        return self.illegal + self.unknown_unit + self.foreign_unit + self.busy_unit


class GameState:
    """A microRTS game: the board, the clock, both players' money and pending actions.

    Units live in ``units`` in unit-list order (map order, then produced units in
    the order they appeared). ``events`` may be set to a list to collect event
    tuples (see the ``EV_*`` constants); it is ``None`` by default.
    ``busy_units`` is ``"replace"`` (microRTS: an action for a unit with a
    pending action replaces it) or ``"refuse"`` (such actions are ignored and
    counted as ``busy_unit``).
    """

    def __init__(
        self,
        width: int,
        height: int,
        terrain: bytes | bytearray | list[int],
        resources: list[int],
        units: list[Unit],
        utt: UnitTypeTable | None = None,
        conflict_policy: str | int = CANCEL_BOTH,
        seed: int | None = 0,
        next_id: int | None = None,
        name: str = "",
        busy_units: str = "replace",
    ):
        if busy_units not in BUSY_UNITS:
            raise ValueError(f"busy_units must be one of {', '.join(BUSY_UNITS)}, not {busy_units!r}")
        self.busy_units = busy_units
        self.width = width
        self.height = height
        self.terrain = bytes(terrain)
        self.utt = utt or unit_type_table(2)
        self.conflict_policy = conflict_policy_id(conflict_policy)
        self.name = name
        self.time = 0
        self.res = list(resources)
        self.units: list[Unit] = []
        self._grid: list[Unit | None] = [None] * (width * height)
        self._occ = bytearray(self.terrain)  # 1 where a wall or a unit is, else 0 (kept so by every move)
        self._owned: list[list[Unit]] = [[] for _ in self.res]  # per player, unit-list order
        self._neutral: list[Unit] = []  # resource piles (player -1), unit-list order
        self._by_id: dict[int, Unit] = {}
        self._counts = [0] * len(self.res)
        self._busy = [0] * len(self.res)  # units with a pending action, per player
        self.pending: dict[int, Assignment] = {}
        self._by_finish: dict[int, list[Assignment]] = {}
        self._reserved: dict[int, Assignment] = {}
        self._producing: list[dict[int, Assignment]] = [{} for _ in self.res]
        self._seq = 0
        self._batch = 0  # issue calls so far: tells a duplicate from a replaced earlier action
        self._cancel_counter = 0
        self._rng = random.Random(seed)
        self._rng_shared = False  # True while a clone shares the generator (copied before the next draw)
        self.stats = [PlayerStats() for _ in self.res]
        self.events: list | None = None
        self._nbrs = _legal.neighbour_table(width, height)
        self._nbr_bits = _legal.neighbour_bits_table(width, height)
        self._around = _legal.neighbour_getters(width, height)
        self._attacks = _legal.attack_table(width, height)
        self._produce = _legal.produce_table(self.utt)
        self._cheapest = _legal.cheapest_produce(self.utt)
        for u in units:
            self._place(u)
        self.next_id = next_id if next_id is not None else max((u.id for u in units), default=-1) + 1

    @property
    def rng(self) -> random.Random:
        """The game's generator (cancel-random conflicts, unit-type table 3's damage)."""
        if self._rng_shared:
            g = random.Random()
            g.setstate(self._rng.getstate())
            self._rng = g
            self._rng_shared = False
        return self._rng

    # ------------------------------------------------------------------ queries
    def in_bounds(self, x: int, y: int) -> bool:
        return 0 <= x < self.width and 0 <= y < self.height

    def unit_at(self, x: int, y: int) -> Unit | None:
        if 0 <= x < self.width and 0 <= y < self.height:
            return self._grid[x + y * self.width]
        return None

    def unit(self, uid: int) -> Unit | None:
        """The live unit with this ID, or None."""
        return self._by_id.get(uid)

    def is_wall(self, x: int, y: int) -> bool:
        return not (0 <= x < self.width and 0 <= y < self.height) or self.terrain[x + y * self.width] != 0

    def occupancy(self) -> bytearray:
        """Per cell (``x + y * width``), 1 where a wall or a unit is, else 0: a fresh copy the caller may change.

        microRTS's ``getAllFree``, negated; reservations do not count.
        """
        return bytearray(self._occ)

    def free(self, x: int, y: int) -> bool:
        """microRTS's ``free``: in the map, no wall, no unit, not the target of a pending move or produce."""
        if not (0 <= x < self.width and 0 <= y < self.height):
            return False
        c = x + y * self.width
        return self.terrain[c] == 0 and self._grid[c] is None and c not in self._reserved

    def is_idle(self, unit: Unit) -> bool:
        return unit._id not in self.pending

    def assignment(self, unit: Unit) -> Assignment | None:
        return self.pending.get(unit._id)

    def reserved_cells(self):
        """Cells targeted by a pending move or produce (a read-only view of keys)."""
        return self._reserved.keys()

    def reserved_money(self, player: int) -> int:
        """Money the player's pending productions reserve."""
        d = self._producing[player]
        return sum(map(_cost_of, d.values())) if d else 0

    def reserved_money_by_player(self) -> list[int]:
        """:meth:`reserved_money` of every player, in player order (a fresh list)."""
        producing = self._producing
        if len(producing) == 2:  # two players, written out (no comprehension to call)
            a, b = producing
            return [sum(map(_cost_of, a.values())) if a else 0, sum(map(_cost_of, b.values())) if b else 0]
        return [sum(map(_cost_of, d.values())) if d else 0 for d in producing]

    def unit_counts(self) -> tuple[int, ...]:
        return tuple(self._counts)

    def gameover(self) -> bool:
        """True when no player-owned unit is left or only one player has units."""
        c = self._counts
        if len(c) == 2:
            return not (c[0] and c[1])
        return sum(1 for n in c if n > 0) <= 1

    def idle_units(self, player: int) -> list[Unit]:
        """The player's units that have no pending action, in unit-list order."""
        pending = self.pending
        return [u for u in self._owned[player] if u._id not in pending]

    def idle_ids(self, player: int) -> set[int]:
        """The IDs of :meth:`idle_units` (a fresh set)."""
        if self._counts[player] == self._busy[player]:
            return set()
        pending = self.pending
        return {i for u in self._owned[player] if (i := u._id) not in pending}

    def units_of(self, player: int) -> list[Unit]:
        """The units of ``player`` (-1: the resource piles) in unit-list order (a fresh list)."""
        return list(self._owned[player] if player >= 0 else self._neutral)

    def idle_count(self, player: int) -> int:
        """How many of the player's units have no pending action (O(1))."""
        return self._counts[player] - self._busy[player]

    def winner(self) -> int:
        """The only player with units left, else -1."""
        w = -1
        for p, c in enumerate(self._counts):
            if c > 0:
                if w != -1:
                    return -1
                w = p
        return w

    def next_completion(self) -> int | None:
        """The earliest cycle at which a pending action finishes, or None."""
        return min(self._by_finish) if self._by_finish else None

    def duration(self, unit: Unit, action: UnitAction) -> int:
        """How long ``action`` lasts for ``unit`` (an unknown produce type counts 10)."""
        try:
            return action.duration(unit._type, self.utt)
        except KeyError:
            return 10

    # ---------------------------------------------------------------- legality
    # the rules of legality and reservations live in beclone.engine.legal; these are the same functions
    legal_actions = _legal.legal_actions
    is_legal = _legal.is_legal
    unit_options = _legal.unit_options
    options_key = _legal.options_key
    options_keys = _legal.options_keys
    usage = _legal.usage
    action_allowed = _legal.action_allowed

    def resource_usage(self) -> ResourceUsage:
        """The ledger of every pending action of both players (a fresh copy)."""
        r = _new_ledger(ResourceUsage)
        r.cells = set(self._reserved)
        r.money = money = [0] * len(self._producing)
        for p, d in enumerate(self._producing):
            if d:
                money[p] = sum(map(_cost_of, d.values()))
        return r

    # ------------------------------------------------------------------- issue
    def issue(self, player: int, actions) -> IssueReport:
        """Issue one player's actions, a sequence of ``(unit_id, UnitAction)`` pairs."""
        if type(player) is not int or not 0 <= player < len(self.res):
            if not (isinstance(player, Integral) and 0 <= player < len(self.res)):
                raise ValueError(f"player must be 0..{len(self.res) - 1}, not {player!r}")
            player = int(player)
        rep = IssueReport()
        events = self.events
        pending = self.pending
        by_id = self._by_id
        reserved = self._reserved
        by_finish = self._by_finish
        refuse = self.busy_units == "refuse"
        is_legal = _legal.is_legal
        busy = self._busy
        occ = self._occ
        t = self.time
        w = self.width
        h = self.height
        self._batch = batch = self._batch + 1
        issued = illegal = 0
        for uid, action in actions:
            u = by_id.get(uid)
            if u is None:
                rep.unknown_unit += 1
                continue
            if u._player != player:
                rep.foreign_unit += 1
                continue
            old = pending.get(uid)
            if old is not None:
                if refuse:
                    rep.busy_unit += 1
                    continue
                if old.batch == batch:
                    rep.duplicate += 1
                else:
                    rep.replaced += 1
            requested = action
            at = action.type
            cell = -1  # a legal move's target cell
            # is_legal, its two commonest cases written out: a move with an int direction, a wait of int cycles
            if at == MOVE and type(d := action.parameter) is int and 0 <= d < 4:
                nx, ny = u._x + DX[d], u._y + DY[d]
                ok = 0 <= nx < w and 0 <= ny < h and u._type.can_move and not occ[nx + ny * w]
                if ok:
                    cell = nx + ny * w
            elif at == NONE and type(action.parameter) is int:
                ok = True
            else:
                ok = is_legal(self, u, action)
            if not ok:
                action = UnitAction(NONE, self.duration(u, action))
                at = NONE
                illegal += 1
            elif action.x != -1 or action.y != -1 or action.unit_type is not None:
                action = _canonical(action)  # the same type, parameter and target
            issued += 1
            if at == MOVE and cell < 0:
                d = action.parameter
                cell = u._x + DX[d] + (u._y + DY[d]) * w
            if at == PRODUCE or (at == MOVE and cell in reserved):
                action = self._assign(u, action, rep, old)  # a reservation that may clash
            else:
                # an action that reserves nothing, or a move into a cell nobody reserved: no conflict is possible
                if old is None:
                    seq = self._seq
                    self._seq = seq + 1
                    busy[player] += 1
                else:  # the new action takes the old one's place in issue order
                    self._withdraw(old)
                    seq = old.seq
                if at == NONE:
                    dur = action.parameter
                elif at == MOVE or at == RETURN:
                    dur = u._type.move_time
                elif at == HARVEST:
                    dur = u._type.harvest_time
                else:
                    dur = u._type.attack_time
                finish = t + dur if dur > 1 else t + 1
                a = Assignment(u, action, t, seq, finish, batch)
                if at == MOVE:
                    a.cell = cell
                    reserved[cell] = a
                pending[uid] = a
                lst = by_finish.get(finish)
                if lst is None:
                    by_finish[finish] = [a]
                else:
                    lst.append(a)
            if events is not None:
                events.append((EV_ISSUE, player, uid, action, requested))
        rep.issued = issued
        rep.illegal = illegal
        if (
            illegal
            or rep.cancelled
            or rep.unknown_unit
            or rep.foreign_unit
            or rep.busy_unit
            or rep.replaced
            or rep.duplicate
        ):
            stats = self.stats[player]
            stats.illegal += illegal
            stats.unknown_unit += rep.unknown_unit
            stats.foreign_unit += rep.foreign_unit
            stats.busy_unit += rep.busy_unit
            stats.cancelled += rep.cancelled
            stats.replaced += rep.replaced
            stats.duplicate += rep.duplicate
        return rep

    def _assign(self, u: Unit, action: UnitAction, rep: IssueReport, old: Assignment | None = None) -> UnitAction:
        """Check ``action`` against every pending action (``old``, the unit's own, included), then store it."""
        t = self.time
        p = u._player
        at = action.type
        cell, cost = -1, 0
        if at == MOVE or at == PRODUCE:
            d = action.parameter
            cell = u._x + DX[d] + (u._y + DY[d]) * self.width
            o = self._reserved.get(cell)
            conflicts = [o] if o is not None else None
            if at == PRODUCE:
                cost = self.utt[action.unit_type].cost
                producing = self._producing[p]
                if cost > 0 and producing:
                    money = self.res[p]
                    for o in producing.values():
                        if o.cost + cost > money:
                            if conflicts is None:
                                conflicts = [o]
                            elif o not in conflicts:
                                conflicts.append(o)
                    if conflicts is not None and len(conflicts) > 1:
                        conflicts.sort(key=_seq_key)
            if conflicts is not None:
                action = self._resolve(u, action, conflicts, rep)
                at = action.type
        if old is None:
            seq = self._seq
            self._seq = seq + 1
            if p >= 0:
                self._busy[p] += 1
        else:  # the new action takes the old one's place in issue order
            self._withdraw(old)
            seq = old.seq
        ut = u._type
        if at == NONE:
            dur = action.parameter
        elif at == MOVE or at == RETURN:
            dur = ut.move_time
        elif at == HARVEST:
            dur = ut.harvest_time
        elif at == ATTACK:
            dur = ut.attack_time
        else:
            dur = self.utt[action.unit_type].produce_time
        finish = t + dur if dur > 1 else t + 1
        a = Assignment(u, action, t, seq, finish, self._batch)
        if at == MOVE or at == PRODUCE:
            a.cell = cell
            self._reserved[cell] = a
            if cost:
                a.cost = cost
                self._producing[p][seq] = a
        self.pending[u._id] = a
        lst = self._by_finish.get(finish)
        if lst is None:
            self._by_finish[finish] = [a]
        else:
            lst.append(a)
        return action

    def _resolve(self, u: Unit, action: UnitAction, conflicts: list[Assignment], rep: IssueReport) -> UnitAction:
        """Apply the conflict rules of ``issue`` to a new action against the pending ones it clashes with."""
        t = self.time
        for o in conflicts:
            if o.time == t:
                policy = self.conflict_policy
                if policy == CANCEL_RANDOM:
                    cancel_new = self.rng.randrange(2) == 0
                    cancel_old = not cancel_new
                elif policy == CANCEL_ALTERNATING:
                    cancel_new = self._cancel_counter % 2 == 0
                    cancel_old = not cancel_new
                    self._cancel_counter += 1
                else:
                    cancel_new = cancel_old = True
                m = min(self.duration(o.unit, o.action), self.duration(u, action))
                if cancel_old:
                    self._cancel(o, m)
                    rep.cancelled += 1
                if cancel_new:
                    action = UnitAction(NONE, m)
                    rep.cancelled += 1
            else:
                action = UnitAction(NONE, -1)
                rep.cancelled += 1
        return action

    def _schedule(self, a: Assignment, finish: int) -> None:
        a.finish = finish
        lst = self._by_finish.get(finish)
        if lst is None:
            self._by_finish[finish] = [a]
        else:
            lst.append(a)

    def _unreserve(self, a: Assignment) -> None:
        if a.cell >= 0:
            if self._reserved.get(a.cell) is a:
                del self._reserved[a.cell]
            a.cell = -1
        if a.cost:
            self._producing[a.unit._player].pop(a.seq, None)
            a.cost = 0

    def _withdraw(self, a: Assignment) -> None:
        """Forget a pending action that is being replaced: its reservations and its scheduled completion."""
        self._unreserve(a)
        a.live = False
        lst = self._by_finish.get(a.finish)
        if lst is not None:
            lst.remove(a)
            if not lst:
                del self._by_finish[a.finish]

    def _cancel(self, a: Assignment, duration: int) -> None:
        self._unreserve(a)
        a.action = UnitAction(NONE, duration)
        lst = self._by_finish[a.finish]
        lst.remove(a)
        if not lst:
            del self._by_finish[a.finish]
        self._schedule(a, max(a.time + duration, self.time + 1))

    # ------------------------------------------------------------------- cycle
    def cycle(self) -> bool:
        """Advance one cycle; return whether the game is over."""
        self.time = t = self.time + 1
        ready = self._by_finish.pop(t, None)
        if ready:
            if len(ready) > 1:
                ready.sort(key=_seq_key)
            pending = self.pending
            busy = self._busy
            reserved = self._reserved
            grid = self._grid
            occ = self._occ
            terrain = self.terrain
            w = self.width
            for a in ready:
                if not a.live:
                    continue
                u = a.unit
                uid = u._id
                if pending.get(uid) is a:
                    del pending[uid]
                    if u._player >= 0:
                        busy[u._player] -= 1
                    cell = a.cell
                    if cell >= 0:
                        if reserved.get(cell) is a:
                            del reserved[cell]
                        a.cell = -1
                    if a.cost:
                        self._producing[u._player].pop(a.seq, None)
                        a.cost = 0
                act = a.action
                at = act.type
                if at == MOVE:
                    d = act.parameter
                    nx, ny = u._x + DX[d], u._y + DY[d]
                    if u._alive:
                        c = u._x + u._y * w
                        if grid[c] is u:
                            grid[c] = None
                            occ[c] = terrain[c]
                        c = nx + ny * w
                        grid[c] = u
                        occ[c] = 1
                    _set_x(u, nx)
                    _set_y(u, ny)
                elif at != NONE:
                    self._execute(a)
        c = self._counts
        if len(c) == 2:
            return not (c[0] and c[1])
        return self.gameover()

    def skip_quiet_cycles(self, until: int) -> int:
        """Move the clock over the cycles in which no action would finish; return how many were skipped.

        The clock stops one cycle before the next completion, and at ``until`` at
        the latest. Calling :meth:`cycle` that many times would change nothing but
        the time, so this is exact while no policy needs to act (no unit is idle,
        or the policies act only on idle units).
        """
        nxt = min(self._by_finish) if self._by_finish else until + 1
        target = min(nxt - 1, until)
        if target <= self.time:
            return 0
        skipped = target - self.time
        self.time = target
        return skipped

    def _execute(self, a: Assignment) -> None:
        u = a.unit
        act = a.action
        t = act.type
        if t == NONE:
            return
        w = self.width
        if t == MOVE:
            d = act.parameter
            nx, ny = u._x + DX[d], u._y + DY[d]
            if u._alive:
                grid = self._grid
                if grid[u._x + u._y * w] is u:
                    grid[u._x + u._y * w] = None
                    self._occ[u._x + u._y * w] = self.terrain[u._x + u._y * w]
                grid[nx + ny * w] = u
                self._occ[nx + ny * w] = 1
            move_unit(u, nx, ny)
            return
        if t == ATTACK:
            target = self.unit_at(act.x, act.y)
            if target is None:
                return
            ut = u._type
            lo, hi = ut.min_damage, ut.max_damage
            dmg = lo if lo == hi else self.rng.randint(lo, hi)
            set_hp(target, target._hp - dmg)
            self.stats[u._player].damage_dealt += dmg
            if self.events is not None:
                self.events.append((EV_ATTACK, u._player, u._id, target._id, target._player, dmg))
            if target._hp <= 0:
                if target._player >= 0 and target._player != u._player:
                    self.stats[u._player].killed += 1
                self.remove_unit(target)
            return
        d = act.parameter
        tx, ty = u._x + DX[d], u._y + DY[d]
        if t == HARVEST:
            pile = self.unit_at(tx, ty)
            if pile is not None and pile._type.is_resource and u._type.can_harvest and u._res == 0:
                amount = u._type.harvest_amount
                set_resources(pile, pile._res - amount)
                if pile._res <= 0:
                    self.remove_unit(pile)
                set_resources(u, amount)
                self.stats[u._player].harvested += amount
                if self.events is not None:
                    self.events.append((EV_HARVEST, u._player, u._id, amount))
            return
        if t == RETURN:
            base = self.unit_at(tx, ty)
            if base is not None and base._type.is_stockpile and u._res > 0:
                amount = u._res
                self.res[u._player] += amount
                set_resources(u, 0)
                self.stats[u._player].returned += amount
                if self.events is not None:
                    self.events.append((EV_RETURN, u._player, u._id, amount))
            return
        if t == PRODUCE:
            ptype = self.utt[act.unit_type]
            uid = self.next_id
            self.next_id += 1
            p = u._player
            if self.res[p] - ptype.cost < 0:
                return
            if not self.in_bounds(tx, ty) or self._grid[tx + ty * w] is not None:
                return
            new = Unit(uid, ptype, p, tx, ty, ptype.hp, 0)
            self._place(new)
            self.res[p] -= ptype.cost
            st = self.stats[p]
            st.produced += 1
            st.produced_by_type[ptype.name] = st.produced_by_type.get(ptype.name, 0) + 1
            if self.events is not None:
                self.events.append((EV_PRODUCE, p, uid, ptype.name))

    # ------------------------------------------------------- board mutations
    def _place(self, u: Unit) -> None:
        c = u._x + u._y * self.width
        if self._grid[c] is not None:
            raise ValueError(f"two units on cell ({u._x},{u._y})")
        self._grid[c] = u
        self._occ[c] = 1
        self.units.append(u)
        self._by_id[u._id] = u
        if u._player >= 0:
            self._counts[u._player] += 1
            self._owned[u._player].append(u)
        else:
            self._neutral.append(u)

    def remove_unit(self, u: Unit) -> None:
        """Take a unit off the board, with its pending action (engine use)."""
        if not u._alive:
            return
        mark_removed(u)
        self.units.remove(u)
        (self._owned[u._player] if u._player >= 0 else self._neutral).remove(u)
        del self._by_id[u._id]
        c = u._x + u._y * self.width
        if self._grid[c] is u:
            self._grid[c] = None
            self._occ[c] = self.terrain[c]
        if u._player >= 0:
            self._counts[u._player] -= 1
            self.stats[u._player].lost += 1
        a = self.pending.pop(u._id, None)
        if a is not None:
            if u._player >= 0:
                self._busy[u._player] -= 1
            self._unreserve(a)
            if a.finish > self.time:
                a.live = False
                lst = self._by_finish.get(a.finish)
                if lst is not None:
                    lst.remove(a)
                    if not lst:
                        del self._by_finish[a.finish]
        if self.events is not None:
            self.events.append((EV_DEATH, u._player, u._id, u._type.name))

    def drop_unit(self, u: Unit) -> None:
        """Take a unit off the board without counting it as lost (building partial copies)."""
        events, self.events = self.events, None
        lost = self.stats[u._player].lost if u._player >= 0 else 0
        self.remove_unit(u)
        if u._player >= 0:
            self.stats[u._player].lost = lost
        self.events = events

    # ------------------------------------------------------------------- copy
    def clone(self) -> GameState:
        """A deep copy (same rules, same generator state); nothing done to either reaches the other."""
        return self._copy(None)

    def _copy(self, keep: Callable[[Unit], bool] | None) -> GameState:
        """A deep copy holding only the units ``keep`` accepts (all when None), with their pending actions.

        Units left out vanish without a trace in the copy's statistics, as
        :meth:`drop_unit` would have them. The copy shares the immutable parts
        (terrain, unit-type table, lookup tables) and, until either draws from
        it, the generator.
        """
        g = GameState.__new__(GameState)
        g.width = w = self.width
        g.height = self.height
        g.terrain = self.terrain
        g.utt = self.utt
        g.conflict_policy = self.conflict_policy
        g.name = self.name
        g.busy_units = self.busy_units
        g.time = self.time
        g.res = list(self.res)
        g.next_id = self.next_id
        g._seq = self._seq
        g._batch = self._batch
        g._cancel_counter = self._cancel_counter
        g._rng = self._rng
        g._rng_shared = self._rng_shared = True
        g.stats = [s.copy() for s in self.stats]
        g.events = None
        g._nbrs = self._nbrs
        g._nbr_bits = self._nbr_bits
        g._around = self._around
        g._attacks = self._attacks
        g._produce = self._produce
        g._cheapest = self._cheapest
        grid: list[Unit | None] = [None] * len(self._grid)
        occ = bytearray(self.terrain)
        by_id: dict[int, Unit] = {}
        units = []
        counts = [0] * len(self.res)
        owned: list[list[Unit]] = [[] for _ in self.res]
        neutral: list[Unit] = []
        for u in self.units:
            if keep is not None and not keep(u):
                continue
            v = copy_unit(u)
            units.append(v)
            (owned[v._player] if v._player >= 0 else neutral).append(v)
            c = v._x + v._y * w
            grid[c] = v
            occ[c] = 1
            by_id[v._id] = v
            if v._player >= 0:
                counts[v._player] += 1
        g.units = units
        g._owned = owned
        g._neutral = neutral
        g._grid = grid
        g._occ = occ
        g._by_id = by_id
        g._counts = counts
        busy = [0] * len(self.res)
        pending: dict[int, Assignment] = {}
        by_finish: dict[int, list[Assignment]] = {}
        reserved: dict[int, Assignment] = {}
        producing: list[dict[int, Assignment]] = [{} for _ in self.res]
        for uid, a in self.pending.items():
            v = by_id.get(uid)
            if v is None:
                continue
            b = Assignment(v, a.action, a.time, a.seq)
            b.finish = a.finish
            b.batch = a.batch
            if a.cell >= 0:
                b.cell = a.cell
                reserved[a.cell] = b
            if a.cost:
                b.cost = a.cost
                producing[v._player][a.seq] = b
            pending[uid] = b
            if v._player >= 0:
                busy[v._player] += 1
            lst = by_finish.get(a.finish)
            if lst is None:
                by_finish[a.finish] = [b]
            else:
                lst.append(b)
        g.pending = pending
        g._busy = busy
        g._by_finish = by_finish
        g._reserved = reserved
        g._producing = producing
        return g

    def __repr__(self) -> str:
        return f"GameState({self.name or 'map'} {self.width}x{self.height}, t={self.time}, units={len(self.units)})"


_seq_key = attrgetter("seq")  # issue order


def _canonical(a: UnitAction) -> UnitAction:
    t = a.type
    if t == ATTACK:
        return UnitAction(ATTACK, -1, a.x, a.y)
    if t == PRODUCE:
        return UnitAction(PRODUCE, a.parameter, -1, -1, a.unit_type)
    if a.x != -1 or a.y != -1 or a.unit_type is not None:
        return UnitAction(t, a.parameter)
    return a


def new_unit(uid: int, utype: UnitType, player: int, x: int, y: int, hp: int | None = None, res: int = 0) -> Unit:
    """A unit for building states by hand (tests, scenario maps)."""
    return Unit(uid, utype, player, x, y, utype.hp if hp is None else hp, res)
