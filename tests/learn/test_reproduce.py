import csv
import json
from dataclasses import replace

import pytest

from beclone.learn.common import RunFolderError
from beclone.learn.configs import A2CConfig
from beclone.learn.pipeline import PipelineConfig
from beclone.learn.pipeline import run as pipeline_run
from beclone.learn.reproduce import CSV_FIELDS, ReproduceConfig, build_reports, recipe_config
from beclone.learn.reproduce import run as reproduce_run

TINY_A2C = A2CConfig(
    steps=200, num_envs=2, hidden=(16,), eval_episodes=2, log_every=100, checkpoint_every=100, max_cycles=200
)


def _grid(out, **kw) -> ReproduceConfig:
    base = dict(maps=("4x4",), seeds=(1, 2), out=str(out), workers=1, demo_games=2, bc_epochs=2)
    return ReproduceConfig(**(base | kw), ha=TINY_A2C, beclone=TINY_A2C)


def test_reproduce_grid_tables_plots_and_reuse(tmp_path):
    out = tmp_path / "rep"
    cfg = _grid(out)
    res = reproduce_run(cfg)
    rows = list(csv.DictReader(open(out / "table3.csv")))
    assert tuple(rows[0]) == CSV_FIELDS
    # every run is reported in both play modes
    assert sorted((r["method"], r["seed"], r["steps"], r["play"]) for r in rows) == [
        (method, seed, steps, play)
        for method, steps in (("bc", "0"), ("beclone", "200"), ("ha", "200"))
        for seed in ("1", "2")
        for play in ("greedy", "sampled")
    ]
    for r in rows:
        assert r["episodes"] == "2" and 0 <= int(r["harvest_episodes"]) <= 2
    md = (out / "table3.md").read_text()
    assert "ceiling" in md and "paper BeClone" in md and "25.98" in md
    assert "Distinct evaluation episodes per run" in md
    # the demonstrations' experts are the ones named, each scored
    assert "| 4x4 | expert WorkerRush |" in md and "| 4x4 | expert WorkerDefense |" in md
    assert "ours HA (ha) | greedy | 2 | 200 |" in md and "ours HA (ha) | sampled | 2 | 200 |" in md
    assert "ours BC only (bc) | greedy | 2 | 0 |" in md and "ours BeClone (beclone) | sampled |" in md
    assert "Distinct evaluation episodes per run (a seed is not a game), greedy play:" in md
    # the mode a run was not evaluated in is played on the same episodes and kept in its folder
    ha1 = out / "runs" / "4x4-ha-s1"
    kept = json.loads((ha1 / "eval-greedy.json").read_text())
    assert kept["eval"]["greedy"] is True and kept["eval"]["seed"] == 101000 and len(kept["key"]["final_sha256"]) == 64
    assert json.loads((ha1 / "result.json").read_text())["eval"]["greedy"] is False
    # success counts beside the means over successful episodes, and per-seed evaluation streams stated
    assert "/4) |" in md and "evaluation seeds s1: 101000..101001, s2: 102000..102001" in md
    bc_line = next(line for line in md.splitlines() if line.startswith("- 4x4 bc:"))
    assert "steps 0" in bc_line and "lr" not in bc_line and "entropy" not in bc_line
    # the same evaluation episodes are not replayed for both seeds
    evals = {s: json.loads((out / "runs" / f"4x4-ha-s{s}" / "result.json").read_text())["eval"]["seed"] for s in (1, 2)}
    assert evals == {1: 101000, 2: 102000}
    assert (out / "curve-4x4.png").stat().st_size > 1000 and res["ran_now"] == 6
    assert (out / "bc" / "4x4-nomask" / "final.pt").is_file()
    # a second invocation with the same settings keeps the finished runs
    stamp = (out / "runs" / "4x4-ha-s1" / "result.json").stat().st_mtime_ns
    kept_stamp = (ha1 / "eval-greedy.json").stat().st_mtime_ns
    res = reproduce_run(cfg)
    assert res["ran_now"] == 0 and (out / "runs" / "4x4-ha-s1" / "result.json").stat().st_mtime_ns == stamp
    assert (ha1 / "eval-greedy.json").stat().st_mtime_ns == kept_stamp
    build_reports(out)
    assert (out / "table3.md").read_text().count("| ours ") == 6
    # a kept evaluation of other weights is not reused: the report says the mode is missing
    (ha1 / "eval-greedy.json").write_text(json.dumps(kept | {"key": kept["key"] | {"final_sha256": "0" * 64}}))
    build_reports(out)
    md = (out / "table3.md").read_text()
    assert "ours HA (ha) | greedy | 1 of 2 |" in md
    rows = list(csv.DictReader(open(out / "table3.csv")))
    assert len(rows) == 11


def test_a_rerun_with_other_settings_refuses_or_with_force_redoes(tmp_path):
    out = tmp_path / "rep"
    cfg = _grid(out, seeds=(1,), methods=("ha",))
    reproduce_run(cfg)
    before = json.loads((out / "runs" / "4x4-ha-s1" / "config.json").read_text())
    other = cfg.with_a2c(steps=300)
    with pytest.raises(RunFolderError, match=r"ha.steps 200 there, 300 asked.*--force"):
        reproduce_run(other)
    # nothing was changed by the refusal: config.json still describes what is there
    assert json.loads((out / "runs" / "4x4-ha-s1" / "config.json").read_text()) == before
    assert json.loads((out / "config.json").read_text())["ha"]["steps"] == 200
    res = reproduce_run(replace(other, force=True))
    assert res["ran_now"] == 1
    result = json.loads((out / "runs" / "4x4-ha-s1" / "result.json").read_text())
    assert (
        result["steps"] == 300 and json.loads((out / "runs" / "4x4-ha-s1" / "config.json").read_text())["steps"] == 300
    )


def test_report_only_refuses_a_folder_that_is_not_a_reproduce_run(tmp_path):
    with pytest.raises(RunFolderError, match="no such folder"):
        build_reports(tmp_path / "none")
    (tmp_path / "empty").mkdir()
    with pytest.raises(RunFolderError, match="holds no reproduce run"):
        build_reports(tmp_path / "empty")


def test_a_damaged_result_is_one_clear_error(tmp_path):
    out = tmp_path / "rep"
    reproduce_run(_grid(out, seeds=(1,), methods=("ha",)))
    (out / "runs" / "4x4-ha-s1" / "result.json").write_text('{"map": "4x4"')
    with pytest.raises(RunFolderError, match="not valid JSON"):
        build_reports(out)


def test_an_expert_that_cannot_be_scored_is_not_hidden(tmp_path):
    from beclone.errors import BecloneError

    out = tmp_path / "rep"
    reproduce_run(_grid(out, seeds=(1,), methods=("ha",)))
    cfg = json.loads((out / "config.json").read_text())
    cfg["experts"] = ["NoSuchBot"]
    (out / "config.json").write_text(json.dumps(cfg))
    with pytest.raises(BecloneError, match="NoSuchBot"):
        build_reports(out)


def test_plus_recipe_gives_ha_from_scratch_settings_and_beclone_fine_tuning_ones():
    cfg = recipe_config("plus")
    assert (cfg.beclone.lr, cfg.beclone.entropy_coef, cfg.beclone.value_warmup) == (1e-5, 0.01, 8000)
    assert (cfg.ha.lr, cfg.ha.entropy_coef, cfg.ha.value_warmup) == (7e-4, 0.1, 0)
    # shared explicit settings win over the recipe; per-method ones over both
    cfg = recipe_config("plus", lr=3e-4, **{"ha.lr": 1e-3})
    assert cfg.beclone.lr == 3e-4 and cfg.ha.lr == 1e-3 and cfg.beclone.value_warmup == 8000
    assert recipe_config("paper") == ReproduceConfig()


def test_pipeline_end_to_end_and_a_rerun_with_other_steps(tmp_path):
    out = tmp_path / "pipe"
    cfg = PipelineConfig(
        out=str(out), demo_games=2, bc_epochs=2, steps=200, num_envs=2, hidden=(16,), eval_episodes=1, log_every=100
    )
    rep = pipeline_run(cfg)
    text = (out / "report.md").read_text()
    assert "BC only" in text and "BeClone (BC + A2C)" in text and "HA (A2C from scratch)" in text and "ceiling" in text
    assert "A2C: 200 steps per method" in text
    assert rep["ceiling"]["bound_returned"] == 132 and set(rep["a2c"]) == {"beclone", "ha"}
    with pytest.raises(RunFolderError, match="steps 200 there, 300 asked"):
        pipeline_run(replace(cfg, steps=300))
    assert "A2C: 200 steps per method" in (out / "report.md").read_text()
    rep = pipeline_run(replace(cfg, steps=300, force=True))
    assert {v["steps"] for v in rep["a2c"].values()} == {300}
    assert "A2C: 300 steps per method" in (out / "report.md").read_text()


def test_a_grid_from_a_toml_file(tmp_path, capsys):
    from beclone.cli import main
    from beclone.config import ConfigError, load_toml
    from beclone.learn.reproduce import overrides_from_table

    f = tmp_path / "grid.toml"
    f.write_text('recipe = "plus"\nmaps = ["6x6"]\nsteps = 5000\n[ha]\nlr = 1e-3\n')
    o = overrides_from_table(load_toml(f), str(f))
    assert o == {"recipe": "plus", "maps": ("6x6",), "steps": 5000, "ha.lr": 1e-3}
    cfg = recipe_config(o.pop("recipe"), **o)
    assert cfg.maps == ("6x6",) and cfg.ha.steps == cfg.beclone.steps == 5000
    assert cfg.ha.lr == 1e-3 and cfg.beclone.lr == 1e-5 and cfg.experts[0].endswith("CeilingHarvester")
    with pytest.raises(ConfigError, match=r"\[beclone\]: field 'seed' is set by the grid"):
        overrides_from_table({"beclone": {"seed": 3}}, "g.toml")
    f.write_text('steps = "many"\n')
    assert main(["reproduce", "--config", str(f), "--out", str(tmp_path / "r")]) == 2
    assert "grid.toml: field 'steps' is 'many', expected an integer" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()
