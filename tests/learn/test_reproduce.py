import csv

from beclone.learn.pipeline import PipelineConfig
from beclone.learn.pipeline import run as pipeline_run
from beclone.learn.reproduce import CSV_FIELDS, ReproduceConfig, build_reports
from beclone.learn.reproduce import run as reproduce_run

TINY = dict(num_envs=2, hidden=(16,), eval_episodes=1, log_every=100, checkpoint_every=100)


def test_reproduce_grid_tables_plots_and_resume(tmp_path):
    out = tmp_path / "rep"
    cfg = ReproduceConfig(
        maps=("4x4",),
        seeds=(1, 2),
        steps=200,
        out=str(out),
        workers=1,
        demo_games=2,
        bc_epochs=2,
        extra={"max_cycles": 200},
        **TINY,
    )
    res = reproduce_run(cfg)
    rows = list(csv.DictReader(open(out / "table3.csv")))
    assert tuple(rows[0]) == CSV_FIELDS
    assert sorted((r["method"], r["seed"]) for r in rows) == [
        ("beclone", "1"),
        ("beclone", "2"),
        ("ha", "1"),
        ("ha", "2"),
    ]
    md = (out / "table3.md").read_text()
    assert "ceiling" in md and "paper BeClone" in md and "25.98" in md and "expert WorkerDefense" in md
    assert "Distinct evaluation episodes per run" in md
    assert (out / "curve-4x4.png").stat().st_size > 1000 and res["ran_now"] == 4
    assert (out / "bc" / "4x4-nomask" / "final.pt").is_file()
    # a second invocation keeps the finished runs
    stamp = (out / "runs" / "4x4-ha-s1" / "result.json").stat().st_mtime_ns
    res = reproduce_run(cfg)
    assert res["ran_now"] == 0 and (out / "runs" / "4x4-ha-s1" / "result.json").stat().st_mtime_ns == stamp
    build_reports(out, ("4x4",))
    assert (out / "table3.md").read_text().count("| ours ") == 2


def test_pipeline_end_to_end(tmp_path):
    out = tmp_path / "pipe"
    rep = pipeline_run(
        PipelineConfig(
            out=str(out), demo_games=2, bc_epochs=2, steps=200, num_envs=2, hidden=(16,), eval_episodes=1, log_every=100
        )
    )
    text = (out / "report.md").read_text()
    assert "BC only" in text and "BeClone (BC + A2C)" in text and "HA (A2C from scratch)" in text and "ceiling" in text
    assert rep["ceiling"]["bound_returned"] == 132 and set(rep["a2c"]) == {"beclone", "ha"}
