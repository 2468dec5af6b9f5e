"""The side-by-side benchmarks run the same games on both engines: the Java timing server's games agree with ours,
and the benchmark scripts run end to end with tiny budgets."""

from beclone.engine.maps import load_map
from benchmarks import bots, engine


def test_the_java_timing_server_plays_the_games_our_engine_plays(java):
    path = str(load_map("8x8/basesWorkers8x8.xml").path)
    with java.JavaSession() as j:
        got = j.request("games", path, "ai.abstraction.WorkerRush", "ai.abstraction.WorkerRush", 2, 3000, 2, 1)
        assert got["results"] == [[0, 1365], [0, 1365]] and got["cycles"] == 2730
        assert got["ns"] > 0 and got["cpu_ns"] > 0
        ours = bots.play("8x8/basesWorkers8x8.xml", "WorkerRush", "WorkerRush", 2, 3000, True)
        assert ours["results"] == [(0, 1365), (0, 1365)]
        copies = j.request("clone", path, 100, 50)
        assert copies["copies"] == 50 and copies["units"] > 0
        try:
            j.request("bogus")
        except RuntimeError as e:
            assert "unknown command" in str(e)
        else:
            raise AssertionError("an unknown command must be an error")


def test_the_random_play_benchmark_is_a_fixed_workload():
    a = engine.play("8x8/basesWorkers8x8.xml", 3, 7)
    b = engine.play("8x8/basesWorkers8x8.xml", 3, 7, skip=True)
    assert a["digest"] == b["digest"] and a["cycles"] == b["cycles"] > 0  # skipping plays the same games
    assert engine.play("8x8/basesWorkers8x8.xml", 3, 8)["digest"] != a["digest"]


def test_the_scripts_print_their_rows(capsys):
    assert engine.main(["--games", "1", "--rounds", "1", "--maps", "8x8/basesWorkers8x8.xml", "--clone"]) == 0
    assert bots.main(["--games", "1", "--rounds", "1", "--only", "WorkerDefense"]) == 0
    out = capsys.readouterr().out
    assert "basesWorkers8x8.xml" in out and "clone" in out and "WorkerDefense vs WorkerRush" in out
