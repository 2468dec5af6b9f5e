from pathlib import Path

import pytest

DATA = Path(__file__).parent / "data"
GOLDEN = DATA / "golden"

# golden trace -> (map, player 0, player 1, cycle limit, winner, final cycle)
GOLDEN_GAMES = {
    "WR_vs_Passive_8x8": ("8x8/basesWorkers8x8.xml", "WorkerRush", "PassiveAI", 5000, 0, 185),
    "WR_vs_WR_8x8": ("8x8/basesWorkers8x8.xml", "WorkerRush", "WorkerRush", 3000, 0, 1365),
    "LR_vs_WD_8x8": ("8x8/basesWorkers8x8.xml", "LightRush", "WorkerDefense", 3000, 0, 659),
    "HR_vs_LD_10x10": ("10x10/basesWorkers10x10.xml", "HeavyRush", "LightDefense", 3000, 0, 815),
    "RR_vs_WR_16x16": ("16x16/basesWorkers16x16.xml", "RangedRush", "WorkerRush", 5000, 0, 715),
}


@pytest.fixture
def golden_dir() -> Path:
    return GOLDEN


@pytest.fixture
def java():
    """The reference Java microRTS (``benchmarks/javaref``); skips with the reason where it is missing.

    Under CI (``CI`` set in the environment) a missing Java is a failure, never a skip.
    """
    import os

    from benchmarks import javaref

    reason = javaref.unavailable_reason()
    if reason:
        if os.environ.get("CI"):
            pytest.fail(f"Java is required under CI: {reason}")
        pytest.skip(f"Java reference engine unavailable: {reason}")
    return javaref


# the smallest real league: one demonstration game, one BC epoch, a gauntlet against Idle; the time
# limit is spent before the first A2C chunk, so the league ends with the BC member as its champion
TINY_LEAGUE = """
[league]
name = "tiny-export"
maps = ["4x4/baseTwoWorkersMaxResources4x4.xml"]
max_cycles = 60
generations = 1
time_limit_s = 0.001
seed = 5
[demos]
experts = ["beclone.learn.evaluate:CeilingHarvester"]
games = 1
options = { keep_types = ["move", "harvest", "return"], units = "harvesters" }
[bc]
options = { epochs = 1, hidden = [8] }
[a2c]
num_envs = 2
chunk_steps = 60
[pool]
scripted = ["Idle"]
[snapshots]
every_steps = 60
[evaluation]
games = 2
workers = 0
greedy = true
[exploiter]
enabled = false
"""


@pytest.fixture(scope="session")
def tiny_league(tmp_path_factory) -> Path:
    """A finished league folder (members Idle and bc), run once per test session."""
    from beclone.league.run import LeagueConfig, run

    root = tmp_path_factory.mktemp("tiny-league")
    plan = root / "tiny.toml"
    plan.write_text(TINY_LEAGUE)
    state = run(LeagueConfig(str(plan), str(root / "L"), verbose=False))
    assert state.stage == "done" and [m["name"] for m in state.members] == ["Idle", "bc"]
    return root / "L"
