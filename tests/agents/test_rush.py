"""The scripted bots reproduce the Java engine's games cycle for cycle.

Three kinds of evidence: the golden traces (every line the reference wrote,
actions included), the 8x8 results table of the reference, and per-cycle state
checksums of reference games on other maps (a CRC-32 over every state after
every cycle, in the layout of :func:`state_line`, computed from games the Java
engine played at the same commit).
"""

import gzip
import json
import zlib

import pytest

from agents.rush import LightDefense, LightRush, WorkerDefense, WorkerRush, WorkerRushPlusPlus
from beclone.match import play_match
from beclone.policy import make_policy
from tests.conftest import GOLDEN, GOLDEN_GAMES

MAP8 = "8x8/basesWorkers8x8.xml"


def _lines(path):
    opener = gzip.open if str(path).endswith(".gz") else open
    with opener(path, "rt", encoding="utf-8") as fh:
        return [json.loads(line) for line in fh]


@pytest.mark.parametrize("name", sorted(GOLDEN_GAMES))
def test_bots_write_the_golden_trace(name, tmp_path):
    map_name, a, b, limit, winner, final = GOLDEN_GAMES[name]
    out = tmp_path / "game.jsonl"
    r = play_match(map_name, make_policy(a), make_policy(b), max_cycles=limit, trace=str(out))
    gold, mine = _lines(GOLDEN / f"{name}.jsonl.gz"), _lines(out)
    assert len(mine) == len(gold)
    for i, (g, m) in enumerate(zip(gold, mine)):
        assert m == g, f"line {i + 1} differs"
    assert (r.winner, r.cycles, r.reason) == (winner, final, "elimination")


# rows: player 0; columns: player 1 (the reference's results, winner@cycle)
TABLE_8X8 = {
    "WorkerRush": {"WorkerRush": "0@1365", "WorkerDefense": "1@1220", "LightRush": "0@195", "Idle": "0@185"},
    "LightRush": {"WorkerRush": "1@240", "WorkerDefense": "0@659", "LightRush": "0@495", "Idle": "0@382"},
}


@pytest.mark.parametrize("p0,p1", [(a, b) for a, row in TABLE_8X8.items() for b in row])
def test_reference_results_on_8x8(p0, p1):
    r = play_match(MAP8, make_policy(p0), make_policy(p1))
    assert f"{r.winner}@{r.cycles}" == TABLE_8X8[p0][p1]


def state_line(gs) -> str:
    units = "".join(f"{u.id},{u.type.name},{u.player},{u.x},{u.y},{u.hp},{u.resources};" for u in gs.units)
    return f"{gs.time};{gs.res[0]},{gs.res[1]};{units}"


# map, player 0, player 1 -> (winner@cycle, CRC-32 of every state) from the reference engine, 3000 cycles
REFERENCE_GAMES = [
    ("8x8/basesWorkers8x8Obstacle.xml", "WorkerRush", "LightRush", "0@245", 0xB017AE08),
    ("8x8/basesWorkers8x8Obstacle.xml", "HeavyRush", "WorkerDefense", "0@960", 0xB12F2A5D),
    ("NoWhereToRun9x8.xml", "LightRush", "WorkerRushPlusPlus", "0@1089", 0xE729E253),
    ("NoWhereToRun9x8.xml", "RangedRush", "HeavyRush", "0@1480", 0x18956228),
    ("8x8/FourBasesWorkers8x8.xml", "WorkerRushPlusPlus", "LightDefense", "0@140", 0x87951661),
    ("8x8/FourBasesWorkers8x8.xml", "RangedDefense", "WorkerRush", "1@150", 0x6761A4F3),
    ("16x16/TwoBasesBarracks16x16.xml", "LightRush", "HeavyDefense", "0@674", 0x1B160303),
    ("16x16/TwoBasesBarracks16x16.xml", "RangedRush", "WorkerDefense", "0@545", 0xB6D61C3E),
    ("8x8/melee8x8Mixed4.xml", "LightDefense", "RangedRush", "0@124", 0xE4BFA13A),
    ("16x16/basesWorkers16x16noResources.xml", "WorkerRush", "LightRush", "1@640", 0xB4CBAD42),
    ("letMeOut.xml", "WorkerRushPlusPlus", "WorkerRush", "-1@3000", 0x351B89B1),
    ("10x10/basesWorkers10x10.xml", "WorkerDefense", "RangedDefense", "0@455", 0x1142D5B6),
    ("16x16/basesWorkers16x16.xml", "HeavyRush", "LightRush", "0@1390", 0x6CF3A1BF),
    ("16x16/basesWorkers16x16.xml", "LightRush", "LightDefense", "0@1658", 0xB2AF8CD9),
    ("24x24/basesWorkers24x24.xml", "LightRush", "WorkerRush", "0@1000", 0xA17D57E7),
]


# the same with both bots on breadth-first search (``pathfinding="bfs"``, microRTS's BFSPathFinding)
REFERENCE_GAMES_BFS = [
    ("8x8/basesWorkers8x8.xml", "WorkerRush", "WorkerRush", "-1@3000", 0x9670076A),
    ("8x8/basesWorkers8x8Obstacle.xml", "LightRush", "WorkerDefense", "0@1165", 0x11E9471B),
    ("16x16/basesWorkers16x16.xml", "RangedRush", "LightDefense", "1@1205", 0x75C35800),
    ("10x10/basesWorkers10x10.xml", "LightRush", "HeavyRush", "0@440", 0x60C2EA94),
]


@pytest.mark.parametrize(
    "map_name,p0,p1,result,crc,pathfinding",
    [(*g, "astar") for g in REFERENCE_GAMES] + [(*g, "bfs") for g in REFERENCE_GAMES_BFS],
)
def test_every_state_matches_reference_game(map_name, p0, p1, result, crc, pathfinding):
    acc = [0]

    def on_cycle(gs):
        acc[0] = zlib.crc32(state_line(gs).encode(), acc[0])

    bots = make_policy(p0, pathfinding=pathfinding), make_policy(p1, pathfinding=pathfinding)
    r = play_match(map_name, *bots, on_cycle=on_cycle)
    assert f"{r.winner}@{r.cycles}" == result
    assert acc[0] == crc


@pytest.mark.parametrize(
    "map_name,p0,p1",
    [
        (MAP8, "WorkerRush", "WorkerRush"),
        (MAP8, "WorkerDefense", "LightDefense"),
        ("10x10/basesWorkers10x10.xml", "HeavyRush", "RangedDefense"),
        ("8x8/basesWorkers8x8Obstacle.xml", "WorkerRushPlusPlus", "LightRush"),
        ("16x16/TwoBasesBarracks16x16.xml", "RangedRush", "WorkerDefense"),
    ],
)
def test_skipping_idle_free_cycles_changes_nothing(map_name, p0, p1):
    """acts_only_when_idle lets the loop jump over cycles where nobody is idle; the game must be the same."""
    states_full: list[str] = []
    r_full = play_match(
        map_name, make_policy(p0), make_policy(p1), on_cycle=lambda gs: states_full.append(state_line(gs))
    )
    r_skip = play_match(map_name, make_policy(p0), make_policy(p1))
    assert (r_skip.winner, r_skip.cycles) == (r_full.winner, r_full.cycles)
    assert [p.produced_by_type for p in r_skip.players] == [p.produced_by_type for p in r_full.players]
    assert [(p.harvested, p.returned, p.lost, p.killed) for p in r_skip.players] == [
        (p.harvested, p.returned, p.lost, p.killed) for p in r_full.players
    ]
    assert r_skip.players[0].decisions < r_full.players[0].decisions


def test_one_instance_plays_many_games_after_reset():
    bot, other = WorkerRush(), LightRush()
    first = play_match(MAP8, bot, other)
    play_match("10x10/basesWorkers10x10.xml", bot, other)
    again = play_match(MAP8, bot, other)
    assert (again.winner, again.cycles) == (first.winner, first.cycles) == (0, 195)
    c = bot.clone()
    assert c is not bot and (play_match(MAP8, c, LightRush()).cycles == 195)


def test_worker_rush_keeps_one_harvester_and_rushes_with_the_rest():
    r = play_match(MAP8, WorkerRush(), make_policy("Idle"))
    assert r.winner == 0 and r.players[0].produced_by_type == {"Worker": r.players[0].produced}
    assert r.players[0].returned > 0 and r.players[1].produced == 0


def test_defense_bots_hold_a_line_against_a_passive_opponent():
    # defenders never go further than H/2 from home, so a passive enemy on a 16x16 map survives
    for bot in (WorkerDefense(), LightDefense()):
        r = play_match("16x16/basesWorkers16x16.xml", bot, make_policy("Idle"), max_cycles=1500)
        assert r.winner == -1 and r.reason == "time_limit"
        assert r.players[1].lost == 0


def test_worker_rush_plus_plus_frees_its_harvester_when_resources_run_out():
    # no resources on the map, no money: the harvester joins the attack at once and the economy stays off
    r = play_match("16x16/basesWorkers16x16noResources.xml", WorkerRushPlusPlus(), make_policy("Idle"))
    assert r.winner == 0 and r.players[0].harvested == 0


def test_bfs_pathfinding_option_plays_a_game():
    r = play_match(MAP8, make_policy("WorkerRush", pathfinding="bfs"), make_policy("Idle"))
    assert r.winner == 0
    with pytest.raises(Exception, match="pathfinding"):
        make_policy("WorkerRush", pathfinding="teleport")


def test_bots_play_under_partial_observability():
    # the reference's scripts only react to what they see; with fog they still play legal games
    for name in ("WorkerRush", "LightRush", "WorkerDefense"):
        r = play_match("8x8/basesWorkers8x8.xml", make_policy(name), make_policy("RandomBiased"), partial=True, seed=1)
        assert r.fault == "" and r.reason in ("elimination", "time_limit") and r.players[0].decisions > 0
