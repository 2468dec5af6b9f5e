"""CoacAI reproduces the Java bot's games: exactly where Java is deterministic, up to its first random choice elsewhere.

The reference bot draws from an unseeded generator in one place (an attacker
with no path moves in a random direction), so of its golden games only
CoacAI_vs_HR_16x16 replays identically in Java. In the others the port must
agree with every recorded line until its first random draw; and when the
draws are taken from the trace (the direction Java moved that unit in), the
whole game must be Java's, move for move. Mayari, the opponent in two of the
games, is played by replaying its recorded actions.
"""

from __future__ import annotations

import gzip
import json
import subprocess
import zlib

import pytest

from agents.coac import HASH_16X16A, CoacAI, java_string_hash, state_text
from beclone.engine.actions import MOVE, NONE, parse_action
from beclone.engine.maps import load_map
from beclone.engine.view import View
from beclone.match import play_match
from beclone.policy import Policy, make_policy
from tests.conftest import GOLDEN

# trace -> (map, player 0, player 1, cycle limit, winner, final cycle)
GAMES = {
    "CoacAI_vs_HR_16x16": ("16x16/basesWorkers16x16.xml", "CoacAI", "HeavyRush", 4000, 0, 1130),
    "CoacAI_vs_WR_8x8": ("8x8/basesWorkers8x8.xml", "CoacAI", "WorkerRush", 3000, 0, 846),
    "CoacAI_vs_Mayari_10x10": ("10x10/basesWorkers10x10.xml", "CoacAI", "Mayari", 4000, 0, 1100),
    "Mayari_vs_CoacAI_12x12": ("12x12/basesWorkers12x12.xml", "Mayari", "CoacAI", 4000, 1, 1266),
}


def _lines(path) -> list[dict]:
    opener = gzip.open if str(path).endswith(".gz") else open
    with opener(path, "rt", encoding="utf-8") as fh:
        return [json.loads(line) for line in fh]


class TraceBook:
    """A golden trace indexed by cycle, with its units paired to the engine's by creation (type, owner, cell)."""

    def __init__(self, name: str):
        self.records = _lines(GOLDEN / f"{name}.jsonl.gz")
        self.states = {r["t"]: r for r in self.records if "tag" in r}
        self.actions = {(r["t"], r["issue_player"]): r["actions"] for r in self.records if "issue_player" in r}
        self.to_engine: dict[int, int] = {}
        self.to_trace: dict[int, int] = {}

    def sync(self, view: View) -> None:
        """Pair the units the trace's state at the view's time lists with the engine's units, where not yet paired."""
        rec = self.states.get(view.time)
        if rec is None:
            return
        fresh = [u for u in view.units if u.id not in self.to_trace]
        for tid, tname, player, x, y, *_ in rec["units"]:
            if tid in self.to_engine:
                continue
            for u in fresh:
                if (u.type.name, u.player, u.x, u.y) == (tname, player, x, y):
                    self.to_engine[tid], self.to_trace[u.id] = u.id, tid
                    fresh.remove(u)
                    break

    def recorded(self, time: int, player: int) -> list:
        return self.actions.get((time, player), [])


class TraceSeat(Policy):
    """Plays one seat of a golden game by giving back the actions the trace records for it."""

    name = "TraceSeat"

    def __init__(self, book: TraceBook):
        super().__init__()
        self.book = book

    def act(self, view: View):
        self.book.sync(view)
        eng = self.book.to_engine
        return [
            (eng.get(tid, -1 - tid), parse_action(text)) for tid, text in self.book.recorded(view.time, self.player)
        ]


class JavaDraws(CoacAI):
    """CoacAI whose random draws are the directions Java's bot moved in (the trace's action for that unit)."""

    def __init__(self, book: TraceBook):
        super().__init__()
        self.book = book
        self.draws: list[tuple[int, int]] = []

    def act(self, view: View):
        self.book.sync(view)
        self.now = view.time
        return super().act(view)

    def random_direction(self, unit) -> int:
        self.draws.append((self.now, unit.id))
        tid = self.book.to_trace.get(unit.id)
        for uid, text in self.book.recorded(self.now, self.player):
            a = parse_action(text)
            if uid == tid and a.type == MOVE:
                return a.parameter
        return 0  # Java waited: no move was possible from any start


class CountingDraws(CoacAI):
    """CoacAI (seeded as usual) that notes when it draws (and keeps a trace's pairing up to date)."""

    def __init__(self, book: TraceBook | None = None, **kw):
        super().__init__(**kw)
        self.book = book
        self.draws: list[tuple[int, int]] = []

    def act(self, view: View):
        if self.book is not None:
            self.book.sync(view)
        self.now = view.time
        return super().act(view)

    def random_direction(self, unit) -> int:
        self.draws.append((self.now, unit.id))
        return super().random_direction(unit)


def first_difference(gold: list[dict], mine: list[dict]) -> int | None:
    """Index of the first line that differs, units compared by creation; None when the traces are the same."""
    to_trace: dict[int, int] = {}
    for i, (g, m) in enumerate(zip(gold, mine)):
        if "units" in g:
            if "units" not in m:
                return i
            paired = set(to_trace.values())
            for tid, *key in g["units"]:
                if tid in paired:
                    continue
                for eid, *mkey in m["units"]:
                    if eid not in to_trace and mkey[:4] == key[:4]:
                        to_trace[eid] = tid
                        paired.add(tid)
                        break
            m = {**m, "units": [[to_trace.get(u[0], -1), *u[1:]] for u in m["units"]]}
        elif "actions" in m:
            m = {**m, "actions": [[to_trace.get(uid, -1), a] for uid, a in m["actions"]]}
        if g != m:
            return i
    return None if len(gold) == len(mine) else min(len(gold), len(mine))


def _seats(name: str, coac: CoacAI, book: TraceBook):
    _, a, b, *_ = GAMES[name]
    out = []
    for spec in (a, b):
        out.append(coac if spec == "CoacAI" else TraceSeat(book) if spec == "Mayari" else make_policy(spec))
    return out


def _play(name: str, coac: CoacAI, book: TraceBook, tmp_path):
    map_name, _, _, limit, _, _ = GAMES[name]
    out = tmp_path / f"{name}.jsonl"
    r = play_match(map_name, *_seats(name, coac, book), max_cycles=limit, trace=str(out))
    return r, _lines(out)


def test_deterministic_golden_game_is_identical_line_for_line(tmp_path):
    name = "CoacAI_vs_HR_16x16"
    book = TraceBook(name)
    coac = CountingDraws()
    r, mine = _play(name, coac, book, tmp_path)
    assert mine == book.records  # every action and every state, IDs included
    assert (r.winner, r.cycles, r.reason) == (0, 1130, "elimination")
    assert coac.draws == []  # nothing random happened: that is why Java replays this game


# the cycle and unit (trace ID) of the first random draw in each game Java does not repeat; None: CoacAI never
# draws there (that game's randomness is Mayari's, whose recorded actions are replayed)
FIRST_DRAW = {
    "CoacAI_vs_WR_8x8": (201, 17),
    "Mayari_vs_CoacAI_12x12": (915, 1968),
    "CoacAI_vs_Mayari_10x10": None,
}


@pytest.mark.parametrize("name", sorted(FIRST_DRAW))
def test_follows_java_up_to_the_first_random_choice(name, tmp_path):
    book = TraceBook(name)
    coac = CountingDraws(book, seed=3)
    r, mine = _play(name, coac, book, tmp_path)
    i = first_difference(book.records, mine)
    if FIRST_DRAW[name] is None:
        assert coac.draws == [] and i is None
        assert (r.winner, r.cycles) == GAMES[name][4:]
        return
    t, tid = FIRST_DRAW[name]
    assert coac.draws[0][0] == t and book.to_trace[coac.draws[0][1]] == tid
    seat = GAMES[name][1:3].index("CoacAI")
    # every line before CoacAI's actions of that cycle is Java's
    issued = next(k for k, rec in enumerate(book.records) if rec.get("t") == t and rec.get("issue_player") == seat)
    assert i is not None and i >= issued  # seed 3 does not draw Java's direction there: the games part


@pytest.mark.parametrize("name", sorted(GAMES))
def test_with_java_draws_fed_back_the_whole_game_is_java(name, tmp_path):
    book = TraceBook(name)
    coac = JavaDraws(book)
    r, mine = _play(name, coac, book, tmp_path)
    assert first_difference(book.records, mine) is None
    _, _, _, _, winner, final = GAMES[name]
    assert (r.winner, r.cycles) == (winner, final)


def _digest(seed: int | None, game_seed: int = 0) -> tuple:
    acc = [0]

    def on_cycle(gs):
        acc[0] = zlib.crc32(repr([(u.id, u.x, u.y, u.hp, u.resources) for u in gs.units]).encode(), acc[0])

    r = play_match(
        "8x8/basesWorkers8x8.xml", CoacAI(seed=seed), make_policy("WorkerRush"), seed=game_seed, on_cycle=on_cycle
    )
    return r.winner, r.cycles, acc[0]


def test_random_choices_come_from_the_seeded_generator():
    assert _digest(5) == _digest(5)  # same seed, same game
    assert len({_digest(s) for s in (1, 2, 3)}) > 1  # the draws matter, and they follow the seed
    # without a seed of its own the bot takes the game's per-player seed (player 0 of game 0: 1)
    assert _digest(None, game_seed=0) == _digest(1, game_seed=0)


def test_java_string_hash_and_the_map_switch():
    assert java_string_hash("") == 0 and java_string_hash("hello") == 99162322
    for map_name, expected in [
        ("16x16/basesWorkers16x16A.xml", HASH_16X16A),
        ("16x16/basesWorkers16x16.xml", HASH_16X16A),  # same contents
        ("8x8/basesWorkers8x8.xml", -74437068),  # Java's value for this map
    ]:
        gs = load_map(map_name).new_game()
        assert java_string_hash(state_text(View(gs, 0))) == expected
        bot = CoacAI()
        bot.reset(0, View(gs, 0))
        bot.act(View(gs, 0))
        assert bot.map_16x16a == (expected == HASH_16X16A)


def test_idle_units_without_an_action_wait_one_cycle():
    gs = load_map("8x8/basesWorkers8x8.xml").new_game()
    bot = make_policy("CoacAI")
    assert isinstance(bot, CoacAI)
    view = View(gs, 0)
    bot.reset(0, view)
    acts = dict(bot.act(view))
    assert set(acts) == {u.id for u in view.idle_units()}
    # the base trains, the worker heads for the resource; nothing waits 10 cycles
    assert all(not (a.type == NONE and a.parameter != 1) for a in acts.values())


_MAP = """<rts.PhysicalGameState width="8" height="8">
  <terrain>{terrain}</terrain>
  <players>
    <rts.Player ID="0" resources="5"></rts.Player>
    <rts.Player ID="1" resources="5"></rts.Player>
  </players>
  <units>
{units}
  </units>
</rts.PhysicalGameState>
"""


def _odd_map(path, units: list[tuple], walls: tuple[int, ...] = ()) -> str:
    """An 8x8 map file with the given units (type, player, x, y, resources) and wall cells."""
    rows = [
        f'    <rts.units.Unit type="{t}" ID="{i}" player="{p}" x="{x}" y="{y}" resources="{r}" hitpoints="{hp}"></rts.units.Unit>'
        for i, (t, p, x, y, r) in enumerate(units)
        for hp in [{"Resource": 1, "Base": 10, "Worker": 1, "Light": 4, "Heavy": 8, "Ranged": 1}[t]]
    ]
    terrain = "".join("1" if c in walls else "0" for c in range(64))
    path.write_text(_MAP.format(terrain=terrain, units="\n".join(rows)))
    return str(path)


NO_ENEMY = [("Resource", -1, 0, 0, 20), ("Base", 0, 2, 1, 0), ("Worker", 0, 1, 1, 0)]
NO_BASE = [("Resource", -1, 0, 0, 20), ("Resource", -1, 7, 7, 20), ("Worker", 0, 1, 1, 0), ("Worker", 0, 2, 1, 0)]
NO_BASE += [("Base", 1, 5, 6, 0), ("Worker", 1, 6, 6, 0)]


@pytest.mark.parametrize(
    "map_name,opponent,partial",
    [
        ("8x8/melee8x8Mixed4.xml", "WorkerRush", False),  # no base, no resources, no money: all-out attack
        ("16x16/basesWorkers16x16noResources.xml", "LightRush", False),  # no resources
        ("NoWhereToRun9x8.xml", "HeavyRush", False),  # walls between the bases
        ("letMeOut.xml", "WorkerRush", False),  # walled in
        ("16x16/basesWorkers16x16.xml", "LightRush", True),  # no enemy in sight for hundreds of cycles
    ],
)
def test_plays_odd_maps_to_the_end_in_both_seats(map_name, opponent, partial):
    for seat in (0, 1):
        bots = [CoacAI(), make_policy(opponent)]
        if seat:
            bots.reverse()
        r = play_match(map_name, *bots, max_cycles=800, partial=partial, seed=1)
        assert r.fault == "" and r.players[seat].decisions == r.cycles


def test_no_enemy_and_no_base_maps(tmp_path):
    # the enemy has no unit: the game is over after one cycle, and the bot still trains (Java raises there)
    r = play_match(_odd_map(tmp_path / "noenemy.xml", NO_ENEMY), CoacAI(), make_policy("Idle"))
    assert (r.winner, r.cycles, r.fault) == (0, 1, "") and r.players[0].produced == 0
    gs = load_map(_odd_map(tmp_path / "noenemy.xml", NO_ENEMY)).new_game()
    bot = CoacAI()
    bot.reset(0, View(gs, 0))
    acts = dict(bot.act(View(gs, 0)))
    assert str(acts[1]) == "produce(up,Worker)"  # the first free cell in the order up, down, left, right
    # no base: nobody harvests, the workers fight
    r = play_match(_odd_map(tmp_path / "nobase.xml", NO_BASE), CoacAI(), make_policy("WorkerRush"))
    assert r.fault == "" and r.players[0].harvested == 0 and (r.winner, r.cycles) == (1, 115)
    # walls all round the worker: no path, no move in any direction; it waits a cycle at a time
    walled = [("Worker", 0, 4, 4, 0), ("Worker", 1, 7, 7, 0)]
    bot = CountingDraws()
    r = play_match(
        _odd_map(tmp_path / "walled.xml", walled, walls=(28, 35, 37, 44)), bot, make_policy("Idle"), max_cycles=300
    )
    assert r.fault == "" and r.reason == "time_limit" and len(bot.draws) == 300


def test_agrees_with_the_java_bot_beyond_the_golden_games(java, tmp_path):
    """Two more games in which nothing random happens: the jar's traces, line for line; and the jar's failure."""
    for map_path, seat, opponent, java_opponent in [
        (str(java.ROOT / "maps" / "8x8" / "melee8x8Mixed4.xml"), 1, "WorkerRush", "ai.abstraction.WorkerRush"),
        (_odd_map(tmp_path / "nobase.xml", NO_BASE), 0, "WorkerRush", "ai.abstraction.WorkerRush"),
    ]:
        names = ["ai.coac.CoacAI", java_opponent]
        bots = [CountingDraws(), make_policy(opponent)]
        if seat:
            names.reverse()
            bots.reverse()
        java.run_games(map_path, *names, max_cycles=3000, trace=tmp_path / "java.jsonl", timeout=120)
        r = play_match(map_path, *bots, trace=str(tmp_path / "ours.jsonl"))
        assert first_difference(_lines(tmp_path / "java.jsonl"), _lines(tmp_path / "ours.jsonl")) is None
        assert bots[seat].draws == [] and r.fault == ""
    # NoWhereToRun9x8: walls and resources cut the bases apart, so CoacAI trains ranged units (from cycle 390);
    # the jar's game is ours up to our first random draw (cycle 465)
    map_path = str(java.ROOT / "maps" / "NoWhereToRun9x8.xml")
    java.run_games(map_path, "ai.coac.CoacAI", "ai.abstraction.LightRush", trace=tmp_path / "java.jsonl", timeout=120)
    coac = CountingDraws()
    play_match(map_path, coac, make_policy("LightRush"), trace=str(tmp_path / "ours.jsonl"))
    theirs = _lines(tmp_path / "java.jsonl")
    t = coac.draws[0][0]
    assert coac.was_separated and t == 465
    issued = next(k for k, rec in enumerate(theirs) if rec.get("t") == t and rec.get("issue_player") == 0)
    assert any(u[1] == "Ranged" for u in theirs[issued - 1]["units"])
    i = first_difference(theirs, _lines(tmp_path / "ours.jsonl"))
    assert i is None or i >= issued
    # with no enemy unit the jar fails at its first decision (NullPointerException in train); ours plays on
    with pytest.raises(subprocess.CalledProcessError) as failed:
        java.run_games(
            _odd_map(tmp_path / "noenemy.xml", NO_ENEMY), "ai.coac.CoacAI", "ai.abstraction.WorkerRush", timeout=120
        )
    assert "NullPointerException" in failed.value.stderr and "CoacAI.train" in failed.value.stderr


def test_benchmark_digests_agree_with_the_java_harness(java):
    """benchmarks/coac.py tells games apart by a digest of every state; Java's harness computes the same one."""
    from benchmarks import coac as bench

    harness = bench.Harness("CoacGames")
    try:
        (theirs,) = bench.play_java(harness, "16x16/basesWorkers16x16.xml", 0, "HeavyRush", 1, 4000)
    finally:
        harness.close()
    ours = bench.play_ours("16x16/basesWorkers16x16.xml", 0, "HeavyRush", 0, 4000)
    assert ours["draws"] == 0 and ours["fault"] == ""
    assert (
        (theirs["outcome"], theirs["cycles"], theirs["crc"])
        == (ours["outcome"], ours["cycles"], ours["crc"])
        == ("W", 1130, ours["crc"])
    )
    assert 0 < ours["mean_ms"] <= ours["max_ms"] and theirs["max_ms"] > 0


def test_one_instance_plays_game_after_game_and_clones_play_alike():
    bot = CoacAI(seed=7)
    first = _digest_with(bot)
    assert _digest_with(bot) == first  # reset() starts every game afresh
    assert _digest_with(bot.clone()) == first
    # the map switch is decided per game: a 16x16A game after an 8x8 one uses the 16x16A barracks rule
    play_match("16x16/basesWorkers16x16A.xml", bot, make_policy("LightRush"), max_cycles=10)
    assert bot.map_16x16a is True
    play_match("8x8/basesWorkers8x8.xml", bot, make_policy("LightRush"), max_cycles=10)
    assert bot.map_16x16a is False


def _digest_with(bot: CoacAI) -> tuple:
    acc = [0]

    def on_cycle(gs):
        acc[0] = zlib.crc32(repr([(u.id, u.x, u.y, u.hp) for u in gs.units]).encode(), acc[0])

    r = play_match("8x8/basesWorkers8x8.xml", bot, make_policy("WorkerRush"), on_cycle=on_cycle)
    return r.winner, r.cycles, acc[0]
