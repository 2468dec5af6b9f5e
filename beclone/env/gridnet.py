"""gym-microrts 0.6.0's GridNet layouts: 27 observation planes, a 7-part action and a 78-entry mask per cell.

A model trained on gym-microrts's ``MicroRTSGridModeVecEnv`` reads these
observations and masks unchanged, and its actions mean the same here.
``tests/env/test_gridnet_java.py`` checks observations, masks and the
idle-unit channel element for element against values computed by the Java side
of gym-microrts. One difference is deliberate: in the engine gym-microrts 0.6.0
pins, player 1's observation marks resource piles as owned by "self" (player
0's reads "none"); gym-microrts 0.6.1 fixed this (microRTS pull request 103)
and we follow the fix, so piles read "none" from both seats; ``v060_piles=True``
reproduces 0.6.0's encoding for models trained with it.

Observation, ``(height, width, 27)`` float32, one-hot per group (a value is
clipped to the group's last plane; an empty cell sets plane 0 of every group):

========  =======  ===========================================================
 planes    group    values
========  =======  ===========================================================
 0-4       hp       0, 1, 2, 3, >=4
 5-9       res      resources carried, or a pile's amount: 0, 1, 2, 3, >=4
 10-12     owner    none, self, enemy (seen from the observer; ``egocentric=False``
                    gives none, player 0, player 1)
 13-20     type     none, Resource, Base, Barracks, Worker, Light, Heavy, Ranged
 21-26     action   pending action type: none (or wait), move, harvest, return,
                    produce, attack
========  =======  ===========================================================

Action, ``MultiDiscrete`` of ``height * width * 7`` entries, cell after cell in
row-major order (cell ``x + y * width``), 7 entries per cell:

===  =============  ====  ====================================================
 k    component      n     meaning
===  =============  ====  ====================================================
 0    type           6     none, move, harvest, return, produce, attack
 1    move dir       4     up, right, down, left
 2    harvest dir    4
 3    return dir     4
 4    produce dir    4
 5    produce type   7     unit-type id: Resource 0, Base 1, Barracks 2, Worker 3,
                           Light 4, Heavy 5, Ranged 6
 6    attack         49    target in the 7x7 window centred on the unit:
                           ``(dy + 3) * 7 + (dx + 3)``
===  =============  ====  ====================================================

Mask, ``(height * width * 78,)`` (reshape to gym-microrts's ``(h*w, 78)``):
per cell the seven component masks joined (6 + 4 + 4 + 4 + 4 + 7 + 49) from
the engine's legal actions of an own idle unit there, all zero elsewhere (the
source-unit channel of the Java side is dropped, as gym-microrts does).

Applying an action, as gym-microrts does: only cells holding an own idle unit
count; type "none" becomes a wait of ``noop_duration`` cycles (the unit is
idle again next cycle); a produce of a type the unit cannot produce, or any
other illegal command, is turned into a wait by the engine and counted. In
cell order, a command whose reserved cell (the target of a move or produce)
or cost clashes with the pending actions of both players or with a command
accepted before it is dropped, as ``PlayerAction.fromVectorAction`` does
(the money check, as there, applies once some money is reserved). The
surviving commands then go through the engine's ``issue``.

With ``partial=True`` the non-own units a player cannot see are left out
(their cells read as empty); gym-microrts's ``partial_obs`` instead adds two
visibility planes (29 in all), which this layout does not have.

With ``rotate=True`` player 1 sees the board turned 180 degrees: cell ``c``
shows at ``h*w - 1 - c``, directions up/down and left/right swap, the attack
window is mirrored; its actions are mapped back.

With ``money=True`` (not in gym-microrts) 12 planes follow the 27, the same in
every cell: the observer's money as a thermometer, plane ``27 + k`` set when
the player holds at least ``MONEY_STEPS[k]`` (1, 2, ... 8, 10, 12, 15, 20).
The 27 planes say nothing of money, yet a player's choices (a barracks now, or
a worker and a barracks later) turn on it; the masks show only what it can
afford this cycle.

With ``seat=True`` (not in gym-microrts) one plane follows (after the money
planes when both are on), the same in every cell: set when the observer is
player 1. With ``rotate=True`` the two seats of a map that is the same turned
180 degrees see the same planes at the start, yet a bot may play them
differently (its search tries the directions in a fixed order of the board,
not of its own view); this plane tells a network which seat it plays.
"""

from __future__ import annotations

import numpy as np

from beclone.engine.actions import ATTACK, DX, DY, HARVEST, MOVE, NONE, PRODUCE, RETURN, UnitAction
from beclone.engine.game import GameState
from beclone.engine.units import TYPE_NAMES
from beclone.env.features import _VIEW_FROM, byte_view
from beclone.env.representations import BaseRepresentation

CELL_NVEC = (6, 4, 4, 4, 4, 7, 49)
#: the names of a cell's action types (component 0)
CELL_TYPE_NAMES = ("none", "move", "harvest", "return", "produce", "attack")
CELL_MASK = sum(CELL_NVEC)  # 78
N_PLANES = 27
#: the money each plane of the ``money`` option stands for (plane ``N_PLANES + k``: at least ``MONEY_STEPS[k]``)
MONEY_STEPS = (1, 2, 3, 4, 5, 6, 7, 8, 10, 12, 15, 20)
ATTACK_WINDOW = 7
_CENTER = ATTACK_WINDOW // 2
# offsets of the components inside a cell's 78 mask entries
_M_TYPE, _M_MOVE, _M_HARVEST, _M_RETURN, _M_PRODUCE, _M_PTYPE, _M_ATTACK = (0, 6, 10, 14, 18, 22, 29)
_SAME_DIR = (0, 1, 2, 3)
_FLIP_DIR = (2, 3, 0, 1)
# the commands a cell can stand for, built once (direction already in the board's orientation)
_DIR_ACTIONS = {t: tuple(UnitAction(t, d) for d in range(4)) for t in (MOVE, HARVEST, RETURN)}
_PRODUCE_ACTIONS = tuple(tuple(UnitAction(PRODUCE, d, -1, -1, name) for name in TYPE_NAMES) for d in range(4))
_PLANE_OFFSETS = np.array([0, 5, 10, 13, 21], dtype=np.int64)
_PLANE_TOPS = np.array([4, 4, 2, 7, 5], dtype=np.int64)
#: up to this many cells, writing them one by one beats one fancy index (numpy's fixed cost per call)
_FEW = 16
_NO_ENTRIES = bytes(CELL_MASK)  # a cell's mask without any entry set
_BOOL = np.dtype(bool)
#: situations a seat's mask cache remembers before it starts afresh
_MAX_CACHED = 1 << 14
_NO_MARK = object()


def _entries_of(o, flip: bool) -> list[int]:
    """The set entries (0..77) of a cell whose unit has the engine's options ``o`` (``unit_options``)."""
    dirs = _FLIP_DIR if flip else _SAME_DIR
    out = [NONE]
    add = out.append
    for dx, dy in o.attacks:
        if flip:
            dx, dy = -dx, -dy
        add(ATTACK)
        add(_M_ATTACK + (_CENTER + dy) * ATTACK_WINDOW + _CENTER + dx)
    for d in o.harvests:
        add(HARVEST)
        add(_M_HARVEST + dirs[d])
    for d in o.returns:
        add(RETURN)
        add(_M_RETURN + dirs[d])
    if o.produces:
        open_dirs = [_M_PRODUCE + dirs[d] for d in o.open]
        for pt in o.produces:
            add(PRODUCE)
            add(_M_PTYPE + pt.id)
            out += open_dirs
    if o.moves:
        add(MOVE)
        out += [_M_MOVE + dirs[d] for d in o.moves]
    return out


class GridnetRepresentation(BaseRepresentation):
    """gym-microrts's GridNet observation, action and mask (see the module docstring)."""

    name = "gridnet"
    version = 1
    per_cell = True
    action_type_names = CELL_TYPE_NAMES
    wants_idle_units = True

    def __init__(
        self,
        width: int,
        height: int,
        *,
        egocentric: bool = True,
        rotate: bool = False,
        noop_duration: int = 1,
        partial: bool = False,
        v060_piles: bool = False,
        money: bool = False,
        seat: bool = False,
    ):
        super().__init__(width, height, egocentric=egocentric, rotate=rotate, partial=partial)
        self.noop_duration = int(noop_duration)
        self.money = bool(money)
        self.seat = bool(seat)
        self.v060_piles = bool(v060_piles)
        # the seat whose egocentric view shows resource piles as "self" (gym-microrts 0.6.0), or -1
        self.pile_self_seat = 1 if self.v060_piles and self.egocentric else -1
        hw = self.n_cells
        self.action_nvec = np.tile(np.array(CELL_NVEC, dtype=np.int64), hw)
        # the planes after the 27 (the same in every cell), by player and money (clipped at the last step):
        # the money option's thermometer, then the seat option's plane
        parts = []
        if self.money:
            thermometer = np.arange(MONEY_STEPS[-1] + 1)[:, None] >= np.array(MONEY_STEPS)[None, :]
            parts.append(np.broadcast_to(thermometer, (2, *thermometer.shape)))
        if self.seat:
            parts.append(np.broadcast_to(np.arange(2)[:, None, None], (2, MONEY_STEPS[-1] + 1, 1)))
        self._extra_rows = np.concatenate(parts, axis=2).astype(np.float32) if parts else None
        self._set_planes(
            _PLANE_OFFSETS, _PLANE_TOPS, N_PLANES + (0 if self._extra_rows is None else self._extra_rows.shape[2])
        )
        self._noop = UnitAction(NONE, self.noop_duration)
        # A wait of at most one cycle reserves nothing, never conflicts, earns no reward and is over before
        # anything is observed: issuing it or not leaves the same game, so the runners do not issue it.
        self._skip_waits = self.noop_duration <= 1
        self._pattern_ids: dict[tuple[int, ...], int] = {}
        self._pattern_of_options: dict[tuple, int] = {}  # (flip, the unit's options) -> its pattern
        self._patterns = np.zeros((64, CELL_MASK), dtype=bool)
        self._pattern_rows: list[np.ndarray] = []  # row i of the table, as a view (writing a view is cheaper)
        self._pattern_bytes: list[bytes] = []  # row i of the table, its bytes (written into a byte view)
        self._no_entries = np.zeros(CELL_MASK, dtype=bool)
        self._generation = 0  # bumped whenever the pattern table starts afresh (seat caches then empty)

    def describe(self) -> dict:
        return {
            "name": self.name,
            "version": self.version,
            "width": self.width,
            "height": self.height,
            "observation_shape": list(self.observation_shape),
            "cell_nvec": list(CELL_NVEC),
            "n_cells": self.n_cells,
            "mask_size": self.mask_size,
            "options": {
                "egocentric": self.egocentric,
                "rotate": self.rotate,
                "noop_duration": self.noop_duration,
                "partial": self.partial,
                "v060_piles": self.v060_piles,
                **({"money": True} if self.money else {}),
                **({"seat": True} if self.seat else {}),
            },
        }

    # ---------------------------------------------------------- observations
    def _extra_planes(self, gs: GameState, player: int) -> np.ndarray:
        """The planes after the 27 of one cell (the same in every cell): the ``money`` option's
        thermometer of ``player``'s money, then the ``seat`` option's plane."""
        return self._extra_rows[player, min(max(int(gs.res[player]), 0), MONEY_STEPS[-1])]

    def observe(self, gs: GameState, player: int, out: np.ndarray | None = None) -> np.ndarray:
        out = super().observe(gs, player, out)
        if self._extra_rows is not None:
            out[:, :, N_PLANES:] = self._extra_planes(gs, player)
        return out

    def write_observations(self, obs: np.ndarray, jobs: list) -> None:
        super().write_observations(obs, jobs)
        if self._extra_rows is not None:
            # the unit planes are written cell by cell (a cell rewritten clears the planes after them): all anew
            for gs, seats, _table, _idle in jobs:
                for s in seats:
                    obs[s.row, :, :, N_PLANES:] = self._extra_planes(gs, s.seat)

    # ---------------------------------------------------------------- masks
    def idle_units(self, gs: GameState, player: int) -> list:
        """The player's idle units, ordered by the cell their actions are read from (the observer's cell order)."""
        pending = gs.pending
        return self.order_idle(gs, player, [u for u in gs.units if u.player == player and u.id not in pending])

    def order_idle(self, gs: GameState, player: int, units: list) -> list:
        """``units`` (the player's idle units in unit-list order) sorted in place as :meth:`idle_units` orders them."""
        w = gs.width
        if self._flipped(player):
            last = self.n_cells - 1
            units.sort(key=lambda u: last - (u.x + u.y * w))
        else:
            units.sort(key=lambda u: u.x + u.y * w)
        return units

    def unit_cells(self, gs: GameState, player: int, units: list) -> list[int]:
        """The cells (in the observer's cell order) the actions of ``units`` are read from."""
        w = gs.width
        if self._flipped(player):
            last = self.n_cells - 1
            return [last - (u.x + u.y * w) for u in units]
        return [u.x + u.y * w for u in units]

    def _unit_entries(self, gs: GameState, u, player: int, flip: bool) -> list[int]:
        """The set entries (0..77) of an own idle unit's cell: the engine's ``unit_options`` of the unit.

        They are what the engine's ``legal_actions`` lists: attacks on
        adjacent enemies (on every enemy within range for a ranged unit),
        harvests from adjacent piles (carrying nothing), returns to adjacent
        own stockpiles (carrying), the productions the player can afford and
        the moves into open neighbouring cells, and the wait that is always
        there.
        """
        return _entries_of(gs.unit_options(u), flip)

    def mask_indices(
        self, gs: GameState, player: int, base: int = 0, out: list | None = None, units: list | None = None
    ) -> list[int]:
        """The set entries of :meth:`flat_mask`, offset by ``base``, appended to ``out``.

        ``units``: the player's idle units when already known (:meth:`idle_units`).
        """
        w, hw = self.width, self.n_cells
        flip = self._flipped(player)
        idx: list[int] = [] if out is None else out
        if units is None:
            units = self.idle_units(gs, player)
        for u in units:
            c = u.x + u.y * w
            cb = base + (hw - 1 - c if flip else c) * CELL_MASK
            idx += [cb + e for e in self._unit_entries(gs, u, player, flip)]
        return idx

    def mask_patterns(self, gs: GameState, player: int, units: list, cache: dict | None = None) -> list[int]:
        """Per idle unit, the row of :attr:`mask_pattern_table` that is its cell's 78 mask entries.

        ``cache`` (one dict per game and player, emptied with the game and
        whenever :meth:`forget_mask_patterns` forgets) remembers the pattern
        of every situation met: a unit type with the engine's options key (the
        unit's cell and carried resources, the objects on its neighbouring
        cells, whose owner and type never change, and, for a producer, the
        player's money), which decides the options of any of the player's units
        of that type (the key holds the neighbours, so none is mistaken for a
        later object). A ranged attacker's entries depend on every enemy, so it
        is always read afresh.
        """
        flip = self._flipped(player)
        ids = self._pattern_ids
        by_options = self._pattern_of_options
        got = []
        add = got.append
        if cache is None:
            keys = [None] * len(units)
            get = None
        else:
            keys = gs.options_keys(units)
            get = cache.get
        for u, key in zip(units, keys):
            if key is not None:
                key = (u.type.id, key)  # the player's units of one type, in one situation, have the same options
                i = get(key)
                if i is not None:
                    add(i)
                    continue
            o = gs.unit_options(u)
            # equal options give equal entries: the options (produced types by id) name the pattern
            okey = (flip, *o[:3], tuple([pt.id for pt in o.produces]) if o.produces else (), o.moves, o.open)
            i = by_options.get(okey)
            if i is None:
                entries = tuple(_entries_of(o, flip))
                i = ids.get(entries)
                if i is None:
                    i = ids[entries] = len(ids)
                    if i >= len(self._patterns):
                        grown = np.zeros((2 * len(self._patterns), CELL_MASK), dtype=bool)
                        grown[:i] = self._patterns[:i]
                        self._patterns = grown
                        self._pattern_rows = list(grown[:i])
                    self._patterns[i, list(entries)] = True
                    self._pattern_rows.append(self._patterns[i])
                    self._pattern_bytes.append(self._patterns[i].tobytes())
                by_options[okey] = i
            if key is not None:
                if len(cache) > _MAX_CACHED:  # (a long game: start afresh, keeping the generation's mark)
                    mark = cache.get(None, _NO_MARK)
                    cache.clear()
                    if mark is not _NO_MARK:
                        cache[None] = mark
                cache[key] = i
            add(i)
        return got

    def forget_mask_patterns(self, limit: int = 1 << 16) -> bool:
        """Start :meth:`mask_patterns` afresh once more than ``limit`` patterns were met (bounds the table).

        Returns whether it did (every cache given to :meth:`mask_patterns` must then be emptied).
        """
        if len(self._pattern_ids) <= limit and len(self._pattern_of_options) <= 4 * limit:
            return False
        self._pattern_ids = {}
        self._pattern_of_options = {}
        self._patterns = np.zeros((64, CELL_MASK), dtype=bool)
        self._pattern_rows = []
        self._pattern_bytes = []
        return True

    @property
    def mask_pattern_table(self) -> np.ndarray:
        """``(n, 78)`` bool: the cell masks met so far, indexed by :meth:`mask_patterns` (grows; re-read it)."""
        return self._patterns

    # -------------------------------------------------------------- actions
    def _cell_action(self, u, a: list[int], flip: bool) -> UnitAction | None:
        t = int(a[0])
        if t == NONE:
            return self._noop
        if MOVE <= t <= PRODUCE:
            d = int(a[t])
            if not 0 <= d < 4:
                return None
            if flip:
                d = (d + 2) & 3
            if t == PRODUCE:
                k = int(a[5])
                if not 0 <= k < len(TYPE_NAMES):
                    return None
                return _PRODUCE_ACTIONS[d][k]
            return _DIR_ACTIONS[t][d]
        if t == ATTACK:
            k = int(a[6])
            if not 0 <= k < ATTACK_WINDOW * ATTACK_WINDOW:
                return None
            dx, dy = k % ATTACK_WINDOW - _CENTER, k // ATTACK_WINDOW - _CENTER
            if flip:
                dx, dy = -dx, -dy
            return UnitAction(ATTACK, -1, u.x + dx, u.y + dy)
        return None

    def decode_counted(self, gs: GameState, player: int, action) -> tuple[list[tuple[int, UnitAction]], int]:
        """The commands of all cells (gym-microrts's ``fromVectorAction``) and how many were dropped."""
        try:
            acts = np.asarray(action, dtype=np.int64).reshape(self.n_cells, 7)
        except (TypeError, ValueError):
            return [], 1
        own = self.idle_units(gs, player)
        if not own:
            return [], 0
        return self.decode_units(gs, player, own, acts[self.unit_cells(gs, player, own)].tolist())

    def decode_units(
        self, gs: GameState, player: int, own: list, rows: list[list[int]], skip_waits: bool = False
    ) -> tuple[list[tuple[int, UnitAction]], int]:
        """:meth:`decode_counted` given the idle units (:meth:`idle_units`, not empty) and their cells' 7 entries.

        ``skip_waits``: leave out the "none" commands (still counted as :meth:`decode_counted` counts them).
        A wait of at most one cycle reserves nothing and ends in the cycle it was issued for, so with
        ``noop_duration <= 1`` a runner that only reads the state after the cycle may skip issuing it.
        """
        if skip_waits:
            for a in rows:
                if a[0] != NONE:
                    break
            else:  # waits only: no cell, no cost; each is dropped alone if some player's reserved money is short
                used = gs.reserved_money_by_player()
                if any(used):
                    money = gs.res
                    for i, m in enumerate(used):
                        if m > 0 and m > money[i]:
                            return [], len(rows)
                return [], 0
        w = gs.width
        flip = self._flipped(player)
        utt = gs.utt
        reserved = gs.reserved_cells()  # nothing changes the game while decoding
        taken: set[int] = set()
        used_money = gs.reserved_money_by_player()
        money = gs.res
        out: list[tuple[int, UnitAction]] = []
        dropped = 0
        noop = self._noop
        money_on = any(used_money)
        cell_action = self._cell_action
        for u, a in zip(own, rows):
            cell, cost, p = None, 0, u.player
            t = a[0]
            if t == NONE:
                ua = noop
            else:
                ua = cell_action(u, a, flip)
                if ua is None:
                    dropped += 1
                    continue
                t = ua.type
                if t == MOVE or t == PRODUCE:
                    d = ua.parameter
                    cell = u.x + DX[d] + (u.y + DY[d]) * w
                    if cell in reserved or cell in taken:
                        dropped += 1
                        continue
                    if t == PRODUCE:
                        cost = utt[ua.unit_type].cost
            if money_on:
                clash = False
                for i, m in enumerate(used_money):
                    if m:
                        total = m + (cost if i == p else 0)
                        if total > 0 and total > money[i]:
                            clash = True
                            break
                if clash:
                    dropped += 1
                    continue
            if cell is not None:  # off-board targets too, as the reference's position set
                taken.add(cell)
            if cost:
                used_money[p] += cost
                money_on = True
            if ua is noop and skip_waits:
                continue
            out.append((u.id, ua))
        return out, dropped

    # ---------------------------------------------------------- the runners' side
    def write_masks(self, masks: np.ndarray, jobs: list) -> None:
        """The masks of the rows of ``jobs``: only the cells of idle units hold entries (see :mod:`beclone.env.rows`).

        Each seat row keeps the cells it set with their patterns
        (``mask_at``: ``(generation, {cell: pattern})``; a cell whose pattern
        is unchanged is not written again, a cell no longer set is cleared)
        and its idle units with the cells their actions are read from
        (``idle``, counted over all rows: ``row * n_cells + cell``), which
        stay exact as long as the game does not change.
        """
        hw = self.n_cells
        if self.forget_mask_patterns():
            self._generation += 1
        gen = self._generation
        sets: list[tuple[int, int]] = []  # (cell over all rows, pattern)
        whole: list[int] = []
        clear: list[int] = []
        flipped = self._flipped
        for gs, seats, _table, idle in jobs:
            for s in seats:
                seat = s.seat
                rb = s.row * hw
                if idle is None:
                    units = self.idle_units(gs, seat)
                    at = [rb + c for c in self.unit_cells(gs, seat, units)]
                else:  # (cell, unit) pairs: sorted by the observer's cell order, as idle_units does
                    pairs = idle[seat]
                    if not pairs:
                        units = at = None
                    elif flipped(seat):
                        pairs.sort(reverse=True)
                        top = rb + hw - 1
                        at = [top - c for c, _ in pairs]
                        units = [u for _, u in pairs]
                    else:
                        pairs.sort()
                        at = [rb + c for c, _ in pairs]
                        units = [u for _, u in pairs]
                shown = s.mask_at
                if shown is None:
                    whole.append(s.row)
                    old = same = {}
                else:
                    old = shown[1]
                    same = old if shown[0] == gen else {}  # pattern ids of another generation mean nothing now
                cache = s.cache
                if cache.get(None) != gen:
                    cache.clear()
                    cache[None] = gen
                if units:
                    s.idle = (units, at)
                    new = dict(zip(at, self.mask_patterns(gs, seat, units, cache)))
                    s.mask_at = (gen, new)
                    if old:
                        clear += [c for c in old if c not in new]
                    get = same.get
                    sets += [cp for cp in new.items() if get(cp[0]) != cp[1]]
                else:
                    s.idle = None
                    s.mask_at = (gen, {})
                    clear += old
        cells2d = masks.reshape(-1, CELL_MASK)
        if whole:
            masks[whole] = False
        n_clear, n_sets = len(clear), len(sets)
        mv = None
        if _VIEW_FROM <= n_clear + n_sets and n_clear <= _FEW and n_sets <= _FEW and masks.dtype is _BOOL:
            mv = byte_view(masks)
        if mv is not None:  # cell by cell through the bytes: cheaper than numpy's row writes
            nothing = _NO_ENTRIES
            for c in clear:
                b = c * CELL_MASK
                mv[b : b + CELL_MASK] = nothing
            pattern_bytes = self._pattern_bytes
            for c, i in sets:
                b = c * CELL_MASK
                mv[b : b + CELL_MASK] = pattern_bytes[i]
            return
        if clear:
            if n_clear <= _FEW:
                nothing = self._no_entries
                for c in clear:
                    cells2d[c] = nothing
            else:
                cells2d[clear] = False
        if sets:
            table = self._patterns  # (read after mask_patterns, which may grow it)
            if n_sets <= _FEW:
                pattern_rows = self._pattern_rows
                for c, i in sets:
                    cells2d[c] = pattern_rows[i]
            else:
                cells2d[[c for c, _ in sets]] = table[[i for _, i in sets]]

    def read_actions(self, actions: np.ndarray, seats: list) -> list:
        """Per seat row, the 7 entries of each idle unit's cell, in one fancy index over all rows."""
        if actions.dtype != np.int64:
            try:
                actions = actions.astype(np.int64)
            except (TypeError, ValueError):
                return [self.read_action(actions[s.row], s) for s in seats]
        ci: list[int] = []
        spans = []
        for s in seats:
            idle = s.idle
            if idle is None:
                spans.append(None)
            else:
                spans.append((len(ci), len(ci) + len(idle[1])))
                ci += idle[1]
        if not ci:
            return [[] for _ in seats]
        flat = actions.reshape(-1, 7).take(ci, axis=0).tolist()
        return [[] if sp is None else flat[sp[0] : sp[1]] for sp in spans]

    def read_action(self, action, seat) -> list | None:
        """The 7 entries of each idle unit's cell of one agent's action vector (None: not an action vector)."""
        try:
            acts = np.asarray(action, dtype=np.int64).reshape(self.n_cells, 7)
        except (TypeError, ValueError):
            return None
        if seat is None or seat.idle is None:
            return []
        rb = seat.row * self.n_cells
        cells = seat.idle[1]
        if len(cells) <= 3:  # row by row: cheaper than one take for a few cells
            return [acts[c - rb].tolist() for c in cells]
        return acts.take([c - rb for c in cells], axis=0).tolist()

    def decode_prepared(self, gs: GameState, player: int, prepared, seat) -> tuple[list[tuple[int, UnitAction]], int]:
        """:meth:`decode_units` of the seat row's idle units; one-cycle waits are left out (counted the same)."""
        if prepared is None:
            return [], 1
        if seat.idle is None:
            return [], 0
        return self.decode_units(gs, player, seat.idle[0], prepared, skip_waits=self._skip_waits)

    def encode(self, gs: GameState, player: int, unit_id: int, action: UnitAction) -> np.ndarray | None:
        """A full action vector commanding ``unit_id`` (every other cell: none), or None if not expressible."""
        u = gs.unit(unit_id)
        if u is None:
            return None
        flip = self._flipped(player)
        c = u.x + u.y * self.width
        vec = np.zeros(self.n_cells * 7, dtype=np.int64)
        cell = vec[(self.n_cells - 1 - c if flip else c) * 7 :][:7]
        t = action.type
        cell[0] = t
        if t == NONE:
            return vec
        if MOVE <= t <= PRODUCE:
            d = action.parameter
            if not (isinstance(d, int) and 0 <= d < 4):
                return None
            cell[t] = (d + 2) & 3 if flip else d
            if t == PRODUCE:
                if action.unit_type not in TYPE_NAMES:
                    return None
                cell[5] = TYPE_NAMES.index(action.unit_type)
            return vec
        if t == ATTACK:
            dx, dy = action.x - u.x, action.y - u.y
            if flip:
                dx, dy = -dx, -dy
            if max(abs(dx), abs(dy)) > _CENTER:
                return None
            cell[6] = (_CENTER + dy) * ATTACK_WINDOW + _CENTER + dx
            return vec
        return None
