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
