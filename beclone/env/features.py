"""Observation writing shared by the representations: unit tables in, one-hot planes out, in batch.

Both representations one-hot encode the same five per-cell features, only
with different group offsets and clipping:

=====  ==========  ==============================================  ============
 g      feature     code                                            clipped at
=====  ==========  ==============================================  ============
 0      hp          hit points (0 for an empty cell)                the group's
 1      res         resources carried, or a pile's amount           last plane
 2      owner       0 none; egocentric 1 observer, 2 opponent;
                    absolute 1 player 0, 2 player 1
 3      type        0 empty, unit-type id + 1
 4      action      type of the pending action, 0 when idle
=====  ==========  ==============================================  ============

:func:`unit_table` reads a game's units once (one Python pass, shared by both
seats); :func:`write_observations` turns the tables of any number of rows into
planes with a handful of numpy operations over flat buffers: copy the empty
board (value 0 of every group in every cell), clear the cells that hold a
unit, set one plane per group there.
"""

from __future__ import annotations

import numpy as np

from beclone.engine.game import GameState
from beclone.engine.view import View


def unit_table(gs: GameState, player: int = 0, partial: bool = False) -> list[tuple[int, int, int, int, int, int]]:
    """``(cell, hp, res, owner, type id, action type)`` per unit the player's observation shows."""
    units = View(gs, player, partial=True).units if partial else gs.units
    w = gs.width
    get = gs.pending.get
    return [
        (u._x + u._y * w, u._hp, u._res, u._player, u._type.id, a.action.type if (a := get(u._id)) is not None else 0)
        for u in units
    ]


def empty_template(n_cells: int, n_planes: int, zero_planes) -> np.ndarray:
    """The flat float32 observation of an empty board: ``zero_planes`` set in every cell."""
    t = np.zeros((n_cells, n_planes), dtype=np.float32)
    t[:, list(zero_planes)] = 1
    return t.reshape(-1)


def write_observations(rep, out: np.ndarray, rows: list[int], tables: list[list], seats: list[int]) -> None:
    """Write the observations of ``rows`` of ``out`` (n, h, w, planes) from their unit tables and seats.

    ``rep`` supplies ``_template``, ``_offsets`` and ``_tops`` (per group),
    ``egocentric`` and ``_flipped(seat)``.
    """
    n_total = out.shape[0]
    per_row = rep._template.size
    n_planes = out.shape[-1]
    hw = per_row // n_planes
    flat = out.reshape(n_total, per_row)
    if len(rows) == n_total and rows == list(range(n_total)):
        flat[:] = rep._template
    else:
        flat[rows] = rep._template
    counts = [len(t) for t in tables]
    n = sum(counts)
    if n == 0:
        return
    # rows of one game share its table (self-play): convert each table once
    first: dict[int, int] = {}
    unique: list = []
    starts = []
    total = 0
    for t in tables:
        k = id(t)
        if k not in first:
            first[k] = total
            total += len(t)
            unique.append(t)
        starts.append(first[k])
    base = np.array([r for t in unique for r in t], dtype=np.int64).reshape(-1, 6)
    if len(unique) == len(tables):
        tab = base
    else:
        start_of = np.repeat(np.array(starts, dtype=np.int64), counts)
        offsets = np.arange(n, dtype=np.int64) - np.repeat(np.cumsum(counts) - counts, counts)
        tab = base[start_of + offsets]
    row_of = np.repeat(np.array(rows, dtype=np.int64), counts)
    seat_of = np.repeat(np.array(seats, dtype=np.int64), counts)
    cells = tab[:, 0]
    flips = [rep._flipped(s) for s in seats]
    if any(flips):
        flip_of = np.repeat(np.array(flips, dtype=bool), counts)
        cells = np.where(flip_of, hw - 1 - cells, cells)
    owner = tab[:, 3]
    if rep.egocentric:
        own = np.where(owner < 0, 0, np.where(owner == seat_of, 1, 2))
    else:
        own = np.where(owner < 0, 0, owner + 1)
    codes = np.stack([tab[:, 1], tab[:, 2], own, tab[:, 4] + 1, tab[:, 5]], axis=1)
    np.clip(codes, 0, rep._tops, out=codes)
    codes += rep._offsets
    cell_idx = row_of * hw + cells
    out.reshape(n_total * hw, n_planes)[cell_idx] = 0
    out.reshape(-1)[(cell_idx * n_planes)[:, None] + codes] = 1


def write_observation(rep, gs: GameState, player: int, out: np.ndarray | None) -> np.ndarray:
    """One observation (``out``, C-contiguous, written in place when given)."""
    shape = tuple(rep.observation_shape)
    if out is None:
        out = np.empty(shape, dtype=np.float32)
    elif out.shape != shape or not out.flags.c_contiguous:
        raise ValueError(f"observe: out must be a C-contiguous array of shape {shape}, not {out.shape}")
    write_observations(rep, out.reshape(1, *shape), [0], [unit_table(gs, player, rep.partial)], [player])
    return out
