"""Mayari reproduces the reference's games: the deterministic ones to the end, the others up to a random draw.

The golden traces were played by the Java engine with ``mayariBot.mayari``.
Their unit IDs have gaps (the reference's bot creates throwaway units, which
advances Java's one ID counter), so units are paired by creation: type, owner
and the cell where they first appear. CoacAI is not a policy of this project:
in the games against it, its recorded actions are replayed for its seat and
Mayari's side is checked.
"""

import gzip
import json
import zlib

import pytest

from agents.mayari import Mayari, MayariError, i32
from beclone.engine.actions import parse_action
from beclone.engine.maps import load_map
from beclone.engine.trace import unit_records
from beclone.engine.view import View
from beclone.match import Match, play_match
from beclone.policy import make_policy
from tests.conftest import GOLDEN

# trace -> (map, Mayari's seat, opponent policy or None to replay the trace's, cycle limit, winner, last cycle)
GAMES = {
    "Mayari_vs_WR_8x8": ("8x8/basesWorkers8x8.xml", 0, "WorkerRush", 3000, 1, 440),
    "Mayari_vs_RR_10x10": ("10x10/basesWorkers10x10.xml", 0, "RangedRush", 4000, 0, 555),
    "Mayari_vs_LD_NoWhereToRun9x8": ("NoWhereToRun9x8.xml", 0, "LightDefense", 4000, 0, 795),
    "Mayari_vs_CoacAI_12x12": ("12x12/basesWorkers12x12.xml", 0, None, 4000, 1, 1266),
    "CoacAI_vs_Mayari_10x10": ("10x10/basesWorkers10x10.xml", 1, None, 4000, 0, 1100),
}


def _lines(name):
    with gzip.open(GOLDEN / f"{name}.jsonl.gz", "rt", encoding="utf-8") as fh:
        return [json.loads(line) for line in fh]


class _Ids:
    """Trace IDs and engine IDs of the same units, paired the first time a state lists them."""

    def __init__(self):
        self.to_engine: dict[int, int] = {}
        self.to_trace: dict[int, int] = {}

    def update(self, gs, records):
        fresh = [u for u in gs.units if u.id not in self.to_trace]
        for rec in records:
            if rec[0] in self.to_engine:
                continue
            for u in fresh:
                if [u.type.name, u.player, u.x, u.y] == rec[1:5]:
                    self.to_engine[rec[0]] = u.id
                    self.to_trace[u.id] = rec[0]
                    fresh.remove(u)
                    break


class _Recorder:
    """Plays a Mayari and keeps the actions it returned this cycle."""

    def __init__(self, bot):
        self.bot = bot
        self.name = "Mayari"
        self.last = []

    def reset(self, player, view):
        self.bot.reset(player, view)

    def act(self, view):
        self.last = self.bot.act(view)
        return self.last


def follow(name, bot=None):
    """Play the golden trace's game with ``bot`` in Mayari's seat (see :func:`follow_trace`)."""
    map_name, seat, opponent, limit, _, _ = GAMES[name]
    return follow_trace(_lines(name), map_name, seat, opponent, limit, bot)


def follow_trace(gold, map_name, seat, opponent, limit, bot=None):
    """Play a trace's game with ``bot`` in Mayari's seat: (first cycle that differs or None, ids, match).

    ``opponent`` names the policy of the other seat, or is None to replay the trace's actions for it.
    """
    me = _Recorder(bot if bot is not None else Mayari(seed=0))
    seats = [None, None]
    seats[seat] = me
    if opponent is not None:
        seats[1 - seat] = make_policy(opponent)
    m = Match(map_name, seats, max_cycles=limit)
    ids = _Ids()
    ids.update(m.gs, gold[0]["units"])
    if hasattr(me.bot, "ids"):
        me.bot.ids = ids
    for k in range(1, len(gold), 3):
        issued, after = (gold[k], gold[k + 1]), gold[k + 2]
        t = issued[0]["t"]
        orders = [None, None]
        if opponent is None:
            orders[1 - seat] = [
                (ids.to_engine.get(uid, -1 - uid), parse_action(text)) for uid, text in issued[1 - seat]["actions"]
            ]
        me.last = []
        m.cycle_step(tuple(orders))
        mine = [[ids.to_trace.get(uid, uid), str(a)] for uid, a in me.last]
        if mine != issued[seat]["actions"]:
            return t, ids, m
        ids.update(m.gs, after["units"])
        units = unit_records(m.gs)
        for rec in units:
            rec[0] = ids.to_trace.get(rec[0], rec[0])
        if units != after["units"] or list(m.gs.res) != after["res"]:
            return t, ids, m
    return None, ids, m


class JavaDraws(Mayari):
    """A Mayari whose random draws take the direction the reference's shuffle gave (read from the trace)."""

    def __init__(self, name):
        super().__init__(seed=0)
        self.moves = {}  # (t, trace unit ID) -> directions of its moves that cycle, in order
        seat = GAMES[name][1]
        for rec in _lines(name):
            if rec.get("issue_player") == seat:
                for uid, text in rec["actions"]:
                    a = parse_action(text)
                    self.moves.setdefault((rec["t"], uid), []).append(a.parameter)
        self.ids = None
        self.used = {}

    def pick(self, time, unit_id, directions):
        self.random_cycles.append(time)
        key = (time, self.ids.to_trace.get(unit_id, unit_id))
        k = self.used.get(key, 0)
        self.used[key] = k + 1
        wanted = self.moves.get(key, [])
        return wanted[k] if k < len(wanted) and wanted[k] in directions else directions[0]


@pytest.mark.parametrize("name", ["Mayari_vs_WR_8x8", "Mayari_vs_RR_10x10"])
def test_deterministic_golden_games_are_written_line_for_line(name, tmp_path):
    """The games Java replays identically: every action list and every state, to the last cycle."""
    map_name, seat, opponent, limit, winner, final = GAMES[name]
    for seed in (0, 7):
        out = tmp_path / f"{seed}.jsonl"
        bots = [make_policy("Mayari", seed=seed), make_policy(opponent)]
        if seat == 1:
            bots.reverse()
        r = play_match(map_name, *bots, max_cycles=limit, trace=str(out), seed=seed)
        assert (r.winner, r.cycles, r.reason) == (winner, final, "elimination")
        gold = _lines(name)
        mine = [json.loads(line) for line in out.read_text().splitlines()]
        assert len(mine) == len(gold)
        ids = _Ids()
        for i, (g, m) in enumerate(zip(gold, mine)):
            if "units" in g:
                # pair by creation; the engine's IDs are dense, the reference's have gaps
                for rec_m, rec_g in zip(m["units"], g["units"]):
                    if rec_g[0] not in ids.to_engine and rec_m[1:5] == rec_g[1:5]:
                        ids.to_engine[rec_g[0]] = rec_m[0]
                        ids.to_trace[rec_m[0]] = rec_g[0]
                m = dict(m, units=[[ids.to_trace.get(u[0], u[0]), *u[1:]] for u in m["units"]])
            else:
                m = dict(m, actions=[[ids.to_trace.get(u, u), a] for u, a in m["actions"]])
            assert m == g, f"line {i + 1} differs"


def test_the_deterministic_games_draw_nothing_at_random():
    """Java replays these games identically because Mayari never has two directions to choose from there."""
    for name in ("Mayari_vs_WR_8x8", "Mayari_vs_RR_10x10"):
        bot = Mayari(seed=3)
        t, _, _ = follow(name, bot)
        assert t is None
        assert bot.random_cycles == []


def test_against_coacai_replayed_mayari_plays_the_whole_game():
    """Mayari_vs_CoacAI_12x12 with CoacAI's recorded actions: Mayari's side is the reference's to the end."""
    bot = Mayari(seed=0)
    t, _, m = follow("Mayari_vs_CoacAI_12x12", bot)
    assert t is None
    r = m.result()
    assert (r.winner, r.cycles) == (1, 1266)
    assert bot.random_cycles == []


@pytest.mark.parametrize("name,first_draw", [("Mayari_vs_LD_NoWhereToRun9x8", 390), ("CoacAI_vs_Mayari_10x10", 610)])
def test_other_games_follow_the_trace_up_to_the_first_random_draw(name, first_draw):
    """Every seed plays the reference's game up to the first cycle in which Mayari draws a direction."""
    diverged = set()
    for seed in (0, 1, 2):
        bot = Mayari(seed=seed)
        t, _, _ = follow(name, bot)
        assert bot.random_cycles[0] == first_draw
        assert t is None or t >= first_draw
        diverged.add(t)
    assert first_draw in diverged  # the draw matters: some seed leaves the reference's game there


@pytest.mark.parametrize("name,draws", [("Mayari_vs_LD_NoWhereToRun9x8", 60), ("CoacAI_vs_Mayari_10x10", 3)])
def test_with_the_references_draws_the_whole_game_is_the_references(name, draws):
    """Feeding the directions Java's shuffles gave, the non-deterministic games are reproduced to the end."""
    bot = JavaDraws(name)
    t, _, m = follow(name, bot)
    assert t is None
    _, _, _, _, winner, final = GAMES[name]
    r = m.result()
    assert (r.winner, r.cycles) == (winner, final)
    assert len(bot.random_cycles) == draws


def test_a_second_action_for_one_unit_replaces_the_first():
    """NoWhereToRun9x8, t=440: Mayari gives a ranged unit move(up) then move(down); it walks down, as in Java."""
    bot = JavaDraws("Mayari_vs_LD_NoWhereToRun9x8")
    seen = []
    orig = bot.act

    def act(view):
        out = orig(view)
        if view.time == 440:
            seen.extend(out)
        return out

    bot.act = act
    t, ids, m = follow("Mayari_vs_LD_NoWhereToRun9x8", bot)
    assert t is None  # every state matched the trace's, the one after cycle 440 included
    ranged = ids.to_engine[2011]
    assert [str(a) for uid, a in seen if uid == ranged] == ["move(up)", "move(down)"]
    gold = _lines("Mayari_vs_LD_NoWhereToRun9x8")
    after = next(r for r in gold if r.get("tag") == "after_cycle" and r["t"] == 441)
    assert next(u for u in after["units"] if u[0] == 2011)[7] == "move(down)@440"


def test_same_seed_same_game_and_seeds_make_different_games():
    results = {}
    for seed in (0, 0, 1, 2, 3):
        states = []
        r = play_match(
            "NoWhereToRun9x8.xml",
            make_policy("Mayari", seed=seed),
            make_policy("LightDefense"),
            max_cycles=800,
            on_cycle=lambda gs, states=states: states.append(str(unit_records(gs))),
        )
        digest = hash(tuple(states))
        if seed in results:
            assert results[seed] == (r.winner, r.cycles, digest)
        results[seed] = (r.winner, r.cycles, digest)
    assert len({v[2] for v in results.values()}) > 1


def test_java_int_arithmetic():
    """A busy builder's Integer.MIN_VALUE inside a site's score wraps around as in Java."""
    assert i32(2**31 - 1 + 1) == -(2**31)
    assert i32(-(2**31) - 4) == 2**31 - 4
    assert i32(10 * i32(-(2**31) - 4)) == -40


def test_registered_name():
    bot = make_policy("Mayari", seed=5)
    assert isinstance(bot, Mayari) and bot.seed == 5


# ------------------------------------------------------------------ maps Mayari was not written for
def _map_xml(width, height, money, units, walls=()):
    """A microRTS map file: ``units`` are (type, player, x, y, amount), IDs in order."""
    terrain = "".join("1" if (x, y) in walls else "0" for y in range(height) for x in range(width))
    rows = []
    for i, (kind, player, x, y, amount) in enumerate(units):
        hp = {"Base": 10, "Barracks": 4}.get(kind, 1)
        rows.append(
            f'<rts.units.Unit type="{kind}" ID="{i}" player="{player}" x="{x}" y="{y}" '
            f'resources="{amount}" hitpoints="{hp}"></rts.units.Unit>'
        )
    players = "".join(f'<rts.Player ID="{p}" resources="{m}"></rts.Player>' for p, m in enumerate(money))
    return (
        f'<rts.PhysicalGameState width="{width}" height="{height}"><terrain>{terrain}</terrain>'
        f"<players>{players}</players><units>{''.join(rows)}</units></rts.PhysicalGameState>"
    )


BAD_MAPS = {
    # Mayari has workers and money but no base (the enemy has one)
    "nobase8x8": _map_xml(
        8,
        8,
        (5, 5),
        [
            ("Resource", -1, 0, 0, 20),
            ("Resource", -1, 7, 7, 20),
            ("Worker", 0, 1, 1, 0),
            ("Worker", 0, 2, 1, 0),
            ("Worker", 1, 6, 6, 0),
            ("Base", 1, 5, 6, 0),
        ],
    ),
    # no enemy unit at all: the game is over after one cycle
    "noenemy8x8": _map_xml(8, 8, (5, 5), [("Resource", -1, 0, 0, 20), ("Base", 0, 2, 1, 0), ("Worker", 0, 1, 1, 0)]),
    # a wall splits the map: nobody can reach the other side
    "walled8x8": _map_xml(
        8,
        8,
        (5, 5),
        [
            ("Resource", -1, 0, 0, 20),
            ("Resource", -1, 7, 7, 20),
            ("Base", 0, 2, 1, 0),
            ("Base", 1, 5, 6, 0),
            ("Worker", 0, 1, 1, 0),
            ("Worker", 1, 6, 6, 0),
        ],
        walls={(4, y) for y in range(8)},
    ),
    # only a barracks and money, no base, worker or resource
    "barracksonly10x10": _map_xml(
        10, 10, (20, 5), [("Barracks", 0, 2, 2, 0), ("Base", 1, 7, 7, 0), ("Worker", 1, 6, 7, 0)]
    ),
}

# (map, opponent, cycles compared, CRC-32 of those states without unit IDs, what ends the comparison) from the
# jar's games (GameRunner, 1500 cycles): "w@c", the whole game (winner@cycle), Mayari drawing nothing at random;
# "draw", the states before Mayari's first random draw; "cut", the first cycles only (to keep the test short)
JAVA_GAMES = [
    ("nobase8x8", "WorkerRush", 130, 0x7BC559BD, "1@130"),
    ("nobase8x8", "PassiveAI", 125, 0x1DA326C1, "0@125"),
    ("noenemy8x8", "WorkerRush", 1, 0x6F3F2983, "0@1"),
    ("walled8x8", "WorkerRush", 500, 0xCDE431BC, "cut"),
    ("walled8x8", "PassiveAI", 1500, 0x8488C4E7, "-1@1500"),
    ("barracksonly10x10", "WorkerRush", 100, 0x5BF83476, "1@100"),
    ("barracksonly10x10", "PassiveAI", 220, 0x9D4AD684, "0@220"),
    ("16x16/basesWorkers16x16noResources.xml", "WorkerRush", 50, 0x898AEE28, "draw"),
    ("16x16/basesWorkers16x16noResources.xml", "PassiveAI", 50, 0x796DC793, "draw"),
    ("letMeOut.xml", "WorkerRush", 410, 0xA3C96B98, "draw"),
    ("letMeOut.xml", "PassiveAI", 290, 0x6CD37140, "draw"),
]


def _map_path(tmp_path, name):
    if name not in BAD_MAPS:
        return name
    path = tmp_path / f"{name}.xml"
    path.write_text(BAD_MAPS[name])
    return str(path)


def _state_line(gs):
    units = "".join(f"{u.type.name},{u.player},{u.x},{u.y},{u.hp},{u.resources};" for u in gs.units)
    return f"{gs.time};{list(gs.res)};{units}"


@pytest.mark.parametrize("map_name,opponent,cycles,crc,end", JAVA_GAMES)
def test_maps_without_base_resources_enemy_or_way_play_as_the_jar(tmp_path, map_name, opponent, cycles, crc, end):
    acc = [0]

    def on_cycle(gs):
        if gs.time <= cycles:
            acc[0] = zlib.crc32(_state_line(gs).encode(), acc[0])

    bot = Mayari(seed=0)
    path = _map_path(tmp_path, map_name)
    limit = cycles + 1 if end in ("draw", "cut") else 1500
    r = play_match(path, bot, make_policy(opponent), max_cycles=limit, on_cycle=on_cycle)
    assert r.reason in ("elimination", "time_limit")
    assert acc[0] == crc
    if end == "draw":
        assert bot.random_cycles[0] == cycles
    else:
        assert bot.random_cycles == []
        if end != "cut":
            assert f"{r.winner}@{r.cycles}" == end


def test_where_the_jar_throws_the_policy_raises_a_clear_error(tmp_path):
    """Money for barracks and no enemy to measure the site against: the jar dies of a NullPointerException."""
    path = tmp_path / "alone.xml"
    path.write_text(BAD_MAPS["noenemy8x8"].replace('resources="5"', 'resources="20"'))
    view = View(load_map(str(path)).new_game(), 0)
    bot = Mayari(seed=0)
    bot.reset(0, view)
    with pytest.raises(MayariError, match="no enemy unit"):
        bot.act(view)
    r = play_match(str(path), Mayari(seed=0), make_policy("PassiveAI"), max_cycles=100)
    assert (r.winner, r.reason, r.fault_player) == (1, "crash", 0)
    assert "MayariError" in r.fault


def test_live_against_the_jar(java, tmp_path):
    """The jar's own game on a map without a base for Mayari, replayed by this port line for line."""
    path = _map_path(tmp_path, "nobase8x8")
    trace = tmp_path / "java.jsonl"
    rows, _ = java.run_games(path, "mayariBot.mayari", "ai.abstraction.WorkerRush", max_cycles=500, trace=trace)
    gold = [json.loads(line) for line in trace.read_text().splitlines()]
    t, _, m = follow_trace(gold, path, 0, "WorkerRush", 500)
    assert t is None
    assert (m.gs.winner(), m.gs.time) == (rows[0]["winner"], rows[0]["cycles"])


def test_under_partial_observability_no_enemy_in_sight_is_the_same_clear_error():
    """The reference is a full-observability bot: with no enemy in sight it fails as on a map without one."""
    r = play_match(
        "16x16/basesWorkers16x16.xml", Mayari(seed=1), make_policy("WorkerRush"), partial=True, max_cycles=200
    )
    assert (r.winner, r.reason, r.fault_player) == (1, "crash", 0)
    assert "there is no enemy unit" in r.fault
