"""The representation protocol: one factory, a user's own layout plugged in like a bot, the base's plain
runner methods giving the same games as the built-in fast ones, and an env package without import cycles."""

import ast
from pathlib import Path

import numpy as np
import pytest

import beclone.env as benv
from beclone.env.global_repr import GlobalRepresentation
from beclone.env.gridnet import GridnetRepresentation
from beclone.env.representations import (
    MEMBERS,
    BaseRepresentation,
    Representation,
    RepresentationError,
    make_representation,
)
from beclone.env.sampling import sample_masked
from beclone.env.vector import VecEnv

MAP8 = "8x8/basesWorkers8x8.xml"


class PlainGlobal(GlobalRepresentation):
    """The global layout with the base class's plain runner methods (each row afresh, decode_counted)."""

    name = "plain-global"
    write_masks = BaseRepresentation.write_masks
    read_actions = BaseRepresentation.read_actions
    read_action = BaseRepresentation.read_action
    decode_prepared = BaseRepresentation.decode_prepared


class PlainGridnet(GridnetRepresentation):
    name = "plain-gridnet"
    write_masks = BaseRepresentation.write_masks
    read_actions = BaseRepresentation.read_actions
    read_action = BaseRepresentation.read_action
    decode_prepared = BaseRepresentation.decode_prepared


USER_FILE = """
from beclone.env.global_repr import GlobalRepresentation


class FewClasses(GlobalRepresentation):
    name = "few-classes"

    def __init__(self, width, height, **options):
        options.setdefault("n_classes", 4)
        super().__init__(width, height, **options)
"""


def test_every_builtin_has_the_protocol_and_one_factory_builds_them():
    for name, cls in (("global", GlobalRepresentation), ("gridnet", GridnetRepresentation)):
        rep = make_representation(name, 8, 8)
        assert type(rep) is cls and isinstance(rep, Representation) and isinstance(rep, BaseRepresentation)
        assert all(getattr(rep, m, None) is not None for m in MEMBERS)
        assert benv.representation(name, 8, 8).describe() == rep.describe()
    assert make_representation("gridnet", 4, 4).per_cell and not make_representation("global", 4, 4).per_cell
    spec = make_representation("beclone.env.gridnet:GridnetRepresentation", 4, 4, rotate=True)
    assert isinstance(spec, GridnetRepresentation) and spec.rotate


def test_a_users_representation_plugs_in_like_a_bot(tmp_path):
    f = tmp_path / "my_layout.py"
    f.write_text(USER_FILE)
    rep = make_representation(f"{f}:FewClasses", 8, 8)
    assert rep.name == "few-classes" and rep.observation_shape == (8, 8, 20)
    env = benv.parallel_env(map=MAP8, representation=f"{f}:FewClasses")
    obs, _ = env.reset(seed=0)
    assert obs["player_0"]["observation"].shape == (8, 8, 20)
    venv = VecEnv(MAP8, num_envs=2, representation=PlainGlobal, opponent=None)  # a class
    assert venv.representation.name == "plain-global"
    given = PlainGlobal(8, 8, full_actions=True)
    venv = VecEnv(MAP8, num_envs=1, representation=given, opponent=None)  # an object, used as it is
    assert venv.representation is given
    with pytest.raises(RepresentationError, match="options"):
        VecEnv(MAP8, num_envs=1, representation=given, repr_options={"rotate": True})
    with pytest.raises(RepresentationError, match="built for 8x8"):
        VecEnv("4x4/basesWorkers4x4.xml", num_envs=1, representation=given)


def test_bad_specs_and_objects_get_one_clear_error(tmp_path):
    with pytest.raises(RepresentationError, match="must be one of"):
        make_representation("sparse", 4, 4)
    with pytest.raises(RepresentationError, match="must be one of"):
        make_representation("checkpoint:x.pt", 4, 4)
    with pytest.raises(RepresentationError, match="^representation .*cannot import module"):
        make_representation("no_such_module_here:Layout", 4, 4)
    with pytest.raises(RepresentationError, match="no such file"):
        make_representation(str(tmp_path / "missing.py") + ":Layout", 4, 4)
    with pytest.raises(RepresentationError, match="bad options"):
        make_representation("gridnet", 4, 4, colours=3)
    with pytest.raises(RepresentationError, match="lacks .*decode_prepared"):
        make_representation(object(), 4, 4)


@pytest.mark.parametrize("fast,plain", [("global", PlainGlobal), ("gridnet", PlainGridnet)])
@pytest.mark.parametrize("opponent", [None, "WorkerRush"])
def test_the_base_runner_methods_give_the_same_games_as_the_fast_ones(fast, plain, opponent):
    runs = []
    for rep in (fast, plain):
        v = VecEnv(MAP8, num_envs=2, representation=rep, opponent=opponent, max_cycles=120)
        rng = np.random.default_rng(4)
        obs, masks = v.reset(seed=4)
        trace = [obs.tobytes(), masks.tobytes()]
        for _ in range(200):
            obs, masks, r, d, info = v.step(sample_masked(rng, masks, v.action_nvec))
            trace += [obs.tobytes(), masks.tobytes(), r.tobytes(), info["invalid"].tobytes(), len(info["episodes"])]
        runs.append(trace)
    assert runs[0] == runs[1]


def _env_imports() -> dict[str, set[str]]:
    """Each beclone.env module and the beclone.env modules it imports (anywhere in it, lazily too)."""
    root = Path(benv.__file__).parent
    graph = {}
    for f in root.glob("*.py"):
        name = "beclone.env" if f.stem == "__init__" else f"beclone.env.{f.stem}"
        deps = set()
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("beclone.env."):
                deps.add(node.module)
            elif isinstance(node, ast.Import):
                deps |= {a.name for a in node.names if a.name.startswith("beclone.env.")}
        graph[name] = deps - {name}
    return graph


def test_the_env_package_has_no_import_cycles():
    graph = _env_imports()
    assert "beclone.env.parallel" in graph and "beclone.env.vector" in graph
    done: set[str] = set()

    def visit(node: str, path: list[str]) -> None:
        if node in path:
            pytest.fail("import cycle: " + " -> ".join(path[path.index(node) :] + [node]))
        if node in done or node not in graph:
            return
        for dep in sorted(graph[node]):
            visit(dep, path + [node])
        done.add(node)

    for mod in sorted(graph):
        if mod != "beclone.env":  # the package's own lazy re-exports name every module
            visit(mod, [])
    assert "beclone.env.vector" not in graph["beclone.env.parallel"]
    assert "beclone.env.parallel" not in graph["beclone.env.vector"]
