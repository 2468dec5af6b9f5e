"""gym-microrts 0.6.0's GridNet layouts: 27 observation planes, a 7-part action and a 78-entry mask per cell.

A model trained on gym-microrts's ``MicroRTSGridModeVecEnv`` reads these
observations and masks unchanged, and its actions mean the same here.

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
"""

from __future__ import annotations

import numpy as np

from beclone.engine.actions import ATTACK, DX, DY, HARVEST, MOVE, NONE, PRODUCE, RETURN, UnitAction
from beclone.engine.game import GameState
from beclone.engine.units import TYPE_NAMES
from beclone.env.features import empty_template, write_observation

CELL_NVEC = (6, 4, 4, 4, 4, 7, 49)
CELL_MASK = sum(CELL_NVEC)  # 78
N_PLANES = 27
ATTACK_WINDOW = 7
_CENTER = ATTACK_WINDOW // 2
# offsets of the components inside a cell's 78 mask entries
_M_TYPE, _M_MOVE, _M_HARVEST, _M_RETURN, _M_PRODUCE, _M_PTYPE, _M_ATTACK = (0, 6, 10, 14, 18, 22, 29)
_DIR_OFFSET = {MOVE: _M_MOVE, HARVEST: _M_HARVEST, RETURN: _M_RETURN, PRODUCE: _M_PRODUCE}
_PLANE_OFFSETS = np.array([0, 5, 10, 13, 21], dtype=np.int64)
_PLANE_TOPS = np.array([4, 4, 2, 7, 5], dtype=np.int64)


class GridnetRepresentation:
    """gym-microrts's GridNet observation, action and mask (see the module docstring)."""

    name = "gridnet"
    version = 1

    def __init__(
        self,
        width: int,
        height: int,
        *,
        egocentric: bool = True,
        rotate: bool = False,
        noop_duration: int = 1,
        partial: bool = False,
    ):
        if width < 1 or height < 1:
            raise ValueError(f"gridnet representation: width and height must be positive, not {width}x{height}")
        self.width, self.height = int(width), int(height)
        self.egocentric = bool(egocentric)
        self.rotate = bool(rotate)
        self.noop_duration = int(noop_duration)
        self.partial = bool(partial)
        hw = self.width * self.height
        self.n_cells = hw
        self.observation_shape = (self.height, self.width, N_PLANES)
        self.action_nvec = np.tile(np.array(CELL_NVEC, dtype=np.int64), hw)
        self.mask_size = hw * CELL_MASK
        self._splits = np.cumsum(self.action_nvec)[:-1]
        self._noop = UnitAction(NONE, self.noop_duration)
        self._offsets = _PLANE_OFFSETS
        self._tops = _PLANE_TOPS
        self._template = empty_template(hw, N_PLANES, _PLANE_OFFSETS)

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
            },
        }

    def _flipped(self, player: int) -> bool:
        return self.rotate and player == 1

    # ---------------------------------------------------------- observation
    def observe(self, gs: GameState, player: int, out: np.ndarray | None = None) -> np.ndarray:
        """The ``(h, w, 27)`` observation of ``player`` (written into ``out``, C-contiguous, when given)."""
        return write_observation(self, gs, player, out)

    # ---------------------------------------------------------------- masks
    def flat_mask(self, gs: GameState, player: int, out: np.ndarray | None = None) -> np.ndarray:
        """``(h*w*78,)`` bool: gym-microrts's mask, cell by cell."""
        if out is None:
            out = np.zeros(self.mask_size, dtype=bool)
        else:
            out.fill(0)
        idx = self.mask_indices(gs, player)
        if idx:
            out[idx] = True
        return out

    def mask_indices(self, gs: GameState, player: int, base: int = 0, out: list | None = None) -> list[int]:
        """The set entries of :meth:`flat_mask`, offset by ``base``, appended to ``out``."""
        w, hw = self.width, self.n_cells
        flip = self._flipped(player)
        pending = gs.pending
        idx: list[int] = [] if out is None else out
        add = idx.append
        for u in gs.units:
            if u._player != player or u._id in pending:
                continue
            ux, uy = u._x, u._y
            c = ux + uy * w
            cb = base + (hw - 1 - c if flip else c) * CELL_MASK
            for a in gs.legal_actions(u, self.noop_duration):
                t = a.type
                add(cb + t)
                if t == NONE:
                    continue
                if t == ATTACK:
                    dx, dy = a.x - ux, a.y - uy
                    if flip:
                        dx, dy = -dx, -dy
                    add(cb + _M_ATTACK + (_CENTER + dy) * ATTACK_WINDOW + _CENTER + dx)
                    continue
                d = a.parameter
                add(cb + _DIR_OFFSET[t] + ((d + 2) & 3 if flip else d))
                if t == PRODUCE:
                    add(cb + _M_PTYPE + gs.utt[a.unit_type].id)
        return idx

    def masks(self, gs: GameState, player: int) -> tuple[np.ndarray, ...]:
        """One int8 array per action component (``h*w*7`` of them, cell by cell)."""
        return tuple(np.split(self.flat_mask(gs, player).astype(np.int8), self._splits))

    # -------------------------------------------------------------- actions
    def _cell_action(self, u, a: list[int], flip: bool) -> UnitAction | None:
        t = int(a[0])
        if t == NONE:
            return UnitAction(NONE, self.noop_duration)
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
                return UnitAction(PRODUCE, d, -1, -1, TYPE_NAMES[k])
            return UnitAction(t, d)
        if t == ATTACK:
            k = int(a[6])
            if not 0 <= k < ATTACK_WINDOW * ATTACK_WINDOW:
                return None
            dx, dy = k % ATTACK_WINDOW - _CENTER, k // ATTACK_WINDOW - _CENTER
            if flip:
                dx, dy = -dx, -dy
            return UnitAction(ATTACK, -1, u._x + dx, u._y + dy)
        return None

    def decode_counted(self, gs: GameState, player: int, action) -> tuple[list[tuple[int, UnitAction]], int]:
        """The commands of all cells (gym-microrts's ``fromVectorAction``) and how many were dropped."""
        try:
            acts = np.asarray(action, dtype=np.int64).reshape(self.n_cells, 7)
        except (TypeError, ValueError):
            return [], 1
        w, hw = self.width, self.n_cells
        flip = self._flipped(player)
        pending = gs.pending
        own = [u for u in gs.units if u._player == player and u._id not in pending]
        if not own:
            return [], 0
        utt = gs.utt
        used_cells = set(gs.reserved_cells())
        used_money = [gs.reserved_money(p) for p in range(len(gs.res))]
        money = gs.res
        out: list[tuple[int, UnitAction]] = []
        dropped = 0
        if flip:
            own.sort(key=lambda u: -(u._x + u._y * w))
        else:
            own.sort(key=lambda u: u._x + u._y * w)
        own_cells = [u._x + u._y * w for u in own]
        rows = acts[[hw - 1 - c for c in own_cells] if flip else own_cells].tolist()
        noop = self._noop
        money_on = any(used_money)
        for u, a in zip(own, rows):
            cell, cost, p = None, 0, u._player
            if a[0] == NONE:
                ua = noop
            else:
                ua = self._cell_action(u, a, flip)
                if ua is None:
                    dropped += 1
                    continue
                t = ua.type
                if t == MOVE or t == PRODUCE:
                    d = ua.parameter
                    cell = u._x + DX[d] + (u._y + DY[d]) * w
                    if cell in used_cells:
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
                used_cells.add(cell)
            if cost:
                used_money[p] += cost
                money_on = True
            out.append((u._id, ua))
        return out, dropped

    def decode(self, gs: GameState, player: int, action) -> list[tuple[int, UnitAction]]:
        """``(unit_id, UnitAction)`` for every cell holding an own idle unit whose command survives."""
        return self.decode_counted(gs, player, action)[0]

    def encode(self, gs: GameState, player: int, unit_id: int, action: UnitAction) -> np.ndarray | None:
        """A full action vector commanding ``unit_id`` (every other cell: none), or None if not expressible."""
        u = gs.unit(unit_id)
        if u is None:
            return None
        flip = self._flipped(player)
        c = u._x + u._y * self.width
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
            dx, dy = action.x - u._x, action.y - u._y
            if flip:
                dx, dy = -dx, -dy
            if max(abs(dx), abs(dy)) > _CENTER:
                return None
            cell[6] = (_CENTER + dy) * ATTACK_WINDOW + _CENTER + dx
            return vec
        return None
