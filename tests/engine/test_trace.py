"""Traces: writing, reading, action text round trips and replay errors."""

import pytest

from beclone.engine.actions import DOWN, LEFT, UnitAction, attack, harvest, move, parse_action, produce, return_, wait
from beclone.engine.maps import load_map
from beclone.engine.trace import TraceError, TraceWriter, read_trace, replay
from tests.conftest import GOLDEN


@pytest.mark.parametrize(
    "action",
    [
        wait(10),
        wait(-1),
        move(LEFT),
        harvest(0),
        return_(1),
        produce(DOWN, "Worker"),
        attack(3, 4),
        UnitAction(1, 7),  # out-of-range directions are kept as numbers
        UnitAction(4, -1, -1, -1, "Light"),
    ],
)
def test_action_text_round_trips(action):
    assert parse_action(str(action)) == action


def test_action_texts_of_the_trace_schema():
    assert [str(a) for a in (wait(10), move(LEFT), produce(DOWN, "Worker"), attack(3, 4))] == [
        "wait(10)",
        "move(left)",
        "produce(down,Worker)",
        "attack_location(3,4)",
    ]
    with pytest.raises(ValueError):
        parse_action("fly(up)")


@pytest.mark.parametrize("suffix", [".jsonl", ".jsonl.gz"])
def test_a_written_game_replays_identically(tmp_path, suffix):
    path = tmp_path / f"game{suffix}"
    gs = load_map("8x8/basesWorkers8x8.xml").new_game()
    with TraceWriter(path) as w:
        w.init(gs)
        for _ in range(30):
            acts = [(u.id, gs.legal_actions(u)[-1]) for u in gs.units if u.player == 0 and gs.is_idle(u)]
            w.actions(gs.time, 0, acts)
            w.actions(gs.time, 1, [])
            gs.issue(0, acts)
            gs.cycle()
            w.after_cycle(gs)
    assert [p.name for p in tmp_path.iterdir()] == [path.name]
    recs = list(read_trace(path))
    assert recs[0]["tag"] == "init" and len(recs) == 1 + 3 * 30
    result = replay(path, load_map("8x8/basesWorkers8x8.xml").new_game())
    assert result.identical and result.cycles == 30


def test_an_aborted_writer_leaves_no_file(tmp_path):
    path = tmp_path / "t.jsonl"
    with pytest.raises(RuntimeError):
        with TraceWriter(path) as w:
            w.init(load_map("4x4/basesWorkers4x4.xml").new_game())
            raise RuntimeError("stop")
    assert list(tmp_path.iterdir()) == []


def test_bad_trace_files_raise_trace_errors(tmp_path):
    gs = load_map("4x4/basesWorkers4x4.xml").new_game()
    lst = tmp_path / "list.jsonl"
    lst.write_text("[1, 2]\n")
    with pytest.raises(TraceError, match="not a JSON object"):
        replay(lst, gs)
    trunc = tmp_path / "cut.jsonl.gz"
    data = (GOLDEN / "WR_vs_Passive_8x8.jsonl.gz").read_bytes()
    trunc.write_bytes(data[: len(data) // 2])
    with pytest.raises(TraceError, match="cannot read trace"):
        replay(trunc, load_map("8x8/basesWorkers8x8.xml").new_game())
    tag = tmp_path / "tag.jsonl"
    tag.write_text('{"t":0,"tag":"middle"}\n')
    with pytest.raises(TraceError, match="known 'tag'"):
        replay(tag, gs)
