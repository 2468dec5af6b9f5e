"""The policy registry: names, module and file specs, keyword arguments, clear errors."""

import random

import pytest

import agents
from agents.rush import LightRush, WorkerRush
from beclone.engine.maps import load_map
from beclone.engine.view import View
from beclone.errors import BecloneError
from beclone.match import play_match
from beclone.policy import Policy, PolicyError, check_policy, clone_policy, make_policy, register, registered, resolve

BUILTIN = [
    "WorkerRush",
    "WorkerRushPlusPlus",
    "WorkerDefense",
    "LightRush",
    "LightDefense",
    "HeavyRush",
    "HeavyDefense",
    "RangedRush",
    "RangedDefense",
    "Idle",
    "Passive",
    "PassiveAI",
    "Random",
    "RandomBiased",
    "ExampleBot",
]


def test_builtin_names_are_registered_and_instantiate():
    names = registered()
    for name in BUILTIN:
        assert name in names
        p = make_policy(name)
        check_policy(p, name)
    assert resolve("Idle") is resolve("PassiveAI") is resolve("Passive")
    assert type(make_policy("Random")).__name__ == "RandomAI"


def test_module_spec_and_keyword_arguments():
    p = make_policy("agents.rush:LightRush", pathfinding="bfs")
    assert isinstance(p, LightRush) and p.pathfinding == "bfs"
    r = make_policy("RandomBiased", seed=5)
    assert r.seed == 5


def test_file_spec_loads_a_class_from_a_python_file(tmp_path):
    bot = tmp_path / "my_bot.py"
    bot.write_text(
        "from beclone.engine.actions import wait\n"
        "class MyBot:\n"
        "    def __init__(self, n=10):\n"
        "        self.n = n\n"
        "    def reset(self, player, view):\n"
        "        self.player = player\n"
        "    def act(self, view):\n"
        "        return [(u.id, wait(self.n)) for u in view.my_units() if view.is_idle(u)]\n"
    )
    p = make_policy(f"{bot}:MyBot", n=7)
    assert p.n == 7
    r = play_match("8x8/basesWorkers8x8.xml", p, make_policy("WorkerRush"))
    assert r.winner == 1 and r.fault == ""


def test_example_bot_file_can_be_copied_and_loaded(tmp_path):
    src = __import__("pathlib").Path(agents.__file__).with_name("example_bot.py")
    copy = tmp_path / "copied.py"
    copy.write_text(src.read_text())
    p = make_policy(f"{copy}:ExampleBot")
    r = play_match("8x8/basesWorkers8x8.xml", p, make_policy("Idle"))
    assert r.winner == 0 and r.players[0].returned > 0 and r.players[0].produced > 0


@pytest.mark.parametrize(
    "spec,needle",
    [
        ("NoSuchBot", "known names: "),
        ("__import__('os').system('true')", "unknown policy"),
        ("no_such_module_xyz:Bot", "cannot import module"),
        ("agents.rush:NoSuchClass", "has no attribute"),
        ("missing/file.py:Bot", "no such file"),
        ("", "non-empty"),
    ],
)
def test_bad_specs_get_one_clear_error(spec, needle):
    with pytest.raises(PolicyError, match=needle.replace("(", r"\(")) as e:
        make_policy(spec)
    assert isinstance(e.value, BecloneError)
    if needle == "known names: ":
        for name in ("WorkerRush", "LightRush", "Idle", "RandomBiased"):
            assert name in str(e.value)


def test_file_that_fails_to_import_and_class_that_is_not_a_policy(tmp_path):
    broken = tmp_path / "broken.py"
    broken.write_text("raise RuntimeError('boom')\n")
    with pytest.raises(PolicyError, match="failed to import.*boom"):
        make_policy(f"{broken}:Bot")
    notpolicy = tmp_path / "notpolicy.py"
    notpolicy.write_text("class Bot:\n    def reset(self, player, view):\n        pass\n")
    with pytest.raises(PolicyError, match="lacks act"):
        make_policy(f"{notpolicy}:Bot")
    with pytest.raises(PolicyError, match="bad arguments"):
        make_policy("WorkerRush", speed=3)


def test_register_a_class_under_a_new_name():
    register("TestOnlyRush", WorkerRush)
    assert "TestOnlyRush" in registered()
    assert isinstance(make_policy("TestOnlyRush"), WorkerRush)


def test_reset_reseeds_from_the_view_or_the_seed_argument():
    gs = load_map("8x8/basesWorkers8x8.xml").new_game()
    a, b = Policy(), Policy(seed=42)
    a.reset(1, View(gs, 1, seed=9))
    assert a.player == 1 and a.rng.random() == random.Random(9).random()
    b.reset(0, View(gs, 0, seed=9))
    assert b.rng.random() == random.Random(42).random()


def test_clone_gives_an_independent_copy():
    p = make_policy("WorkerRush")
    play_match("8x8/basesWorkers8x8.xml", p, make_policy("Idle"))
    c = clone_policy(p)
    assert c is not p and type(c) is type(p) and c.orders is not p.orders
    assert play_match("8x8/basesWorkers8x8.xml", c, make_policy("Idle")).cycles == 185
