"""A* and BFS: the first step microRTS's searches take, checked against literal slow versions."""

import random

import pytest

from agents.pathfinding import DOWN, LEFT, RIGHT, UP, astar, astar_reads, bfs, bfs_reads, geometry, pathfinder


def _grid(rows: list[str]) -> tuple[int, int, bytearray]:
    """'#' blocked, '.' free; returns (width, height, blocked)."""
    h, w = len(rows), len(rows[0])
    return w, h, bytearray(1 if ch == "#" else 0 for row in rows for ch in row)


def slow_astar(w, h, blocked, start, tx, ty, sq_range):
    """The reference open list literally: parallel arrays, shifted on insert, popped from the end."""
    open_pos, open_h, open_parent = [start], [abs(start % w - tx) + abs(start // w - ty)], [start]
    cost = {start: 0}
    seen = {start}
    closed = {}
    while open_pos:
        pos, parent = open_pos.pop(), open_parent.pop()
        open_h.pop()
        if pos in closed:
            continue
        closed[pos] = parent
        x, y = pos % w, pos // w
        if (x - tx) ** 2 + (y - ty) ** 2 <= sq_range:
            last = pos
            while parent != pos:
                last, pos, parent = pos, parent, closed[parent]
            for d, delta in ((DOWN, w), (LEFT, -1), (UP, -w), (RIGHT, 1)):
                if last == pos + delta:
                    return d
            return -1
        for ok, nb in ((y > 0, pos - w), (x < w - 1, pos + 1), (y < h - 1, pos + w), (x > 0, pos - 1)):
            if ok and nb not in seen and not blocked[nb]:
                cost[nb] = cost[pos] + 1
                f = cost[nb] + abs(nb % w - tx) + abs(nb // w - ty)
                i = len(open_pos) - 1
                while i >= 0 and open_h[i] + cost[open_pos[i]] < f:
                    i -= 1
                open_pos.insert(i + 1, nb)
                open_h.insert(i + 1, f - cost[nb])
                open_parent.insert(i + 1, pos)
                seen.add(nb)
    return -1


def slow_bfs(w, h, blocked, start, tx, ty, sq_range):
    queue = [(start, start)]
    seen = {start}
    closed = {}
    while queue:
        pos, parent = queue.pop(0)
        closed[pos] = parent
        x, y = pos % w, pos // w
        if (x - tx) ** 2 + (y - ty) ** 2 <= sq_range:
            last = pos
            while parent != pos:
                last, pos, parent = pos, parent, closed[parent]
            for d, delta in ((DOWN, w), (LEFT, -1), (UP, -w), (RIGHT, 1)):
                if last == pos + delta:
                    return d
            return -1
        for ok, nb in ((y > 0, pos - w), (x < w - 1, pos + 1), (y < h - 1, pos + w), (x > 0, pos - 1)):
            if ok and nb not in seen and not blocked[nb]:
                seen.add(nb)
                queue.append((nb, pos))
    return -1


def test_worker_next_to_corner_resource_steps_left_not_up():
    # basesWorkers8x8: worker at (1,1), resource at (0,0); microRTS goes LEFT first
    w, h, blocked = _grid(
        ["#.......", "........", "........", "........", "........", "........", "........", "........"]
    )
    assert astar(geometry(w, h), blocked, 1 + 1 * w, 0, 0, 1) == LEFT


def test_start_already_in_range_and_no_path_give_minus_one():
    w, h, blocked = _grid(["...", ".#.", "..."])
    geo = geometry(w, h)
    assert astar(geo, blocked, 0, 1, 0, 1) == -1  # (0,0) is next to (1,0): already there
    w, h, blocked = _grid([".#..", "##..", "...."])
    geo = geometry(w, h)
    assert astar(geo, blocked, 0, 3, 2, 0) == -1  # (0,0) is walled in
    assert bfs(geo, blocked, 0, 3, 2, 0) == -1


def test_ties_pop_newest_first():
    # open board, target straight down-right: among equal-f children the last generated (left, down) wins
    w, h, blocked = _grid(["....", "....", "....", "...."])
    geo = geometry(w, h)
    assert astar(geo, blocked, 0, 3, 3, 0) == DOWN
    assert astar(geo, blocked, 15, 0, 0, 0) == LEFT
    assert bfs(geo, blocked, 0, 3, 3, 0) == RIGHT  # BFS: first discovered path wins (right before down)


def test_detour_around_wall():
    w, h, blocked = _grid(["....", ".##.", ".#..", "...."])
    geo = geometry(w, h)
    start = 0 + 2 * w  # (0,2)
    assert astar(geo, blocked, start, 2, 2, 0) == DOWN  # around the bottom
    assert slow_astar(w, h, blocked, start, 2, 2, 0) == DOWN


@pytest.mark.parametrize("seed", range(6))
def test_astar_and_bfs_match_literal_versions_on_random_boards(seed):
    rng = random.Random(seed)
    for _ in range(60):
        w, h = rng.randint(2, 12), rng.randint(2, 12)
        blocked = bytearray(1 if rng.random() < 0.25 else 0 for _ in range(w * h))
        geo = geometry(w, h)
        start = rng.randrange(w * h)
        tx, ty = rng.randrange(w), rng.randrange(h)
        for r in (0, 1, 2, 3):
            want = slow_astar(w, h, blocked, start, tx, ty, r * r)
            assert astar(geo, blocked, start, tx, ty, r * r) == want, (w, h, start, tx, ty, r)
            assert bfs(geo, blocked, start, tx, ty, r * r) == slow_bfs(w, h, blocked, start, tx, ty, r * r)


@pytest.mark.parametrize("seed", range(3))
def test_a_search_depends_on_the_cells_it_reads_only(seed):
    rng = random.Random(100 + seed)
    for _ in range(80):
        w, h = rng.randint(2, 10), rng.randint(2, 10)
        blocked = bytearray(1 if rng.random() < 0.3 else 0 for _ in range(w * h))
        geo = geometry(w, h)
        start = rng.randrange(w * h)
        tx, ty = rng.randrange(w), rng.randrange(h)
        r2 = rng.choice((0, 1, 4))
        for search, traced in ((astar, astar_reads), (bfs, bfs_reads)):
            d, reads = traced(geo, blocked, start, tx, ty, r2)
            assert d == search(geo, blocked, start, tx, ty, r2)
            assert len(set(reads)) == len(reads) and start not in reads
            other = bytearray(blocked)
            for c in set(range(w * h)) - set(reads) - {start}:
                other[c] = rng.randint(0, 1)  # anything the search did not read
            assert traced(geo, other, start, tx, ty, r2) == (d, reads)


def test_pathfinder_names():
    assert pathfinder("astar") is astar and pathfinder("BFS") is bfs
    with pytest.raises(ValueError, match="astar, bfs"):
        pathfinder("dijkstra")
