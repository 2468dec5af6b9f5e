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

Here the open list is two stacks. With unit steps and the Manhattan h, a
neighbour's f is its parent's f or that plus 2, so the open list only ever
holds the lowest f present, F, and F + 2: ``low`` holds the entries of f = F
in discovery order (popping its end pops the newest among the lowest f, as
microRTS does) and ``high`` those of F + 2; when ``low`` runs out, ``high``
takes its place and F grows by 2. That is the reference's pop order exactly,
in constant time per entry.

BFS follows ``BFSPathFinding``: a FIFO queue, neighbours in the same order,
goal test on pop.
"""

from __future__ import annotations

from collections import deque
from functools import lru_cache

UP, RIGHT, DOWN, LEFT = 0, 1, 2, 3


class Geometry:
    """Per-map-size tables: cell coordinates and neighbours in search order."""

    __slots__ = ("width", "height", "n", "xs", "ys", "nbrs", "around")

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
        #: per cell, the neighbours up, right, down, left, -1 where off the map
        self.around = tuple(
            (
                c - width if c >= width else -1,
                c + 1 if c % width < width - 1 else -1,
                c + width if c + width < self.n else -1,
                c - 1 if c % width > 0 else -1,
            )
            for c in range(self.n)
        )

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
    return astar_reads(geo, blocked, start, tx, ty, sq_range)[0]


def astar_reads(geo: Geometry, blocked: bytearray, start: int, tx: int, ty: int, sq_range: int) -> tuple[int, list]:
    """:func:`astar`'s answer and the cells whose ``blocked`` value the search read (each once).

    The answer depends on ``blocked`` only through those cells: on any board
    that agrees with this one on them the search runs the same way.
    """
    xs, ys, around = geo.xs, geo.ys, geo.around
    # first[c]: the first step of the path to c (its discovery fixes it, as it fixes c's parent and g);
    # -1: not read yet, -2: read and blocked
    first = [-1] * geo.n
    first[start] = start
    reads: list[int] = []
    read = reads.append
    low = [start]  # f = F, discovery order
    high: list[int] = []  # f = F + 2
    while True:
        if not low:
            if not high:
                return -1, reads
            low, high = high, low
        pos = low.pop()
        x, y = xs[pos], ys[pos]
        if (x - tx) * (x - tx) + (y - ty) * (y - ty) <= sq_range:
            return (-1 if pos == start else geo.direction(start, first[pos])), reads
        step = first[pos]
        if step == start:
            step = -1  # children of the start are their own first step
        # a neighbour one step nearer the target (h - 1) keeps f, any other has f + 2
        up, right, down, left = around[pos]
        if up >= 0 and first[up] == -1:
            read(up)
            if blocked[up]:
                first[up] = -2
            else:
                first[up] = up if step < 0 else step
                (low if y > ty else high).append(up)
        if right >= 0 and first[right] == -1:
            read(right)
            if blocked[right]:
                first[right] = -2
            else:
                first[right] = right if step < 0 else step
                (low if x < tx else high).append(right)
        if down >= 0 and first[down] == -1:
            read(down)
            if blocked[down]:
                first[down] = -2
            else:
                first[down] = down if step < 0 else step
                (low if y < ty else high).append(down)
        if left >= 0 and first[left] == -1:
            read(left)
            if blocked[left]:
                first[left] = -2
            else:
                first[left] = left if step < 0 else step
                (low if x > tx else high).append(left)


def bfs(geo: Geometry, blocked: bytearray, start: int, tx: int, ty: int, sq_range: int) -> int:
    """First step of microRTS's BFS from ``start`` to within ``sqrt(sq_range)`` of ``(tx, ty)``, or -1."""
    return bfs_reads(geo, blocked, start, tx, ty, sq_range)[0]


def bfs_reads(geo: Geometry, blocked: bytearray, start: int, tx: int, ty: int, sq_range: int) -> tuple[int, list]:
    """:func:`bfs`'s answer and the cells whose ``blocked`` value it read (each once), as :func:`astar_reads`."""
    xs, ys, nbrs = geo.xs, geo.ys, geo.nbrs
    parent = [-1] * geo.n  # -1: not read yet, -2: read and blocked
    parent[start] = start
    reads: list[int] = []
    queue = deque([start])
    while queue:
        pos = queue.popleft()
        x, y = xs[pos], ys[pos]
        if (x - tx) * (x - tx) + (y - ty) * (y - ty) <= sq_range:
            if pos == start:
                return -1, reads
            last = pos
            p = parent[pos]
            while p != start:
                last = p
                p = parent[p]
            return geo.direction(start, last), reads
        for nb in nbrs[pos]:
            if parent[nb] == -1:
                reads.append(nb)
                if blocked[nb]:
                    parent[nb] = -2
                else:
                    parent[nb] = pos
                    queue.append(nb)
    return -1, reads


#: the searches' variants that also name the cells they read (see :func:`astar_reads`)
READS = {astar: astar_reads, bfs: bfs_reads}

PATHFINDERS = {"astar": astar, "AStar": astar, "AStarPathFinding": astar, "bfs": bfs, "BFS": bfs, "BFSPathFinding": bfs}


def pathfinder(name: str):
    """The search function for a pathfinding name (``astar`` or ``bfs``)."""
    try:
        return PATHFINDERS[name]
    except KeyError:
        raise ValueError(f"pathfinding must be one of astar, bfs; got {name!r}") from None
