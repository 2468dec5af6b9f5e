"""The game loop: results, faults recorded against the faulty player, and a read-only view."""

import json
import time

import pytest

from beclone.engine.actions import UnitAction, move, wait
from beclone.engine.maps import load_map
from beclone.engine.trace import replay
from beclone.engine.view import View
from beclone.match import play_match
from beclone.policy import make_policy

MAP8 = "8x8/basesWorkers8x8.xml"


class Scripted:
    """A duck-typed policy (no base class) whose act is given."""

    def __init__(self, fn):
        self.fn = fn

    def reset(self, player, view):
        self.player = player

    def act(self, view):
        return self.fn(view)


def idle_waits(view):
    return [(u.id, wait(10)) for u in view.my_units() if view.is_idle(u)]


def test_result_fields_for_a_finished_game():
    r = play_match(MAP8, make_policy("WorkerRush"), make_policy("Idle"))
    assert (r.winner, r.cycles, r.reason, r.fault_player) == (0, 185, "elimination", -1)
    assert r.map.endswith("basesWorkers8x8.xml") and r.seed == 0
    p0, p1 = r.players
    assert p0.name == "WorkerRush" and p1.name in ("Idle", "PassiveAI")
    assert p0.produced == sum(p0.produced_by_type.values()) > 0 and p1.lost == 2 and p0.killed == 2
    assert 0 < p0.decisions <= r.cycles
    assert r.to_dict()["players"][0]["name"] == "WorkerRush"


def test_time_limit_is_a_draw():
    r = play_match(MAP8, make_policy("Idle"), make_policy("Idle"), max_cycles=200)
    assert (r.winner, r.cycles, r.reason) == (-1, 200, "time_limit")
    # both passive: the loop skips cycles where nobody is idle
    assert r.players[0].decisions < 200


def test_a_policy_that_raises_loses_with_a_crash():
    def boom(view):
        if view.time >= 30:
            raise RuntimeError("kaput")
        return idle_waits(view)

    r = play_match(MAP8, make_policy("WorkerRush"), Scripted(boom))
    assert (r.winner, r.reason, r.fault_player) == (0, "crash", 1)
    assert "kaput" in r.fault and "t=30" in r.fault


def test_a_policy_whose_reset_raises_loses():
    class BadReset(Scripted):
        def reset(self, player, view):
            raise ValueError("no")

    r = play_match(MAP8, BadReset(idle_waits), make_policy("Idle"))
    assert (r.winner, r.reason, r.fault_player) == (1, "crash", 0)


@pytest.mark.parametrize(
    "garbage",
    [42, "wait", [(1, 2, 3)], [("8", wait(1))], [(8, "move(left)")], [(True, wait(1))], {8: wait(1)}],
)
def test_garbage_returns_are_an_invalid_fault(garbage):
    r = play_match(MAP8, Scripted(lambda v: garbage), make_policy("WorkerRush"))
    assert (r.winner, r.reason, r.fault_player) == (1, "invalid", 0)
    assert "expected" in r.fault


def test_commanding_the_other_players_units():
    foreign = Scripted(lambda v: [(9, move(0))])  # unit 9 is player 1's worker
    r = play_match(MAP8, foreign, make_policy("Idle"))
    assert (r.winner, r.reason, r.fault_player) == (1, "invalid", 0) and "belongs to player 1" in r.fault
    # without strict checking the order is ignored and counted
    r = play_match(
        MAP8, Scripted(lambda v: [(9, move(0))] + idle_waits(v)), make_policy("Idle"), strict=False, max_cycles=50
    )
    assert r.reason == "time_limit" and r.players[0].invalid > 0 and r.players[1].lost == 0


def test_illegal_actions_are_counted_not_faults():
    r = play_match(
        MAP8,
        Scripted(lambda v: [(u.id, move(0)) for u in v.my_units() if v.is_idle(u)]),
        make_policy("Idle"),
        max_cycles=60,
    )
    assert r.reason == "time_limit" and r.players[0].illegal > 0


def test_a_slow_policy_times_out():
    def slow(view):
        if view.time == 5:
            time.sleep(0.06)
        return idle_waits(view)

    r = play_match(MAP8, Scripted(slow), make_policy("Idle"), time_budget=0.01)
    assert (r.winner, r.reason, r.fault_player) == (1, "timeout", 0)
    assert "budget 10 ms" in r.fault


def test_a_policy_cannot_change_the_game_except_through_actions():
    seen = {}

    def meddle(view):
        u = view.my_units()[0]
        seen["units_type"] = type(view.units)
        for attr in ("hp", "x", "resources", "player", "type"):
            with pytest.raises(AttributeError):
                setattr(u, attr, 99)
        with pytest.raises(TypeError):
            view.units[0] = None
        u.hp = 100  # this raises inside act, and the game records a crash
        return []

    r = play_match(MAP8, Scripted(meddle), make_policy("Idle"))
    assert (r.reason, r.fault_player) == ("crash", 0) and "AttributeError" in r.fault
    assert seen["units_type"] is tuple


def test_the_view_has_no_mutating_methods():
    gs = load_map(MAP8).new_game()
    view = View(gs, 0)
    public = {n for n in dir(view) if not n.startswith("_")}
    for name in ("issue", "cycle", "remove_unit", "clone", "res", "pending", "rng", "units_list"):
        assert name not in public
    assert isinstance(view.terrain, bytes) and isinstance(view.resources, tuple)
    before = (gs.time, list(gs.res), [(u.id, u.x, u.y, u.hp) for u in gs.units])
    for u in view.units:
        view.legal_actions(u)
        view.free(u.x, u.y)
        view.action_of(u)
    assert before == (gs.time, list(gs.res), [(u.id, u.x, u.y, u.hp) for u in gs.units])


def test_trace_of_a_bot_game_replays(tmp_path):
    out = tmp_path / "g.jsonl.gz"
    r = play_match(MAP8, make_policy("LightRush"), make_policy("RandomBiased"), seed=2, trace=str(out))
    res = replay(out, load_map(MAP8).new_game(seed=2))
    assert res.identical, res.message
    assert res.cycles == r.cycles


def test_unit_actions_for_dead_units_are_ignored():
    calls = []

    def stale(view):
        calls.append(view.time)
        return [(12345, wait(1))] + idle_waits(view)

    r = play_match(MAP8, Scripted(stale), make_policy("Idle"), max_cycles=30)
    assert r.reason == "time_limit" and r.players[0].invalid > 0
    assert isinstance(UnitAction(0, 1), tuple)


class Nothing:
    """A policy that never commands anything (the seat a learner leaves empty)."""

    def reset(self, player, view):
        pass

    def act(self, view):
        return []


def _streams(monkeypatch):
    """Capture, per game, every command stream that enters a game through the loop's one door."""
    from beclone.match import Match

    streams: dict[int, list] = {}
    real = Match.record

    def record(self, seat, commands):
        streams.setdefault(id(self), []).append((self.gs.time, seat, tuple(commands)))
        real(self, seat, commands)

    monkeypatch.setattr(Match, "record", record)
    return streams


def _first(streams: dict) -> list:
    return next(iter(streams.values()))


@pytest.mark.parametrize("seed", [3, 4])
def test_the_same_seed_plays_the_same_game_through_every_face(monkeypatch, tmp_path, capsys, seed):
    """``beclone play`` (its command line and play_match), parallel_env with a built-in opponent, VecEnv and a
    demonstration recording play the seeded random bot's game command for command, and end in the same state."""
    import numpy as np

    import beclone.env as benv
    from beclone.learn.demos import DemoConfig, record

    cycles = 250
    streams = _streams(monkeypatch)
    r = play_match(MAP8, make_policy("RandomBiased"), Nothing(), seed=seed, max_cycles=cycles)
    played = _first(streams)
    assert sum(len(c) for _, s, c in played if s == 0) > 20  # the bot really plays
    finals = {"play": (r.cycles, r.players[0].harvested, r.players[0].produced, r.players[0].illegal)}

    # the command line, ``beclone play --seed``, is that very game
    from beclone.cli import main

    streams.clear()
    args = ["play", MAP8, "--p0", "RandomBiased", "--p1", "tests.test_match:Nothing", "--seed", str(seed)]
    assert main([*args, "--max-cycles", str(cycles), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["digest"] == r.digest
    assert _first(streams) == played

    streams.clear()
    env = benv.parallel_env(map=MAP8, representation="gridnet", opponent="RandomBiased", opponent_seat=0)
    env.max_cycles = cycles
    env.reset(seed=seed)
    while env.agents:
        env.step({})
    assert _first(streams) == played
    assert env.match.digest() == r.digest  # the same game, the same digest, whichever face played it
    st = env.gs.stats[0]
    finals["parallel_env"] = (env.gs.time, st.harvested, st.produced, st.illegal)

    streams.clear()
    venv = benv.VecEnv(
        MAP8, num_envs=1, representation="gridnet", opponent="RandomBiased", learner_seat=1, max_cycles=cycles
    )
    venv.reset(seed=seed)
    zeros = np.zeros((1, len(venv.action_nvec)), dtype=np.int64)  # every cell "none": no command
    gs = venv.game_states()[0]
    for _ in range(cycles):
        venv.step(zeros)
    assert _first(streams) == played
    finals["VecEnv"] = (gs.time, gs.stats[0].harvested, gs.stats[0].produced, gs.stats[0].illegal)

    streams.clear()
    record(
        DemoConfig(
            out=str(tmp_path / "demos"),
            experts=("RandomBiased",),
            opponents=("tests.test_match:Nothing",),
            games=1,
            seed=seed,
            maps=(MAP8,),
            max_cycles=cycles,
        )
    )
    assert _first(streams) == played
    assert len(set(finals.values())) == 1, finals
    streams.clear()
    play_match(MAP8, make_policy("RandomBiased"), Nothing(), seed=seed + 100, max_cycles=cycles)
    assert _first(streams) != played  # another seed, another game


def test_per_player_seeds_follow_one_rule():
    from beclone.match import Match, player_seed

    m = Match(MAP8, (Nothing(), Nothing()), seed=11)
    assert [v.seed for v in m.views] == [player_seed(11, 0), player_seed(11, 1)] == [23, 24]


def test_the_digest_names_the_game_not_the_seed():
    """Deterministic bots play one game whatever the seed; a seeded random bot plays one per seed."""
    rush = {play_match(MAP8, make_policy("WorkerRush"), make_policy("LightRush"), seed=s).digest for s in (0, 1, 2)}
    assert len(rush) == 1 and len(next(iter(rush))) == 32
    swapped = play_match(MAP8, make_policy("LightRush"), make_policy("WorkerRush")).digest
    assert swapped not in rush  # the seats swapped: another game
    rnd = {play_match(MAP8, make_policy("Random"), make_policy("Idle"), seed=s, max_cycles=300).digest for s in (0, 1)}
    assert len(rnd) == 2


def test_the_digest_does_not_depend_on_when_recorded_commands_are_hashed(monkeypatch):
    """Commands are folded into the hash in bulk: folding after every record (one update each), every few
    records or only when the digest is read hashes the same bytes; a digest read midway changes nothing."""
    import beclone.match as match_module
    from beclone.match import Match

    def digests(every: int) -> tuple[str, str]:
        monkeypatch.setattr(match_module, "_FOLD_EVERY", every)
        m = Match(MAP8, (make_policy("Random"), make_policy("Random")), seed=5, max_cycles=400)
        while m.gs.time < 120:
            m.cycle_step()
        midway = m.digest()
        return midway, m.play().digest

    eager, every_7, at_the_end = digests(1), digests(7), digests(10**9)
    assert eager == every_7 == at_the_end
    assert eager[0] != eager[1]


def test_the_digest_does_not_depend_on_skipping_quiet_cycles(tmp_path):
    """Skipped cycles (nobody idle) add nothing, so a watched game (no skipping) has the same digest."""
    a = play_match(MAP8, make_policy("WorkerRush"), make_policy("WorkerDefense"), max_cycles=800)
    b = play_match(
        MAP8, make_policy("WorkerRush"), make_policy("WorkerDefense"), max_cycles=800, on_cycle=lambda gs: None
    )
    c = play_match(
        MAP8, make_policy("WorkerRush"), make_policy("WorkerDefense"), max_cycles=800, trace=str(tmp_path / "t.jsonl")
    )
    assert a.digest == b.digest == c.digest
    shorter = play_match(MAP8, make_policy("WorkerRush"), make_policy("WorkerDefense"), max_cycles=700)
    assert shorter.digest != a.digest  # the same moves cut at another cycle: another game


def test_a_faulty_game_has_a_digest_of_its_own():
    def boom(view):
        raise RuntimeError("x")

    crash = play_match(MAP8, Scripted(boom), make_policy("Idle"))
    assert crash.reason == "crash" and crash.digest
    assert crash.digest != play_match(MAP8, make_policy("Idle"), make_policy("Idle"), max_cycles=1).digest


class Counting:
    """Idle, and notes the first cycle it was asked at."""

    acts_only_when_idle = True

    def reset(self, player, view):
        self.first = None

    def act(self, view):
        if self.first is None:
            self.first = view.time
        return []


def test_a_random_opening_gives_deterministic_players_a_game_per_seed(tmp_path):
    def game(seed, opening, **kw):
        return play_match(
            MAP8, make_policy("WorkerRush"), make_policy("LightRush"), seed=seed, opening=opening, max_cycles=600, **kw
        )

    assert len({game(s, 0).digest for s in range(3)}) == 1
    opened = [game(s, 30) for s in range(4)]
    assert len({r.digest for r in opened}) == 4  # each seed opens its own game
    assert game(0, 0).digest not in {r.digest for r in opened}  # and none starts where unopened games start
    assert game(2, 30).digest == opened[2].digest  # the same seed, the same opening
    assert game(2, 30, on_cycle=lambda gs: None).digest == opened[2].digest  # skipping stays exact
    seen = Counting(), Counting()
    play_match(MAP8, seen[0], seen[1], opening=25, max_cycles=100)
    assert seen[0].first >= 25 and seen[1].first >= 25  # the policies are asked only after the opening
    with pytest.raises(ValueError, match="opening"):
        play_match(MAP8, make_policy("Idle"), make_policy("Idle"), opening=-1)
