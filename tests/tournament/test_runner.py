import dataclasses
import json
import multiprocessing
import os
import signal
import subprocess
import sys
import time
import types
from pathlib import Path

import pytest

from beclone.errors import BecloneError
from beclone.tournament.config import ConfigError, load_config, parse_config, with_overrides
from beclone.tournament.report import summarize
from beclone.tournament.results import read_results
from beclone.tournament.runner import (
    InProcessExecutor,
    LocalExecutor,
    RayExecutor,
    make_executor,
    play_game,
    run_tournament,
)
from beclone.tournament.schedule import build_schedule

ROOT = Path(__file__).resolve().parents[2]
BOTS = Path(__file__).resolve().parent / "bots.py"
MAP8 = "8x8/basesWorkers8x8.xml"
TIMING = ("wall_s", "mean_decision_ms", "max_decision_ms")


def bot(name: str) -> dict:
    return {"name": name, "spec": f"{BOTS}:{name}"}


def cfg_of(participants, **over):
    raw = {"participants": participants, "maps": [MAP8], "max_cycles": 300}
    raw.update(over)
    return parse_config(raw, "test.toml")


def strip(rec: dict) -> dict:
    """A record without its wall-clock figures."""
    out = {k: v for k, v in rec.items() if k not in TIMING}
    out["players"] = [{k: v for k, v in p.items() if k not in TIMING} for p in rec.get("players", [])]
    return out


def by_id(records):
    return {r["match_id"]: strip(r) for r in records}


def test_faulty_policies_lose_and_the_tournament_goes_on(tmp_path):
    cfg = cfg_of(["Idle", bot("Raiser"), bot("Sleeper"), bot("Garbage")], time_budget_ms=50, max_cycles=100)
    res = run_tournament(cfg, tmp_path, workers=0, progress=False)
    assert res.played == len(build_schedule(cfg)) == 12
    for r in res.records:
        for seat in (0, 1):
            name = r[f"p{seat}"]
            other = r[f"p{1 - seat}"]
            expected = {"Raiser": "crash", "Sleeper": "timeout", "Garbage": "invalid"}
            if name in expected and (other == "Idle" or r["fault_player"] == seat):
                assert r["reason"] == expected[name] and r["fault_player"] == seat and r["winner"] == 1 - seat, r
    raiser = [r for r in res.records if "Raiser" in (r["p0"], r["p1"]) and "Idle" in (r["p0"], r["p1"])]
    assert all("boom" in r["fault"] for r in raiser)
    assert all(isinstance(r["digest"], str) and len(r["digest"]) == 32 for r in res.records)
    stats = summarize(res.records).stats
    assert (stats["Raiser"].crashes, stats["Sleeper"].timeouts, stats["Garbage"].invalid) == (
        4,
        4,
        4,
    )  # both games against Idle, and every game from seat 0 (it decides first)
    assert stats["Idle"].crashes == stats["Idle"].timeouts == stats["Idle"].invalid == 0
    assert "Sleeper" in (tmp_path / "report.md").read_text() and (tmp_path / "report.html").exists()


def test_user_policy_from_a_file_path(tmp_path):
    src = tmp_path / "mybot.py"
    src.write_text(
        "from agents.passive import PassiveAI\n\nclass Mine(PassiveAI):\n    name = 'Mine'\n    def __init__(self, seed=None, mood='calm'):\n"
        "        super().__init__(seed)\n        self.mood = mood\n"
    )
    toml = tmp_path / "t.toml"
    toml.write_text(
        'games = 2\nmax_cycles = 50\nmaps = ["8x8/basesWorkers8x8.xml"]\n'
        '[[participants]]\nspec = "Idle"\n[[participants]]\nname = "mine"\nspec = "mybot.py:Mine"\nkwargs = {mood = "bold"}\n'
    )
    cfg = load_config(toml)
    res = run_tournament(cfg, tmp_path / "out", workers=1, progress=False)
    assert [r["reason"] for r in res.records] == ["time_limit", "time_limit"]
    meta = json.loads((tmp_path / "out" / "config.json").read_text())
    assert meta["versions"]["mine"].startswith("sha256:")
    bad = with_overrides(cfg, participants=["Idle", "nosuchfile.py:Mine"])
    with pytest.raises(ConfigError, match=r"participants\[1\]"):
        run_tournament(bad, tmp_path / "out2", workers=0, progress=False)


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


def test_results_do_not_depend_on_workers(tmp_path):
    cfg = cfg_of(["WorkerRush", "LightRush", "RandomBiased", "Random"], max_cycles=400)
    one = run_tournament(cfg, tmp_path / "w1", workers=1, progress=False, report=False)
    two = run_tournament(cfg, tmp_path / "w2", workers=2, progress=False, report=False)
    zero = run_tournament(cfg, tmp_path / "w0", workers=0, progress=False, report=False)
    assert len(one.records) == 12
    assert by_id(one.records) == by_id(two.records) == by_id(zero.records)
    # any game replays alone
    g = build_schedule(cfg)[5]
    assert strip(play_game(g)) == by_id(one.records)[g.match_id]


def test_finished_tournament_only_rebuilds_reports(tmp_path):
    cfg = cfg_of(["Idle", "WorkerRush"], max_cycles=200)
    first = run_tournament(cfg, tmp_path, workers=0, progress=False)
    (tmp_path / "report.md").unlink()
    again = run_tournament(cfg, tmp_path, workers=0, progress=False)
    assert first.played == 2 and again.played == 0 and again.skipped == 2
    assert (tmp_path / "report.md").exists()
    assert len((tmp_path / "results.jsonl").read_text().splitlines()) == 2
    more = run_tournament(dataclasses.replace(cfg, games=4), tmp_path, workers=0, progress=False)
    assert more.played == 2 and len(more.records) == 4


def test_killed_tournament_resumes_without_replaying(tmp_path):
    toml = tmp_path / "slow.toml"
    toml.write_text(
        f'name = "slow"\ngames = 2\nmax_cycles = 25\nmaps = ["{MAP8}", "4x4/basesWorkers4x4.xml"]\n'
        f'participants = ["Idle", "WorkerRush", {{name = "Napper", spec = "{BOTS}:Napper"}}]\n'
    )
    cfg = load_config(toml)
    total = len(build_schedule(cfg))
    out = tmp_path / "killed"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "beclone",
            "tournament",
            "run",
            str(toml),
            "--out",
            str(out),
            "--workers",
            "1",
            "--quiet",
        ],
        cwd=ROOT,
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    results = out / "results.jsonl"
    deadline = time.monotonic() + 60
    try:
        while time.monotonic() < deadline:
            if results.exists() and len(read_results(results)) >= 2:
                break
            time.sleep(0.05)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    done = read_results(results)
    assert 2 <= len(done) < total
    played = []
    resumed = run_tournament(cfg, out, workers=1, progress=False, on_record=played.append)
    assert resumed.skipped == len(done) and resumed.played == total - len(done)
    assert not {r["match_id"] for r in done} & {r["match_id"] for r in played}
    lines = results.read_text().splitlines()
    assert len(lines) == total and len({json.loads(x)["match_id"] for x in lines}) == total
    fresh = run_tournament(cfg, tmp_path / "fresh", workers=2, progress=False, report=False)
    assert by_id(resumed.records) == by_id(fresh.records)


EXPECTED_8X8 = {  # microRTS (Java) results on basesWorkers8x8: (player 0, player 1) -> (winner, cycles)
    ("WorkerRush", "WorkerRush"): (0, 1365),
    ("WorkerRush", "WorkerDefense"): (1, 1220),
    ("WorkerRush", "LightRush"): (0, 195),
    ("WorkerRush", "Idle"): (0, 185),
    ("LightRush", "WorkerRush"): (1, 240),
    ("LightRush", "WorkerDefense"): (0, 659),
    ("LightRush", "LightRush"): (0, 495),
    ("LightRush", "Idle"): (0, 382),
}


def test_scripted_tournament_reproduces_microrts_on_basesworkers8x8(tmp_path):
    cfg = load_config(ROOT / "tournaments" / "scripted.toml")
    cfg = with_overrides(
        cfg, maps=["basesWorkers8x8"], participants=["WorkerRush", "WorkerDefense", "LightRush", "Idle"]
    )
    cfg = dataclasses.replace(cfg, self_play=True)
    assert cfg.maps[0].max_cycles == 3000 and cfg.utt == 2 and cfg.conflicts == "cancel-both"
    res = run_tournament(cfg, tmp_path, workers=0, progress=False)
    got = {(r["p0"], r["p1"]): (r["winner"], r["cycles"]) for r in res.records}
    for pair, expected in EXPECTED_8X8.items():
        assert got[pair] == expected, pair
    assert "WorkerRush" in (tmp_path / "report.md").read_text()


def test_a_tournament_of_deterministic_bots_says_its_games_repeat(tmp_path):
    cfg = cfg_of(["WorkerRush", "LightRush", "Idle"], games=4, max_cycles=400)
    res = run_tournament(cfg, tmp_path, workers=0, progress=False)
    assert len(res.records) == 12 and len({r["seed"] for r in res.records}) == 6  # two seeds per pairing
    assert len({(r["p0"], r["p1"], r["digest"]) for r in res.records}) == 6  # one game per pairing and seat
    md = (tmp_path / "report.md").read_text()
    assert "Distinct games: 6 of 12." in md and "**Every game of this tournament is a repeat**" in md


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


def test_interrupted_run_keeps_finished_games_and_stops_its_workers(tmp_path):
    cfg = cfg_of(["Idle", "WorkerRush", bot("Napper")], max_cycles=30)
    total = len(build_schedule(cfg))
    seen = []

    def interrupt(rec):
        seen.append(rec)
        if len(seen) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_tournament(cfg, tmp_path, workers=2, progress=False, on_record=interrupt)
    assert not multiprocessing.active_children()
    assert [r["match_id"] for r in read_results(tmp_path / "results.jsonl")] == [r["match_id"] for r in seen]
    res = run_tournament(cfg, tmp_path, workers=2, progress=False)
    assert (res.skipped, res.played, len(res.records)) == (2, total - 2, total)
