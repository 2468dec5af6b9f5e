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
unit, set one plane per group there. :func:`update_observations` gives the
same planes from the table a row showed before: only the cells whose entry
changed are written, each as one row of a table of every possible cell
(the codes of the five groups, clipped, in mixed radix).
"""

from __future__ import annotations

from collections.abc import Iterable
from itertools import compress
from operator import ne

import numpy as np

from beclone.engine.game import GameState
from beclone.engine.view import View


def unit_table(gs: GameState, player: int = 0, partial: bool = False) -> list[tuple[int, int, int, int, int, int]]:
    """``(cell, hp, res, owner, type id, action type)`` per unit the player's observation shows."""
    units = View(gs, player, partial=True).units if partial else gs.units
    w = gs.width
    get = gs.pending.get
    return [
        (u.x + u.y * w, u.hp, u.resources, u.player, u.type.id, a.action.type if (a := get(u.id)) is not None else 0)
        for u in units
    ]


def table_and_idle(gs: GameState) -> tuple[list[tuple[int, int, int, int, int, int]], tuple[list, list]]:
    """:func:`unit_table` of the whole board, and each player's idle units as ``(cell, unit)`` pairs
    (cells are unique, so sorting the pairs never compares units), in one pass."""
    w = gs.width
    get = gs.pending.get
    table = []
    add = table.append
    idle: tuple[list, list] = ([], [])
    for u in gs.units:
        a = get(u.id)
        p = u.player
        c = u.x + u.y * w
        if a is None:
            add((c, u.hp, u.resources, p, u.type.id, 0))
            if p == 0 or p == 1:
                idle[p].append((c, u))
        else:
            add((c, u.hp, u.resources, p, u.type.id, a.action.type))
    return table, idle


def byte_view(arr: np.ndarray) -> memoryview | None:
    """``arr``'s bytes as a writable ``memoryview`` (writing a slice of it costs less than writing a numpy row),
    or None when ``arr`` is not one C-contiguous writable block. Made per use: nothing keeps ``arr`` exported."""
    try:
        mv = arr.data.cast("B")
    except (TypeError, ValueError, AttributeError):
        return None
    return None if mv.readonly else mv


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
        if rep.pile_self_seat >= 0:
            own = np.where((owner < 0) & (seat_of == rep.pile_self_seat), 1, own)
    else:
        own = np.where(owner < 0, 0, owner + 1)
    codes = np.stack([tab[:, 1], tab[:, 2], own, tab[:, 4] + 1, tab[:, 5]], axis=1)
    np.clip(codes, 0, rep._tops, out=codes)
    codes += rep._offsets
    cell_idx = row_of * hw + cells
    out.reshape(n_total * hw, n_planes)[cell_idx] = 0
    out.reshape(-1)[(cell_idx * n_planes)[:, None] + codes] = 1


def update_observations(rep, out: np.ndarray, rows: list[tuple]) -> None:
    """Bring rows of ``out`` (n, h, w, planes) up to date with their unit tables, cell by cell.

    ``rows`` holds ``(seat_row, table)`` pairs: ``seat_row`` (a
    :class:`beclone.env.rows.SeatRow`) names the row of ``out`` and the seat it
    shows, and its ``shown`` is the unit table the row currently shows
    (``None``: unknown, the row is rewritten whole); it is replaced by
    ``table``. Only the cells of entries that left or arrived are written: a
    cell an entry left is reset to the empty cell, a cell an entry arrived at
    gets that entry's five planes. Any matching of equal old and new entries
    gives the same result: tables of equal length (no unit appeared or
    vanished, the common case) are matched position by position, others as
    sets. The result is that of :func:`write_observations`; the work is
    proportional to what changed.
    """
    n_total = out.shape[0]
    n_planes = out.shape[-1]
    per_row = rep._template.size
    hw = per_row // n_planes
    cells2d = out.reshape(n_total * hw, n_planes)
    (o0, o1, o2, o3, o4), (t0, t1, t2, t3, t4), (s0, s1, s2, s3), patterns, pattern_rows, pattern_bytes = _cell_codes(
        rep
    )
    ego = rep.egocentric
    pile_seat = rep.pile_self_seat
    whole: list[int] = []
    writes: dict[int, int] = {}  # cell of out -> its new content (a pattern id, or the planes' flat index)
    ones: list[int] = []
    diffs: dict[tuple[int, int], tuple] = {}  # the rows of one game share both tables
    coded: dict[int, tuple] = {}  # id(arrived entries) -> (them, their (cell, owner, code but the owner's))
    left: Iterable = ()
    for rec, table in rows:
        row, seat = rec.row, rec.seat
        old = rec.shown
        rec.shown = table
        if old is None:
            whole.append(row)
            arrived = table
        else:
            key = (id(old), id(table))
            got = diffs.get(key)
            if got is None or got[0] is not old or got[1] is not table:
                if len(old) == len(table):
                    changed = list(map(ne, old, table))
                    got = (old, table, list(compress(table, changed)), list(compress(old, changed)))
                else:
                    a, b = set(old), set(table)
                    got = (old, table, b - a, a - b)
                diffs[key] = got
            arrived, left = got[2], got[3]
            if not arrived and not left:
                continue
        last = hw - 1 if rep._flipped(seat) else -1
        rb = row * hw
        if old is not None:
            for t in left:
                writes[rb + (last - t[0] if last >= 0 else t[0])] = 0  # the empty cell: every code 0
        if patterns is not None:
            # the codes but the owner's, clipped once for the rows that share these entries (one game's seats)
            pre = coded.get(id(arrived))
            if pre is None or pre[0] is not arrived:
                part = []
                for cell, hp, res, owner, tid, act in arrived:
                    hp = hp if 0 <= hp <= t0 else (0 if hp < 0 else t0)
                    res = res if 0 <= res <= t1 else (0 if res < 0 else t1)
                    ty = tid + 1 if 0 <= tid + 1 <= t3 else (0 if tid < -1 else t3)
                    act = act if 0 <= act <= t4 else (0 if act < 0 else t4)
                    part.append((cell, owner, hp * s0 + res * s1 + ty * s3 + act))
                pre = coded[id(arrived)] = (arrived, part)
            for cell, owner, k in pre[1]:
                if owner < 0:
                    own = 1 if seat == pile_seat else 0
                elif ego:
                    own = 1 if owner == seat else 2
                else:
                    own = owner + 1
                if own > t2:
                    own = t2
                writes[rb + (last - cell if last >= 0 else cell)] = k + own * s2
            continue
        for cell, hp, res, owner, tid, act in arrived:
            if owner < 0:
                own = 1 if seat == pile_seat else 0
            elif ego:
                own = 1 if owner == seat else 2
            else:
                own = owner + 1
            if own > t2:
                own = t2
            hp = hp if 0 <= hp <= t0 else (0 if hp < 0 else t0)
            res = res if 0 <= res <= t1 else (0 if res < 0 else t1)
            ty = tid + 1 if 0 <= tid + 1 <= t3 else (0 if tid < -1 else t3)
            act = act if 0 <= act <= t4 else (0 if act < 0 else t4)
            c = rb + (last - cell if last >= 0 else cell)
            writes[c] = -1
            b = c * n_planes
            ones += (b + o0 + hp, b + o1 + res, b + o2 + own, b + o3 + ty, b + o4 + act)
    if whole:
        out.reshape(n_total, per_row)[whole] = rep._template
    if writes:
        if patterns is not None:
            mv = byte_view(out) if _VIEW_FROM <= len(writes) <= _FEW and out.dtype is _FLOAT32 else None
            if mv is not None:  # one by one: cheaper than a fancy index for a few cells
                size = n_planes * 4
                for c, k in writes.items():
                    b = c * size
                    mv[b : b + size] = pattern_bytes[k]
            elif len(writes) <= _FEW:
                for c, k in writes.items():
                    cells2d[c] = pattern_rows[k]
            else:
                cells2d[list(writes)] = patterns[list(writes.values())]
        else:
            cells2d[list(writes)] = rep._template[:n_planes]
            if ones:
                cells2d[[c for c, v in writes.items() if v < 0]] = 0
                out.reshape(-1)[ones] = 1


_MAX_PATTERNS = 1 << 15
#: up to this many cells, writing them one by one beats one fancy index (numpy's fixed cost per call)
_FEW = 16
#: from this many cells on, writing them through a byte view (:func:`byte_view`) beats numpy's row writes
_VIEW_FROM = 3
_FLOAT32 = np.dtype(np.float32)


def _cell_codes(rep) -> tuple:
    """``(offsets, tops, strides, patterns, rows, row_bytes)`` of a representation's five groups, built once per representation.

    ``patterns[k]`` is the planes of one cell whose codes ``(c0..c4)`` give
    ``k = c0*s0 + c1*s1 + c2*s2 + c3*s3 + c4`` (``strides = (s0, s1, s2, s3)``);
    ``None`` when there would be more than :data:`_MAX_PATTERNS` of them.
    ``rows`` is ``list(patterns)``, its rows as views (cheaper to write from), and ``row_bytes`` their bytes
    (written into a :func:`byte_view`), or both None.
    """
    got = rep.__dict__.get("_cell_code_cache")
    if got is not None:
        return got
    offsets = tuple(int(v) for v in rep._offsets)
    tops = tuple(int(v) for v in rep._tops)
    sizes = [t + 1 for t in tops]
    s3 = sizes[4]
    s2 = sizes[3] * s3
    s1 = sizes[2] * s2
    s0 = sizes[1] * s1
    n = sizes[0] * s0
    patterns = None
    if n <= _MAX_PATTERNS:
        n_planes = int(rep.observation_shape[-1])
        codes = np.indices(sizes).reshape(5, -1).T
        patterns = np.zeros((n, n_planes), dtype=np.float32)
        patterns[np.arange(n)[:, None], codes + np.array(offsets)] = 1
    rows = None if patterns is None else list(patterns)
    got = (offsets, tops, (s0, s1, s2, s3), patterns, rows, None if rows is None else [r.tobytes() for r in rows])
    rep._cell_code_cache = got
    return got


def write_observation(rep, gs: GameState, player: int, out: np.ndarray | None) -> np.ndarray:
    """One observation (``out``, C-contiguous, written in place when given)."""
    shape = tuple(rep.observation_shape)
    if out is None:
        out = np.empty(shape, dtype=np.float32)
    elif out.shape != shape or not out.flags.c_contiguous:
        raise ValueError(f"observe: out must be a C-contiguous array of shape {shape}, not {out.shape}")
    write_observations(rep, out.reshape(1, *shape), [0], [unit_table(gs, player, rep.partial)], [player])
    return out
