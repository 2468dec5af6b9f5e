"""Pictures of a game: an ANSI text board, RGB frames and animated GIFs.

Text board (:func:`ansi_frame`), four characters per cell::

    t=12  P0 money 5  P1 money 5
       0   1   2   3
    0 $ 20 .   .   .       $ 20   resource pile with 20 left (green)
    1 .  W 1B10 .          W 1    worker, 1 hp (red: player 0, blue: player 1)
    2 .   .  ####  .       W 11   worker with 1 hp carrying 1
    3 .   .   .  B10       ####   wall

Letters: B Base, K Barracks, W Worker, L Light, H Heavy, R Ranged; the two
digits after a letter are hit points and the fourth character is the carried
load (blank when empty). With ``player_view`` set, cells that player cannot see
are dimmed and other players' units there are left out.

RGB frames (:func:`rgb_frame`) follow the paper's Figure 1: a dark board with
grid lines, resources green squares, bases white squares, barracks gray
squares, workers small gray circles, light units yellow, heavy orange and
ranged blue circles, each player-owned unit outlined red (player 0) or blue
(player 1), walls dark green-gray; pile amounts, carried loads and hit points
are written as numbers. ``save_gif`` writes frames to an animated GIF
atomically, and ``replay_frames`` renders the states of a recorded trace.

numpy and Pillow are imported inside the functions that need them.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import TYPE_CHECKING

from beclone.engine.game import GameState
from beclone.fsutil import atomic_file

if TYPE_CHECKING:
    import numpy as np

LETTERS = {"Base": "B", "Barracks": "K", "Worker": "W", "Light": "L", "Heavy": "H", "Ranged": "R"}

_RESET = "\x1b[0m"
_ANSI_PLAYER = ("\x1b[1;31m", "\x1b[1;34m")  # bold red, bold blue
_ANSI_OTHER = "\x1b[1;35m"
_ANSI_RESOURCE = "\x1b[1;32m"
_ANSI_WALL = "\x1b[100m"
_ANSI_DIM = "\x1b[2m"

# RGB colours of the frames.
BACKGROUND = (0, 0, 0)
GRID = (64, 64, 64)
WALL = (0, 72, 48)
FOG = (40, 40, 40)
PLAYER_OUTLINE = ((255, 0, 0), (0, 96, 255))
OTHER_OUTLINE = (255, 0, 255)
FILL = {
    "Resource": (0, 200, 0),
    "Base": (255, 255, 255),
    "Barracks": (160, 160, 160),
    "Worker": (160, 160, 160),
    "Light": (255, 255, 0),
    "Heavy": (255, 140, 0),
    "Ranged": (0, 170, 255),
}


def _visibility(gs: GameState, player: int) -> bytearray:
    w, h = gs.width, gs.height
    vis = bytearray(w * h)
    for u in gs.units:
        if u._player != player:
            continue
        r = u._type.sight_radius
        for y in range(max(0, u._y - r), min(h, u._y + r + 1)):
            for x in range(max(0, u._x - r), min(w, u._x + r + 1)):
                if (x - u._x) ** 2 + (y - u._y) ** 2 <= r * r:
                    vis[x + y * w] = 1
    return vis


def _cell_text(u) -> str:
    if u._type.is_resource:
        return f"${min(u._res, 999):>3}"
    letter = LETTERS.get(u._type.name, u._type.name[:1])
    carried = "" if u._res == 0 else str(min(u._res, 9))
    return f"{letter}{min(u._hp, 99):>2}{carried:1}"


def ansi_frame(gs: GameState, player_view: int | None = None, color: bool = True) -> str:
    """The board as text with ANSI colours (``color=False`` for plain text)."""
    w, h = gs.width, gs.height
    vis = _visibility(gs, player_view) if player_view is not None else None

    def paint(code: str, text: str) -> str:
        return f"{code}{text}{_RESET}" if color else text

    money = "  ".join(f"P{p} money {r}" for p, r in enumerate(gs.res))
    over = ""
    if gs.gameover():
        win = gs.winner()
        over = "  game over: " + (f"player {win} wins" if win >= 0 else "draw")
    lines = [f"t={gs.time}  {money}{over}" + (f"  (seen by player {player_view})" if vis is not None else "")]
    lines.append("   " + "".join(f"{x:^4}" for x in range(w)).rstrip())
    for y in range(h):
        row = [f"{y:>2} "]
        for x in range(w):
            c = x + y * w
            seen = vis is None or vis[c]
            u = gs._grid[c]
            if u is not None and not seen and u._player != player_view:
                u = None
            if gs.terrain[c]:
                row.append(paint(_ANSI_WALL, "####") if color else "####")
            elif u is None:
                row.append(paint(_ANSI_DIM, " ·  ") if not seen else " .  ")
            elif u._type.is_resource:
                row.append(paint(_ANSI_RESOURCE, _cell_text(u)))
            else:
                code = _ANSI_PLAYER[u._player] if 0 <= u._player < 2 else _ANSI_OTHER
                row.append(paint(code, _cell_text(u)))
        lines.append("".join(row).rstrip())
    lines.append("B base  K barracks  W worker  L light  H heavy  R ranged  $ resources  # wall; digits: hp, load")
    return "\n".join(lines) + "\n"


def _font(size: int):
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow without FreeType sizing
        return ImageFont.load_default()


def rgb_frame(gs: GameState, cell: int = 32, player_view: int | None = None) -> np.ndarray:
    """The board as an ``(height*cell, width*cell, 3)`` uint8 RGB image."""
    import numpy as np
    from PIL import Image, ImageDraw

    if cell < 8:
        raise ValueError(f"cell must be at least 8 pixels, got {cell}")
    w, h = gs.width, gs.height
    img = Image.new("RGB", (w * cell, h * cell), BACKGROUND)
    draw = ImageDraw.Draw(img)
    vis = _visibility(gs, player_view) if player_view is not None else None
    small = _font(max(8, cell * 3 // 8))
    for y in range(h):
        for x in range(w):
            x0, y0 = x * cell, y * cell
            if gs.terrain[x + y * w]:
                draw.rectangle((x0, y0, x0 + cell - 1, y0 + cell - 1), fill=WALL)
            elif vis is not None and not vis[x + y * w]:
                draw.rectangle((x0, y0, x0 + cell - 1, y0 + cell - 1), fill=FOG)
            draw.rectangle((x0, y0, x0 + cell - 1, y0 + cell - 1), outline=GRID)
    line = max(1, cell // 12)
    for u in gs.units:
        if vis is not None and u._player != player_view and not vis[u._x + u._y * w]:
            continue
        name = u._type.name
        fill = FILL.get(name, (200, 200, 200))
        x0, y0 = u._x * cell, u._y * cell
        if u._player >= 0:
            outline = PLAYER_OUTLINE[u._player] if u._player < 2 else OTHER_OUTLINE
        else:
            outline = None
        if name in ("Resource", "Base", "Barracks"):
            m = max(1, cell // 16)
            box = (x0 + m, y0 + m, x0 + cell - 1 - m, y0 + cell - 1 - m)
            draw.rectangle(box, fill=fill, outline=outline, width=line if outline else 0)
        else:
            m = cell // 4 if name == "Worker" else cell // 8
            box = (x0 + m, y0 + m, x0 + cell - 1 - m, y0 + cell - 1 - m)
            draw.ellipse(box, fill=fill, outline=outline, width=line)
        if u._type.is_resource:
            _text(draw, (x0 + cell / 2, y0 + cell / 2), str(u._res), small, (0, 0, 0))
        else:
            if u._res:
                _text(draw, (x0 + cell / 2, y0 + cell / 2), str(u._res), small, (0, 0, 0))
            _text(draw, (x0 + cell * 0.2, y0 + cell * 0.2), str(u._hp), small, (255, 255, 255), stroke=True)
    return np.asarray(img, dtype=np.uint8).copy()


def _text(draw, center, text: str, font, fill, stroke: bool = False) -> None:
    kwargs = {"stroke_width": 1, "stroke_fill": (0, 0, 0)} if stroke else {}
    try:
        draw.text(center, text, fill=fill, font=font, anchor="mm", **kwargs)
    except (ValueError, TypeError):  # bitmap fonts have no anchors
        draw.text((center[0] - 3 * len(text), center[1] - 5), text, fill=fill, font=font)


def save_gif(frames: Iterable[np.ndarray], path: str | os.PathLike, fps: float = 10.0) -> Path:
    """Write RGB frames as a looping animated GIF, atomically; returns the path."""
    from PIL import Image

    images = [Image.fromarray(f) for f in frames]
    if not images:
        raise ValueError("save_gif needs at least one frame")
    if fps <= 0:
        raise ValueError(f"fps must be positive, got {fps}")
    path = Path(path)
    with atomic_file(path) as f:
        images[0].save(
            f,
            format="GIF",
            save_all=True,
            append_images=images[1:],
            duration=max(20, round(1000 / fps)),
            loop=0,
        )
    return path


def replay_frames(
    trace_path: str | os.PathLike,
    gs: GameState,
    every: int = 1,
    cell: int = 32,
    render: Callable[[GameState], np.ndarray] | None = None,
):
    """Replay a trace on ``gs`` and render every ``every``-th state (and the last one).

    Returns ``(frames, result)`` where ``result`` is the
    :class:`~beclone.engine.trace.ReplayResult` of the replay.
    """
    from beclone.engine.trace import replay

    if every < 1:
        raise ValueError(f"every must be at least 1, got {every}")
    draw = render or (lambda g: rgb_frame(g, cell))
    frames = []
    last = [-1]

    def on_state(g: GameState) -> None:
        if g.time % every == 0:
            frames.append(draw(g))
            last[0] = g.time

    result = replay(trace_path, gs, on_state=on_state)
    if last[0] != gs.time:
        frames.append(draw(gs))
    return frames, result


class FrameRecorder:
    """Collects an RGB frame every ``every`` cycles; pass it as ``play_match(..., on_cycle=recorder)``.

    Call it once on the initial state too if the first frame should show t=0.
    """

    def __init__(self, every: int = 1, cell: int = 32, player_view: int | None = None):
        if every < 1:
            raise ValueError(f"every must be at least 1, got {every}")
        self.every = every
        self.cell = cell
        self.player_view = player_view
        self.frames: list = []
        self._last = -1

    def __call__(self, gs: GameState) -> None:
        if gs.time % self.every == 0 or gs.gameover():
            if gs.time != self._last:
                self.frames.append(rgb_frame(gs, self.cell, self.player_view))
                self._last = gs.time
