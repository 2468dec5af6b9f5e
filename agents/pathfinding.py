"""Pathfinding for the scripted bots: microRTS's A* and BFS on integer cell indices.

Both searches return the *first step* of a path, as a direction (up 0, right 1,
down 2, left 3), or -1 when there is no path or the start already satisfies the
goal. The goal is "any cell whose squared Euclidean distance to the target is
at most ``range²``", so range 0 is the target cell itself, range 1 a cell next
to it, and a unit's attack range a firing position.

A cell can be entered when ``blocked[cell] == 0``; the caller builds ``blocked``
from walls, units, pending reservations and the cells already claimed by
other orders of the same frame.

The A* follows microRTS's ``AStarPathFinding`` exactly, because the first step
it picks decides the whole game:

==================  ==========================================================
 neighbours          generated up, right, down, left
 discovery           a cell enters the open list once; its g is fixed then
 h                   Manhattan distance to the target cell; f = g + h
 open list           sorted by f, highest first; the last entry is popped; a
                     new entry goes after every entry with f >= its own, so
                     among equal f the newest is popped first
 goal test           on pop
==================  ==========================================================

Here the open list is a sorted list of integer keys ``-f * M + n`` (``n`` the
discovery counter, ``M`` larger than any counter) kept with ``bisect.insort``,
which gives the same pop order without shifting arrays of three fields.

BFS follows ``BFSPathFinding``: a FIFO queue, neighbours in the same order,
goal test on pop.
"""

from __future__ import annotations

from bisect import insort
from collections import deque
from functools import lru_cache

UP, RIGHT, DOWN, LEFT = 0, 1, 2, 3


class Geometry:
    """Per-map-size tables: cell coordinates and neighbours in search order."""

    __slots__ = ("width", "height", "n", "xs", "ys", "nbrs")

    def __init__(self, width: int, height: int):
        self.width = width
        self.height = height
        self.n = n = width * height
        self.xs = [c % width for c in range(n)]
        self.ys = [c // width for c in range(n)]
        nbrs = []
        for c in range(n):
            x, y = c % width, c // width
            out = []
            if y > 0:
                out.append(c - width)
            if x < width - 1:
                out.append(c + 1)
            if y < height - 1:
                out.append(c + width)
            if x > 0:
                out.append(c - 1)
            nbrs.append(tuple(out))
        self.nbrs = tuple(nbrs)

    def direction(self, start: int, step: int) -> int:
        """The direction of a step from ``start`` to the neighbouring cell ``step`` (microRTS's test order)."""
        w = self.width
        if step == start + w:
            return DOWN
        if step == start - 1:
            return LEFT
        if step == start - w:
            return UP
        if step == start + 1:
            return RIGHT
        return -1


@lru_cache(maxsize=64)
def geometry(width: int, height: int) -> Geometry:
    """The (cached) tables of a map size."""
    return Geometry(width, height)


def astar(geo: Geometry, blocked: bytearray, start: int, tx: int, ty: int, sq_range: int) -> int:
    """First step of microRTS's A* from ``start`` to within ``sqrt(sq_range)`` of ``(tx, ty)``, or -1."""
    xs, ys, nbrs = geo.xs, geo.ys, geo.nbrs
    n = geo.n
    m = n + 1
    sx, sy = xs[start], ys[start]
    parent = [-1] * n
    cost = [0] * n
    parent[start] = start
    cells = [start]
    h0 = (sx - tx if sx > tx else tx - sx) + (sy - ty if sy > ty else ty - sy)
    open_keys = [-h0 * m]
    counter = 1
    while open_keys:
        pos = cells[open_keys.pop() % m]
        x, y = xs[pos], ys[pos]
        if (x - tx) * (x - tx) + (y - ty) * (y - ty) <= sq_range:
            if pos == start:
                return -1
            last = pos
            p = parent[pos]
            while p != start:
                last = p
                p = parent[p]
            return geo.direction(start, last)
        g = cost[pos] + 1
        for nb in nbrs[pos]:
            if parent[nb] == -1 and not blocked[nb]:
                parent[nb] = pos
                cost[nb] = g
                nx, ny = xs[nb], ys[nb]
                f = g + (nx - tx if nx > tx else tx - nx) + (ny - ty if ny > ty else ty - ny)
                insort(open_keys, counter - f * m)
                cells.append(nb)
                counter += 1
    return -1


def bfs(geo: Geometry, blocked: bytearray, start: int, tx: int, ty: int, sq_range: int) -> int:
    """First step of microRTS's BFS from ``start`` to within ``sqrt(sq_range)`` of ``(tx, ty)``, or -1."""
    xs, ys, nbrs = geo.xs, geo.ys, geo.nbrs
    parent = [-1] * geo.n
    parent[start] = start
    queue = deque([start])
    while queue:
        pos = queue.popleft()
        x, y = xs[pos], ys[pos]
        if (x - tx) * (x - tx) + (y - ty) * (y - ty) <= sq_range:
            if pos == start:
                return -1
            last = pos
            p = parent[pos]
            while p != start:
                last = p
                p = parent[p]
            return geo.direction(start, last)
        for nb in nbrs[pos]:
            if parent[nb] == -1 and not blocked[nb]:
                parent[nb] = pos
                queue.append(nb)
    return -1


PATHFINDERS = {"astar": astar, "AStar": astar, "AStarPathFinding": astar, "bfs": bfs, "BFS": bfs, "BFSPathFinding": bfs}


def pathfinder(name: str):
    """The search function for a pathfinding name (``astar`` or ``bfs``)."""
    try:
        return PATHFINDERS[name]
    except KeyError:
        raise ValueError(f"pathfinding must be one of astar, bfs; got {name!r}") from None
