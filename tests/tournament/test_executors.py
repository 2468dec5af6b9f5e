"""Executors: worker processes that survive hung and dying games, backend selection, Ray."""

import sys
import time
import types
from pathlib import Path

import pytest

from beclone.errors import BecloneError
from beclone.tournament.config import ConfigError, parse_config
from beclone.tournament.executors import InProcessExecutor, LocalExecutor, RayExecutor, make_executor
from beclone.tournament.runner import run_tournament
from beclone.tournament.schedule import build_schedule
from tests.tournament.test_runner import by_id

BOTS = Path(__file__).resolve().parent / "bots.py"
MAP8 = "8x8/basesWorkers8x8.xml"


def bot(name: str) -> dict:
    return {"name": name, "spec": f"{BOTS}:{name}"}


def cfg_of(participants, **over):
    raw = {"participants": participants, "maps": [MAP8], "max_cycles": 300}
    raw.update(over)
    return parse_config(raw, "test.toml")


def test_hung_games_are_stopped_and_dead_workers_replaced(tmp_path):
    cfg = cfg_of(
        [bot("Hanger"), bot("Stubborn"), bot("Exiter"), "Idle"], format="gauntlet", gauntlet="Idle", game_timeout_s=1.0
    )
    games = build_schedule(cfg)
    t0 = time.monotonic()
    recs = {(r["p0"], r["p1"]): r for r in LocalExecutor(2, grace_s=0.5).run(games)}
    assert time.monotonic() - t0 < 30
    assert len(recs) == 6
    for (p0, p1), r in recs.items():
        seat = 0 if p0 != "Idle" else 1
        bad = (p0, p1)[seat]
        assert r["fault_player"] == seat and r["winner"] == 1 - seat, r
        assert r["reason"] == {"Hanger": "timeout", "Stubborn": "timeout", "Exiter": "crash"}[bad], r
    assert "killed" in recs[("Stubborn", "Idle")]["fault"]
    assert "stopped" in recs[("Hanger", "Idle")]["fault"]
    assert "exit code 3" in recs[("Exiter", "Idle")]["fault"]
    # games that ended outside the game loop: which game they were is unknown, not made up
    assert all(recs[k]["digest"] is None for k in (("Stubborn", "Idle"), ("Hanger", "Idle"), ("Exiter", "Idle")))


def test_backend_selection():
    assert isinstance(make_executor("local", 0), InProcessExecutor)
    assert isinstance(make_executor("local", 3), LocalExecutor) and make_executor("local", 3).workers == 3
    with pytest.raises(ConfigError, match="--backend"):
        make_executor("slurm")
    with pytest.raises(ConfigError, match="--workers"):
        make_executor("local", -1)


def test_ray_backend_without_ray_says_how_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # makes `import ray` fail
    with pytest.raises(BecloneError, match=r"pip install 'beclone\[ray\]'"):
        make_executor("ray")


class _FakeRef:
    def __init__(self, value):
        self.value = value


def _fake_ray():
    """A stand-in for ray core with the calls RayExecutor makes, running tasks at once."""
    ray = types.ModuleType("ray")
    state = {"init": None}
    ray.is_initialized = lambda: state["init"] is not None
    ray.init = lambda address=None: state.update(init=address or "local")
    ray.cluster_resources = lambda: {"CPU": 2.0}

    def remote(**opts):
        assert opts["num_cpus"] == 1

        def deco(fn):
            return types.SimpleNamespace(remote=lambda *a: _FakeRef(fn(*a)))

        return deco

    ray.remote = remote
    ray.wait = lambda refs, num_returns=1, timeout=None: (refs[:num_returns], refs[num_returns:])
    ray.get = lambda ref: ref.value
    ray.cancel = lambda ref, force=False: None
    ray.state = state
    return ray


def test_ray_backend_plays_the_same_games(monkeypatch, tmp_path):
    fake = _fake_ray()
    monkeypatch.setitem(sys.modules, "ray", fake)
    ex = make_executor("ray", None, "ray://head:10001")
    assert isinstance(ex, RayExecutor)
    cfg = cfg_of(["WorkerRush", "RandomBiased"], max_cycles=300)
    via_ray = run_tournament(
        cfg, tmp_path / "ray", backend="ray", address="ray://head:10001", progress=False, report=False
    )
    assert fake.state["init"] == "ray://head:10001"
    local = run_tournament(cfg, tmp_path / "local", workers=0, progress=False, report=False)
    assert by_id(via_ray.records) == by_id(local.records)
