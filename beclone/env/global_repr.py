"""The paper's global representation: the whole board in, one command per cycle out.

This is the representation of BeClone and of Huang & Ontañón (2019): five
feature maps, each one-hot encoded over ``n_classes`` values (7 in the paper,
the size of the largest feature), and an action that names one unit by its
cell and tells it what to do.

Observation, ``(height, width, 5 * n_classes)`` float32 (value ``v`` of group
``g`` sets plane ``g * n_classes + min(v, n_classes - 1)``; an empty cell sets
value 0 of every group):

=====  ==============  ===============================================================
 g      feature         values
=====  ==============  ===============================================================
 0      hit points      0 (empty), 1, 2, ..., clipped at n_classes - 1
 1      resources       carried by a unit, or a pile's amount; clipped likewise
 2      owner           0 none (empty or resource pile); egocentric (default): 1 the
                        observer, 2 the opponent; absolute: 1 player 0, 2 player 1
 3      unit type       0 empty, 1 Resource, 2 Base, 3 Barracks, 4 Worker, 5 Light,
                        6 Heavy, 7 Ranged (type id + 1; with 7 classes Ranged reads 6)
 4      action          pending action type: 0 none or wait, 1 move, 2 harvest,
                        3 return, 4 produce, 5 attack
=====  ==============  ===============================================================

Action, ``MultiDiscrete([width, height, n_action_types, 4])``:

=====  ============  ===========================================================
 i      component     meaning
=====  ============  ===========================================================
 0      x             column of the unit to command
 1      y             row of the unit to command
 2      action type   0 wait, 1 move, 2 harvest, 3 return; with ``full_actions``
                      then one ``produce <Type>`` per producible type in type-id
                      order (Base, Barracks, Worker, Light, Heavy, Ranged), and
                      last ``attack`` (the adjacent cell in the direction)
 3      direction     0 up, 1 right, 2 down, 3 left (ignored by wait)
=====  ============  ===========================================================

A wait lasts ``wait_duration`` cycles (default 1: the unit can be commanded
again next cycle). Units the action does not name receive nothing and stay
idle, as in the paper (one command per cycle).

Masks, one ``int8`` array per component, from the engine's legal actions of
the player's *idle* units (busy units cannot be commanded):

* ``x``/``y``: the columns / rows holding an own idle unit;
* ``action type``: the union over own idle units of the types of their legal
  commands;
* ``direction``: the union over own idle units of the directions of their
  legal non-wait commands (only direction 0 when there are none).

A factored mask cannot say "this type only for that unit": a combination
every component allows may still be illegal for the unit actually selected
(or name a cell without an own idle unit). Such a command is not refused: an
illegal command goes to the engine, which turns it into a wait of its own
duration and counts it; a cell without an own idle unit gives no command.
Both are counted as invalid in the env's ``infos``. When the player has no
idle unit, every component allows only 0 and the action is a no-op.

With ``partial=True`` the non-own units a player cannot see are left out of
its observation (their cells read as empty).

With ``rotate=True`` player 1 sees the board turned 180 degrees (cell
``(x, y)`` at ``(w-1-x, h-1-y)``, directions up/down and left/right swapped)
and its actions are mapped back, so one network can play both seats.
"""

from __future__ import annotations

import numpy as np

from beclone.engine.actions import ATTACK, DX, DY, HARVEST, MOVE, NONE, PRODUCE, RETURN, UnitAction
from beclone.engine.game import GameState
from beclone.engine.legal import neighbour_table
from beclone.engine.units import TYPE_NAMES
from beclone.env.representations import BaseRepresentation

N_FEATURES = 5
# the direction of each adjacent offset (dx, dy)
_ADJACENT = {(DX[d], DY[d]): d for d in range(4)}
_BIT = (1, 2, 4, 8)
# the commands an action can stand for, built once (shared immutable values)
_DIR_ACTIONS = {t: tuple(UnitAction(t, d) for d in range(4)) for t in (MOVE, HARVEST, RETURN)}
_PRODUCE_ACTIONS = {name: tuple(UnitAction(PRODUCE, d, -1, -1, name) for d in range(4)) for name in TYPE_NAMES}
_HARVEST_BIT, _RETURN_BIT, _MOVE_BIT = 1 << HARVEST, 1 << RETURN, 1 << MOVE


def _ones(bits: int) -> tuple[int, ...]:
    """The indices of the set bits of ``bits``, in increasing order."""
    return tuple(i for i in range(bits.bit_length()) if bits >> i & 1)


_ONES = tuple(_ones(b) for b in range(16))  # for direction sets
_FLIP_BITS = tuple(((b << 2) | (b >> 2)) & 15 for b in range(16))  # direction d shows as (d + 2) % 4


class GlobalRepresentation(BaseRepresentation):
    """Observation, action and mask layout of the paper (see the module docstring)."""

    name = "global"
    version = 1

    def __init__(
        self,
        width: int,
        height: int,
        *,
        full_actions: bool = False,
        egocentric: bool = True,
        n_classes: int = 7,
        rotate: bool = False,
        wait_duration: int = 1,
        partial: bool = False,
    ):
        super().__init__(width, height, egocentric=egocentric, rotate=rotate, partial=partial)
        if n_classes < 3:
            raise ValueError(f"global representation: n_classes must be at least 3, not {n_classes}")
        self.full_actions = bool(full_actions)
        self.n_classes = int(n_classes)
        self.wait_duration = int(wait_duration)
        # (engine action type, produced type name or None) per action-type index
        types: list[tuple[int, str | None]] = [(NONE, None), (MOVE, None), (HARVEST, None), (RETURN, None)]
        if self.full_actions:
            types += [(PRODUCE, name) for name in TYPE_NAMES[1:]]
            types.append((ATTACK, None))
        self.action_types = tuple(types)
        self.action_type_names = tuple(
            ("wait", "move", "harvest", "return")[t] if t <= RETURN else (f"produce_{n}" if t == PRODUCE else "attack")
            for t, n in types
        )
        self._type_index = {k: i for i, k in enumerate(types)}
        self._wait = UnitAction(NONE, self.wait_duration)
        # action-type index of producing each type (full actions only), and of an attack
        self._produce_index = {n: i for i, (t, n) in enumerate(types) if t == PRODUCE}
        self._attack_index = len(types) - 1 if self.full_actions else -1
        self.action_nvec = np.array([self.width, self.height, len(types), 4], dtype=np.int64)
        # five groups of n_classes planes, each value clipped at its group's last plane
        self._set_planes(
            np.arange(N_FEATURES) * self.n_classes, np.full(N_FEATURES, self.n_classes - 1), N_FEATURES * self.n_classes
        )
        # a wait of at most one cycle reserves nothing and is over before the next observation
        self._skip_wait = self.wait_duration <= 1
        self._nbrs_of = neighbour_table(self.width, self.height)
        self._attack_bit = 1 << self._attack_index if self._attack_index >= 0 else 0
        self._type_ones = tuple(_ones(b) for b in range(1 << len(types)))  # action-type sets by their bits

    # ----------------------------------------------------------------- info
    def describe(self) -> dict:
        return {
            "name": self.name,
            "version": self.version,
            "width": self.width,
            "height": self.height,
            "observation_shape": list(self.observation_shape),
            "action_nvec": [int(v) for v in self.action_nvec],
            "action_types": list(self.action_type_names),
            "options": {
                "full_actions": self.full_actions,
                "egocentric": self.egocentric,
                "n_classes": self.n_classes,
                "rotate": self.rotate,
                "wait_duration": self.wait_duration,
                "partial": self.partial,
            },
        }

    # -------------------------------------------------------------- actions
    def _encode_parts(self, gs: GameState, unit, action: UnitAction) -> tuple[int, int] | None:
        """(action-type index, direction) in the board's own orientation, or None."""
        t = action.type
        if t == NONE:
            return 0, 0
        if t in (MOVE, HARVEST, RETURN):
            d = action.parameter
            return (t, d) if isinstance(d, int) and 0 <= d < 4 else None
        if not self.full_actions:
            return None
        if t == PRODUCE:
            i = self._type_index.get((PRODUCE, action.unit_type))
            d = action.parameter
            return (i, d) if i is not None and isinstance(d, int) and 0 <= d < 4 else None
        if t == ATTACK:
            dx, dy = action.x - unit.x, action.y - unit.y
            for d in range(4):
                if DX[d] == dx and DY[d] == dy:
                    return len(self.action_types) - 1, d
        return None

    def encode(self, gs: GameState, player: int, unit_id: int, action: UnitAction) -> np.ndarray | None:
        """The action vector that commands ``unit_id`` to do ``action``, or None if not expressible."""
        u = gs.unit(unit_id)
        if u is None:
            return None
        parts = self._encode_parts(gs, u, action)
        if parts is None:
            return None
        i, d = parts
        x, y = u.x, u.y
        if self._flipped(player):
            x, y, d = self.width - 1 - x, self.height - 1 - y, (d + 2) % 4
        return np.array([x, y, i, d], dtype=np.int64)

    def decode_counted(self, gs: GameState, player: int, action) -> tuple[list[tuple[int, UnitAction]], int]:
        """The command an action vector stands for, and 1 when it names no own idle unit."""
        values = self.read_action(action, None)
        if values is None:
            return [], 1
        return self.decode_values(gs, player, values)

    def decode_values(self, gs: GameState, player: int, values: list) -> tuple[list[tuple[int, UnitAction]], int]:
        """:meth:`decode_counted` of an action already turned into a list (``[x, y, type, direction]``)."""
        try:
            x, y, i, d = values
        except (TypeError, ValueError):
            return [], 1
        if not (type(x) is int and type(y) is int and type(i) is int and type(d) is int):
            try:
                x, y, i, d = (int(v) for v in values)
            except (TypeError, ValueError):
                return [], 1
        if self._flipped(player):
            x, y, d = self.width - 1 - x, self.height - 1 - y, (d + 2) % 4
        u = gs.unit_at(x, y)
        if u is None or u.player != player or u.id in gs.pending:
            return [], 1 if gs.idle_count(player) > 0 else 0
        if not (0 <= i < len(self.action_types)):
            return [], 1
        t, name = self.action_types[i]
        if t == NONE:
            return [(u.id, self._wait)], 0
        if not (0 <= d < 4):
            return [], 1
        if t == PRODUCE:
            return [(u.id, _PRODUCE_ACTIONS[name][d])], 0
        if t == ATTACK:
            return [(u.id, UnitAction(ATTACK, -1, u.x + DX[d], u.y + DY[d]))], 0
        return [(u.id, _DIR_ACTIONS[t][d])], 0

    # ---------------------------------------------------------------- masks
    def mask_indices(self, gs: GameState, player: int, base: int = 0, out: list | None = None) -> list[int]:
        """The set entries of :meth:`flat_mask`, offset by ``base``, appended to ``out``.

        From what the engine's ``options_keys`` says stands around each own
        idle unit (``unit_options`` for a ranged attacker), as its
        ``legal_actions`` lists the commands: wait always; an attack (full
        actions) for each adjacent enemy; a harvest from each adjacent pile
        (carrying nothing) or a return to each adjacent own stockpile
        (carrying); a produce (full actions) of each affordable type and a
        move, into each open neighbouring cell. A ranged unit's attacks beyond
        the adjacent cells have no direction, so they add nothing here.
        """
        if out is None:
            out = []
        w, h = self.width, self.height
        flip = self._flipped(player)
        ot = base + w + h
        od = ot + len(self.action_types)
        units = gs.idle_units(player)
        if not units:  # nothing to command: every component allows only 0
            out += (base, base + w, ot, od)
            return out
        nbrs_of = self._nbrs_of
        terrain = gs.terrain
        money = gs.res[player]
        utt = gs.utt
        attack_bit = self._attack_bit
        produce_index = self._produce_index
        xs, ys = set(), set()
        types = dirs = 0  # sets of action types and directions as bits (bit i: value i)
        for u, key in zip(units, gs.options_keys(units)):
            if flip:
                xs.add(w - 1 - u.x)
                ys.add(h - 1 - u.y)
            else:
                xs.add(u.x)
                ys.add(u.y)
            if key is None:  # a ranged attacker: its options depend on every enemy
                t, d = self._unit_parts(gs, u)
                types |= t
                dirs |= d
                continue
            # the key holds what stands on the unit's neighbouring cells, in neighbour_table order
            ut = u.type
            attacks = attack_bit and ut.can_attack
            harvester = ut.can_harvest
            empty = u.resources == 0
            opened = 0
            for (d, c2), o in zip(nbrs_of[key[0]], key[3]):
                if o is None:
                    if not terrain[c2]:
                        opened |= _BIT[d]
                    continue
                op = o.player
                if attacks and op >= 0 and op != player:
                    types |= attack_bit
                    dirs |= _BIT[d]
                if harvester:
                    if empty:
                        if o.type.is_resource:
                            types |= _HARVEST_BIT
                            dirs |= _BIT[d]
                    elif op == player and o.type.is_stockpile:
                        types |= _RETURN_BIT
                        dirs |= _BIT[d]
            if opened:
                if produce_index and ut.produces:
                    for name in ut.produces:
                        i = produce_index.get(name)
                        if i is not None and money >= utt[name].cost:
                            types |= 1 << i
                            dirs |= opened
                if ut.can_move:
                    types |= _MOVE_BIT
                    dirs |= opened
        for x in xs:
            out.append(base + x)
        for y in ys:
            out.append(base + w + y)
        out += [ot + i for i in self._type_ones[types | 1]]  # wait is always there
        if dirs:
            out += [od + d for d in _ONES[_FLIP_BITS[dirs] if flip else dirs]]
        else:  # no direction to choose: only direction 0
            out.append(od)
        return out

    def _unit_parts(self, gs: GameState, u) -> tuple[int, int]:
        """The action types and directions (board orientation) an own idle unit adds to the masks, as bits.

        From the engine's ``unit_options``: wait; an attack (full actions) per
        adjacent enemy; harvests, returns; a produce (full actions) of each
        affordable type and a move, toward each open neighbouring cell.
        """
        o = gs.unit_options(u)
        types = 1  # wait
        dirs = 0
        if self._attack_index >= 0:
            for dxy in o.attacks:
                d = _ADJACENT.get(dxy)
                if d is not None:
                    types |= 1 << self._attack_index
                    dirs |= 1 << d
        for d in o.harvests:
            types |= 1 << HARVEST
            dirs |= 1 << d
        for d in o.returns:
            types |= 1 << RETURN
            dirs |= 1 << d
        if o.produces and self._produce_index:
            open_bits = 0
            for d in o.open:
                open_bits |= 1 << d
            for pt in o.produces:
                i = self._produce_index.get(pt.name)
                if i is not None:
                    types |= 1 << i
                    dirs |= open_bits
        for d in o.moves:
            types |= 1 << MOVE
            dirs |= 1 << d
        return types, dirs

    # ---------------------------------------------------------- the runners' side
    def write_masks(self, masks: np.ndarray, jobs: list) -> None:
        """The masks of the rows of ``jobs``, every row afresh, in one scatter for all of them."""
        msize = self.mask_size
        rows: list[int] = []
        idx: list[int] = []
        for gs, seats, _table, _idle in jobs:
            for s in seats:
                rows.append(s.row)
                self.mask_indices(gs, s.seat, s.row * msize, idx)
        if len(rows) == masks.shape[0]:
            masks.fill(False)
        else:
            masks[rows] = False
        if idx:
            masks.reshape(-1)[idx] = True

    def read_actions(self, actions: np.ndarray, seats: list) -> list:
        try:
            values = actions.tolist()
        except (TypeError, ValueError):
            return [self.read_action(actions[s.row], s) for s in seats]
        return [values[s.row][:4] for s in seats]

    def read_action(self, action, seat) -> list | None:
        try:
            return np.asarray(action).reshape(-1)[:4].tolist()
        except (TypeError, ValueError):
            return None

    def decode_prepared(self, gs: GameState, player: int, prepared, seat) -> tuple[list[tuple[int, UnitAction]], int]:
        """:meth:`decode_values`; a wait of one cycle is left out (it changes nothing), counted the same."""
        if prepared is None:
            return [], 1
        cmds, bad = self.decode_values(gs, player, prepared)
        if cmds and self._skip_wait and cmds[0][1] is self._wait:
            return [], bad
        return cmds, bad
