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


def test_a_spec_carries_its_own_keyword_arguments():
    from beclone.policy import split_spec

    assert split_spec("NaiveMCTS(iterations=20, time_budget=0)") == ("NaiveMCTS", {"iterations": 20, "time_budget": 0})
    assert split_spec("WorkerRush") == ("WorkerRush", {})
    assert split_spec("agents.rush:WorkerRush(seed=3)") == ("agents.rush:WorkerRush", {"seed": 3})
    assert split_spec("checkpoint:runs/x(1).pt") == ("checkpoint:runs/x(1).pt", {})  # a prefix's rest is its own
    for bad in ("NaiveMCTS(20)", "NaiveMCTS(iterations=n)", "NaiveMCTS(iterations=)"):
        with pytest.raises(PolicyError, match="keywords with literal values"):
            split_spec(bad)
    p = make_policy("agents.rush:WorkerRush(seed=3)")
    assert isinstance(p, WorkerRush) and p.seed == 3 and resolve("WorkerRush(seed=3)") is WorkerRush
    assert make_policy("RandomBiased(seed=5)").seed == 5
    with pytest.raises(PolicyError, match="'seed' is given both in the spec and as a keyword"):
        make_policy("WorkerRush(seed=3)", seed=4)
    with pytest.raises(PolicyError, match="bad arguments"):
        make_policy("WorkerRush(bogus=1)")
    # the same game whichever way the arguments come
    a = play_match("8x8/basesWorkers8x8.xml", make_policy("Random(seed=5)"), make_policy("WorkerRush"), max_cycles=200)
    b = play_match("8x8/basesWorkers8x8.xml", make_policy("Random", seed=5), make_policy("WorkerRush"), max_cycles=200)
    assert (a.winner, a.cycles, a.reason) == (b.winner, b.cycles, b.reason)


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
    # a file's class takes its arguments in the spec too, with a list among them
    assert make_policy(f"{bot}:MyBot(n=[3, 4])").n == [3, 4]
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
        ("__import__('os').system('true')", "keywords with literal values"),  # read, never run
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


def test_the_registry_itself_names_no_policy_module():
    import ast
    from pathlib import Path

    import beclone.policy as registry

    tree = ast.parse(Path(registry.__file__).read_text())
    docstrings = {
        id(node.body[0].value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Module | ast.FunctionDef | ast.ClassDef)
        and node.body
        and isinstance(node.body[0], ast.Expr)
        and isinstance(node.body[0].value, ast.Constant)
    }
    names = [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
    names += [n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    names += [
        n.value
        for n in ast.walk(tree)
        if isinstance(n, ast.Constant) and isinstance(n.value, str) and id(n) not in docstrings
    ]
    for banned in ("agents", "beclone.learn", "beclone.socket", "beclone.trained"):
        assert not [s for s in names if banned in s], banned


def test_pyproject_entry_points_bring_the_builtin_bots_and_the_prefixes():
    from beclone.policy import spec_prefixes

    assert set(agents.BUILTIN) <= set(registered())
    prefixes = spec_prefixes()
    assert prefixes["checkpoint"].value == "beclone.learn.policy:CheckpointPolicy"
    assert prefixes["socket"].value == "beclone.socket.client:SocketPolicy"
    with pytest.raises(PolicyError, match="checkpoint:\\.\\.\\., socket:\\.\\.\\."):
        make_policy("NoSuchBot")


PLUGIN = """
from beclone.engine.actions import wait
from beclone.policy import Policy


class PlugBot(Policy):
    '''A bot another distribution brings.'''

    def act(self, view):
        return [(u.id, wait(5)) for u in view.my_units() if view.is_idle(u)]


class Echo(PlugBot):
    def __init__(self, text, seed=None):
        super().__init__(seed)
        self.text = text


CATALOGUE = {"PlugAlias": "myplug:PlugBot"}
"""


def _distribution(root, name, entry_points, module=""):
    info = root / f"{name}-1.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text(entry_points)
    if module:
        (root / f"{name}.py").write_text(module)


def _run_with(root, code):
    import os
    import subprocess
    import sys

    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(root), *sys.path[1:]])}
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, cwd=root)


def test_another_distribution_adds_names_and_spec_prefixes_by_entry_points(tmp_path):
    _distribution(
        tmp_path,
        "myplug",
        "[beclone.policies]\nPlugBot = myplug:PlugBot\nplugs = myplug:CATALOGUE\n"
        "[beclone.spec_prefixes]\necho = myplug:Echo\n",
        PLUGIN,
    )
    code = (
        "from beclone.policy import make_policy, registered, PolicyError\n"
        "from beclone.match import play_match\n"
        "names = registered()\n"
        "assert {'PlugBot', 'PlugAlias', 'WorkerRush', 'Idle'} <= set(names), names\n"
        "assert 'plugs' not in names\n"
        "assert make_policy('echo:hello there').text == 'hello there'\n"
        "assert type(make_policy('PlugAlias')).__name__ == 'PlugBot'\n"
        "r = play_match('8x8/basesWorkers8x8.xml', make_policy('WorkerRush'), make_policy('PlugBot'))\n"
        "assert r.winner == 0, r\n"
        "try:\n    make_policy('checkpoint:no/such.pt')\nexcept PolicyError as e:\n    print(e)\n"
    )
    done = _run_with(tmp_path, code)
    assert done.returncode == 0, done.stderr
    assert "no such file" in done.stdout


def test_a_plugin_that_does_not_load_hides_only_its_own_names(tmp_path):
    _distribution(tmp_path, "brokenplug", "[beclone.policies]\nGone = no_such_module_xyz:Bot\n")
    code = (
        "from beclone.policy import make_policy, plugin_errors, PolicyError\n"
        "assert type(make_policy('WorkerRush')).__name__ == 'WorkerRush'\n"
        "print(plugin_errors())\n"
        "try:\n    make_policy('GoneBot')\nexcept PolicyError as e:\n    print('ERR', e)\n"
    )
    done = _run_with(tmp_path, code)
    assert done.returncode == 0, done.stderr
    errors, err = done.stdout.strip().splitlines()
    assert "entry point 'Gone' of group 'beclone.policies'" in errors and "of distribution 'brokenplug'" in errors
    assert "no_such_module_xyz" in errors
    # the unknown name's error says which plugin could not be searched
    assert err.startswith("ERR unknown policy 'GoneBot'") and "not searched, as they failed" in err
    assert "no_such_module_xyz" in err
    # `beclone bots` lists the built-in bots and names the broken plugin on stderr
    done = _run_with(tmp_path, "import sys\nfrom beclone.cli import main\nsys.exit(main(['bots']))\n")
    assert done.returncode == 0, done.stderr
    assert "WorkerRush" in done.stdout and "brokenplug" in done.stderr and "failed to load" in done.stderr


def test_spec_prefixes_are_found_once_per_process(monkeypatch):
    import beclone.policy as bp

    calls = []
    real = bp.entry_points

    def counting(group):
        calls.append(group)
        return real(group)

    monkeypatch.setattr(bp, "_PREFIXES", None)
    monkeypatch.setattr(bp, "entry_points", counting)
    for _ in range(3):
        assert type(bp.make_policy("agents.rush:WorkerRush")).__name__ == "WorkerRush"
    assert calls.count(bp.PREFIXES_GROUP) == 1
    assert "checkpoint" in bp.spec_prefixes()
    bp.spec_prefixes().clear()  # a copy: the cache cannot be emptied from outside
    assert "checkpoint" in bp.spec_prefixes()
