"""Rendering: the ANSI board, Figure-1 style RGB frames, GIFs and replays rendered to frames."""

import numpy as np
import pytest
from PIL import Image

from beclone.engine.actions import RIGHT, move
from beclone.engine.maps import load_map
from beclone.engine.render import (
    FILL,
    PLAYER_OUTLINE,
    WALL,
    FrameRecorder,
    ansi_frame,
    replay_frames,
    rgb_frame,
    save_gif,
)
from beclone.match import play_match
from tests.conftest import GOLDEN
from tests.engine.pictures import game


def test_ansi_frame_plain_text_shows_units_hp_load_money_and_time():
    gs = game(
        """
        $20 W0c1 B0
        #   .    L1h3
        """,
        res=(7, 3),
    )
    text = ansi_frame(gs, color=False)
    lines = text.splitlines()
    assert lines[0].startswith("t=0  P0 money 7  P1 money 3")
    assert "$ 20" in lines[2] and "W 11" in lines[2] and "B10" in lines[2]
    assert "####" in lines[3] and "L 3" in lines[3]
    assert "\x1b[" not in text and "B base" in lines[-1]


def test_ansi_frame_colours_players_red_and_blue():
    gs = game("W0 . W1")
    text = ansi_frame(gs)
    assert "\x1b[1;31mW 1" in text and "\x1b[1;34mW 1" in text


def test_ansi_frame_for_one_player_hides_what_it_cannot_see():
    gs = game("W0 . . . . . W1")
    assert ansi_frame(gs, color=False).count("W 1") == 2
    seen = ansi_frame(gs, player_view=0, color=False)
    assert seen.count("W 1") == 1 and "seen by player 0" in seen


def test_ansi_frame_reports_game_over():
    assert "player 0 wins" in ansi_frame(game("W0 . ."), color=False)


def test_rgb_frame_layout_and_figure_one_colours():
    gs = game(
        """
        $20 B0 K1
        W0  L1 #
        H0  R1 .
        """
    )
    img = rgb_frame(gs, cell=32)
    assert img.shape == (96, 96, 3) and img.dtype == np.uint8

    def near(x, y, colour, dx=16, dy=16):
        return tuple(int(v) for v in img[y * 32 + dy, x * 32 + dx]) == colour

    assert near(0, 0, FILL["Resource"], 4, 4)
    assert near(1, 0, FILL["Base"], 24, 24)
    assert near(2, 0, FILL["Barracks"], 24, 24)
    assert near(0, 1, FILL["Worker"], 16, 16)
    assert near(1, 1, FILL["Light"], 22, 22)
    assert near(0, 2, FILL["Heavy"], 22, 22)
    assert near(1, 2, FILL["Ranged"], 22, 22)
    assert near(2, 1, WALL, 10, 10)
    # outlines: red for player 0's base, blue for player 1's barracks
    assert near(1, 0, PLAYER_OUTLINE[0], 2, 16)
    assert near(2, 0, PLAYER_OUTLINE[1], 2, 16)


def test_rgb_frame_changes_when_a_unit_moves():
    gs = game("W0 . . B1")
    before = rgb_frame(gs, cell=16)
    gs.issue(0, [(0, move(RIGHT))])
    for _ in range(10):
        gs.cycle()
    after = rgb_frame(gs, cell=16)
    assert not np.array_equal(before[:, :16], after[:, :16])
    assert not np.array_equal(before[:, 16:32], after[:, 16:32])


def test_rgb_frame_rejects_tiny_cells():
    with pytest.raises(ValueError):
        rgb_frame(game("W0 B1"), cell=4)


def test_save_gif_writes_an_animated_gif_atomically(tmp_path):
    gs = game("W0 . . B1")
    frames = [rgb_frame(gs, cell=16)]
    gs.issue(0, [(0, move(RIGHT))])
    for _ in range(10):
        gs.cycle()
    frames.append(rgb_frame(gs, cell=16))
    path = save_gif(frames, tmp_path / "game.gif", fps=5)
    with Image.open(path) as im:
        assert im.format == "GIF" and im.n_frames == 2 and im.size == (64, 16)
    assert [p.name for p in tmp_path.iterdir()] == ["game.gif"]
    with pytest.raises(ValueError):
        save_gif([], tmp_path / "empty.gif")


def test_replay_frames_renders_a_golden_trace():
    gs = load_map("8x8/basesWorkers8x8.xml").new_game()
    frames, result = replay_frames(GOLDEN / "WR_vs_Passive_8x8.jsonl.gz", gs, every=20, cell=16)
    assert result.identical and gs.time == 185
    assert len(frames) == 185 // 20 + 2  # t=0, 20, ..., 180 and the final state
    assert all(f.shape == (128, 128, 3) for f in frames)


def test_frame_recorder_collects_frames_of_a_match():
    from agents.passive import PassiveAI

    rec = FrameRecorder(every=50, cell=8)
    r = play_match("4x4/basesWorkers4x4.xml", PassiveAI(), PassiveAI(), max_cycles=200, on_cycle=rec)
    assert r.cycles == 200 and len(rec.frames) == 4 and rec.frames[0].shape == (32, 32, 3)
