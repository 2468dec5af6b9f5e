import dataclasses
import json
import multiprocessing
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from beclone.tournament.config import ConfigError, load_config, parse_config, with_overrides
from beclone.tournament.game import play_game
from beclone.tournament.results import read_results
from beclone.tournament.runner import run_tournament
from beclone.tournament.schedule import build_schedule
from beclone.tournament.summary import summarize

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


def test_a_bot_that_exits_loses_and_the_tournament_goes_on_in_process(tmp_path):
    cfg = cfg_of(["Idle", bot("Quitter"), "WorkerRush"], max_cycles=60)
    res = run_tournament(cfg, tmp_path, workers=0, progress=False)
    assert res.played == len(build_schedule(cfg)) == 6
    quits = [r for r in res.records if "Quitter" in (r["p0"], r["p1"])]
    assert len(quits) == 4
    for r in quits:
        seat = 0 if r["p0"] == "Quitter" else 1
        assert (r["reason"], r["fault_player"], r["winner"]) == ("crash", seat, 1 - seat) and "SystemExit" in r["fault"]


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
