"""The env benchmark runs end to end with tiny budgets: every workload kind prints its row with the load beside it,
and a gym-microrts side that cannot run leaves our rows printed with no ratio."""

import sys

from benchmarks import env as bench


def test_each_kind_of_workload_prints_a_row_with_the_load(capsys):
    assert bench.main(["--steps", "4", "--only", "parallel-8", "supersuit-8", "bots-8", "--repr", "gridnet"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("load average at start (1/5/15 min): ")
    rows = {
        line.split()[0]: line.split()
        for line in out
        if line.split()[:1] in (["parallel-8"], ["supersuit-8"], ["bots-8"])
    }
    assert set(rows) == {"parallel-8", "supersuit-8", "bots-8"}
    assert rows["supersuit-8"][2] == "16" and rows["bots-8"][2] == "8" and rows["parallel-8"][2] == "2"
    for f in rows.values():
        assert float(f[3]) > 0 and float(f[4]) > 0  # rows/s and rows/cpu-s
        assert f[-1].count("/") == 2  # the load averages close the row
    assert out[-1].startswith("load average at end")


def test_a_failing_reference_python_is_reported_and_gives_no_ratio(capsys):
    assert bench.gym_microrts(sys.executable, "parallel-8", 2, 0, ("plain",)) is None  # no gym_microrts here
    assert "gym-microrts (plain) failed for parallel-8" in capsys.readouterr().err
    bench.main(["--steps", "3", "--only", "parallel-8", "--repr", "gridnet", "--gym-microrts-python", sys.executable])
    row = [line for line in capsys.readouterr().out.splitlines() if line.startswith("parallel-8")][0]
    assert "MicroRTSGrid" not in row and len(row.split()) == 9


def test_vec_workers_rows_side_by_side_and_a_bad_count_is_refused(capsys):
    assert bench.main(["--steps", "3", "--only", "bots-8", "--repr", "global", "--vec-workers", "1", "2"]) == 0
    rows = [line.split() for line in capsys.readouterr().out.splitlines() if line.startswith("bots-8")]
    assert [r[0] for r in rows] == ["bots-8", "bots-8/w2"]
    assert all(r[2] == "8" and float(r[3]) > 0 and float(r[4]) > 0 for r in rows)
    try:
        bench.main(["--steps", "3", "--only", "bots-8", "--vec-workers", "9"])
    except SystemExit as e:
        assert e.code == 2
    else:
        raise AssertionError("--vec-workers 9 for 8 games was accepted")
    assert "--vec-workers: 9 for bots-8, expected 1 to its 8 games" in capsys.readouterr().err


def test_ss_cpus_rows_side_by_side_and_a_bad_count_is_refused(capsys):
    assert bench.main(["--steps", "8", "--only", "supersuit-8", "--repr", "gridnet", "--ss-cpus", "0", "2"]) == 0
    out = capsys.readouterr().out.splitlines()
    rows = [line.split() for line in out if line.startswith("supersuit-8")]
    assert [r[0] for r in rows] == ["supersuit-8", "supersuit-8/c2"]
    assert all(r[2] == "16" and float(r[3]) > 0 and float(r[4]) > 0 for r in rows)
    assert any(line.startswith("# supersuit-8/c2: CPU ms per step: main ") for line in out)
    try:
        bench.main(["--steps", "3", "--only", "supersuit-8", "--ss-cpus", "9"])
    except SystemExit as e:
        assert e.code == 2
    else:
        raise AssertionError("--ss-cpus 9 for 8 games was accepted")
    assert "--ss-cpus: 9 for supersuit-8, expected 0 to its 8 games" in capsys.readouterr().err


def test_gm_global_puts_the_reference_beside_the_global_rows_only_when_asked(capsys, monkeypatch):
    ref = {"rows/s": 100.0, "rows/cpu-s": 50.0, "env rows/s": 200.0, "env": "MicroRTSGridModeSharedMemVecEnv"}
    calls = []
    monkeypatch.setattr(bench, "gym_microrts", lambda *a: calls.append(a[1]) or dict(ref))
    args = ["--steps", "3", "--only", "bots-8", "--repr", "global", "--gym-microrts-python", "py"]
    assert bench.main(args) == 0
    row = [line.split() for line in capsys.readouterr().out.splitlines() if line.startswith("bots-8")][0]
    assert calls == [] and "MicroRTSGridModeSharedMemVecEnv" not in row
    assert bench.main([*args, "--gm-global"]) == 0
    row = [line.split() for line in capsys.readouterr().out.splitlines() if line.startswith("bots-8")][0]
    assert calls == ["bots-8"] and "MicroRTSGridModeSharedMemVecEnv" in row
    at = row.index("MicroRTSGridModeSharedMemVecEnv")
    assert abs(float(row[at + 1]) - float(row[3]) / 100.0) < 0.011  # ratio: our rows/s over its rows/s
