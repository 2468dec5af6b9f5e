"""Every learning command end to end through the CLI, with budgets of seconds."""

import pytest

from beclone.cli import main


def test_demos_bc_a2c_play_commands(tmp_path, capsys):
    d, b, a = tmp_path / "demos", tmp_path / "bc", tmp_path / "a2c"
    assert (
        main(
            [
                "demos",
                "--out",
                str(d),
                "--games",
                "2",
                "--experts",
                "WorkerDefense",
                "--keep-types",
                "move,harvest,return",
                "--units",
                "harvesters",
                "--max-cycles",
                "300",
            ]
        )
        == 0
    )
    assert "samples" in capsys.readouterr().out
    assert main(["bc", "--data", str(d), "--out", str(b), "--epochs", "2", "--hidden", "16", "--no-progress"]) == 0
    assert (
        main(
            [
                "a2c",
                "--out",
                str(a),
                "--init",
                str(b / "final.pt"),
                "--steps",
                "100",
                "--num-envs",
                "2",
                "--hidden",
                "16",
                "--eval-episodes",
                "1",
                "--max-cycles",
                "100",
                "--no-progress",
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "beclone on 4x4" in out and "t_first_harvest" in out
    assert (
        main(
            [
                "play",
                "4x4/baseTwoWorkersMaxResources4x4.xml",
                "--p0",
                f"checkpoint:{a / 'final.pt'}",
                "--p1",
                "Idle",
                "--max-cycles",
                "50",
            ]
        )
        == 0
    )


def test_bad_inputs_exit_2(tmp_path, capsys):
    assert main(["bc", "--data", str(tmp_path / "none"), "--out", str(tmp_path / "b")]) == 2
    assert "no such folder" in capsys.readouterr().err
    assert main(["a2c", "--init", str(tmp_path / "none.pt"), "--steps", "10", "--out", str(tmp_path / "a")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert main(["reproduce", "--methods", "ppo", "--out", str(tmp_path / "r")]) == 2


def test_reproduce_and_pipeline_commands(tmp_path, capsys):
    r = tmp_path / "rep"
    assert (
        main(
            [
                "reproduce",
                "--maps",
                "4x4",
                "--seeds",
                "1",
                "--steps",
                "100",
                "--methods",
                "ha",
                "--out",
                str(r),
                "--workers",
                "1",
                "--num-envs",
                "2",
                "--hidden",
                "16",
                "--eval-episodes",
                "1",
                "--no-progress",
            ]
        )
        == 0
    )
    assert "1 runs (1 run now)" in capsys.readouterr().out
    rows = (r / "table3.csv").read_text().splitlines()
    assert (
        len(rows) == 3
        and rows[1].startswith("4x4,ha,1,greedy,100,1,")
        and rows[2].startswith("4x4,ha,1,sampled,100,1,")
    )
    md = (r / "table3.md").read_text()
    assert "| 4x4 | ours HA (ha) | sampled | 1 | 100 |" in md and "| 4x4 | expert WorkerDefense |" in md
    assert "- 4x4 ha: steps 100, lr 0.0007, entropy 0.1" in md and "Runs: 1 of the grid's 1." in md
    (r / "table3.md").unlink()
    assert main(["reproduce", "--report-only", "--out", str(r)]) == 0
    assert (
        "1 runs in the table" in capsys.readouterr().out
        and "| 4x4 | ours HA (ha) | sampled | 1 | 100 |" in (r / "table3.md").read_text()
    )
    # a folder that is no reproduce run is an error, not an empty table
    assert main(["reproduce", "--report-only", "--out", str(tmp_path)]) == 2
    assert "holds no reproduce run" in capsys.readouterr().err
    assert main(["reproduce", "--report-only", "--out", str(tmp_path / "none")]) == 2
    assert "no such folder" in capsys.readouterr().err
    # the same folder with another budget: refused with the setting named, exit 2
    again = ["reproduce", "--maps", "4x4", "--seeds", "1", "--steps", "120", "--methods", "ha", "--out", str(r)]
    again += ["--workers", "1", "--num-envs", "2", "--hidden", "16", "--eval-episodes", "1", "--no-progress"]
    assert main(again) == 2
    err = capsys.readouterr().err
    assert "ha.steps 100 there, 120 asked" in err and "--force" in err and len(err.strip().splitlines()) == 1
    p = tmp_path / "pipe"
    assert (
        main(
            [
                "pipeline",
                "--out",
                str(p),
                "--demo-games",
                "1",
                "--bc-epochs",
                "1",
                "--steps",
                "100",
                "--num-envs",
                "2",
                "--hidden",
                "16",
                "--eval-episodes",
                "1",
                "--no-baseline",
                "--no-progress",
            ]
        )
        == 0
    )
    assert "BeClone pipeline on 4x4" in capsys.readouterr().out


def test_gridnet_demos_bc_and_a2c_from_bc(tmp_path, capsys):
    d, b, a = tmp_path / "demos", tmp_path / "bc", tmp_path / "a2c"
    grid = ["--representation", "gridnet"]
    assert (
        main(["demos", "--out", str(d), "--games", "2", "--experts", "WorkerRush", "--max-cycles", "150", *grid]) == 0
    )
    assert "gridnet" in capsys.readouterr().out
    assert main(["bc", "--data", str(d), "--out", str(b), "--epochs", "2", "--hidden", "16", "--no-progress"]) == 0
    out = capsys.readouterr().out
    for name in ("type", "move", "harvest", "return", "produce", "produce_type", "attack"):
        assert f'"val_acc_{name}"' in out
    args = ["a2c", "--out", str(a), "--init", str(b / "final.pt"), "--steps", "64", "--num-envs", "2", *grid]
    assert main([*args, "--masking", "--eval-episodes", "1", "--max-cycles", "100", "--no-progress"]) == 0
    assert "beclone on 4x4" in capsys.readouterr().out
    # a global-representation run refuses the gridnet BC checkpoint
    bad = ["a2c", "--out", str(tmp_path / "x"), "--init", str(b / "final.pt"), "--steps", "10", "--no-progress"]
    assert main(bad) == 2


def test_the_command_line_parser_does_not_import_torch():
    import subprocess
    import sys
    from pathlib import Path

    code = "import sys, beclone.cli as c; c.build_parser(); print('torch' in sys.modules)"
    root = Path(__file__).resolve().parents[2]
    done = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "False"


def test_reproduce_plus_recipe_sets_the_improved_settings(tmp_path, capsys):
    import json

    from beclone.learn.reproduce import ReproduceConfig, recipe_config

    assert recipe_config("paper") == ReproduceConfig()
    r = tmp_path / "plus"
    tiny = ["--maps", "4x4", "--seeds", "1", "--steps", "64", "--methods", "beclone", "--out", str(r), "--workers", "1"]
    tiny += ["--num-envs", "2", "--hidden", "16", "--eval-episodes", "1", "--demo-games", "1", "--bc-epochs", "1"]
    assert main(["reproduce", "--recipe", "plus", *tiny, "--value-warmup", "32", "--no-progress"]) == 0
    run = r / "runs" / "4x4-beclone+mask+unit-s1"
    cfg = json.loads((run / "config.json").read_text())
    assert cfg["lr"] == 1e-5 and cfg["entropy_coef"] == 0.01 and cfg["value_warmup"] == 32
    assert not (r / "runs" / "4x4-ha+mask+unit-s1").exists()
    assert cfg["masking"] is True and cfg["unit_masks"] is True and cfg["init"].endswith("4x4-mask/final.pt")
    manifest = json.loads((r / "demos" / "4x4" / "manifest.json").read_text())
    assert manifest["experts"] == ["beclone.learn.evaluate:CeilingHarvester"] and manifest["skip_prob"] == 0.3
    # explicit options win over the recipe; --entropy is --entropy-coef
    r2 = tmp_path / "paper"
    tiny[tiny.index(str(r))] = str(r2)
    tiny[tiny.index("beclone")] = "ha"
    assert main(["reproduce", *tiny, "--lr", "3e-4", "--entropy", "0.05", "--no-progress"]) == 0
    cfg = json.loads((r2 / "runs" / "4x4-ha-s1" / "config.json").read_text())
    assert cfg["lr"] == 3e-4 and cfg["entropy_coef"] == 0.05 and cfg["value_warmup"] == 0 and cfg["masking"] is False
    # per-method options win over the shared ones
    r3 = tmp_path / "per"
    tiny[tiny.index(str(r2))] = str(r3)
    assert main(["reproduce", *tiny, "--lr", "3e-4", "--ha-lr", "2e-3", "--no-progress"]) == 0
    assert json.loads((r3 / "runs" / "4x4-ha-s1" / "config.json").read_text())["lr"] == 2e-3
    with pytest.raises(SystemExit):
        main(["reproduce", "--recipe", "fancy", "--out", str(tmp_path / "x")])


def test_help_comes_from_the_config_fields_docs(capsys):
    with pytest.raises(SystemExit):
        main(["bc", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "'mlp' (the paper's), 'conv' or 'fcn' (fully convolutional, GridNet only)" in text
    assert "--force" in text and "Fraction of the games held out for validation" in text
    with pytest.raises(SystemExit):
        main(["reproduce", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--beclone-lr" in text and "--ha-entropy-coef" in text and "Adam learning rate" in text


@pytest.mark.parametrize("command", ["bc", "a2c"])
def test_help_names_every_encoder(capsys, command):
    import re

    from beclone.learn.model import ENCODERS

    with pytest.raises(SystemExit):
        main([command, "--help"])
    text = " ".join(capsys.readouterr().out.split())
    encoder_help = text[text.index("--encoder ENCODER ") :].split(" --", 1)[0]
    assert all(re.search(rf"\b{e}\b", encoder_help) for e in ENCODERS), (ENCODERS, encoder_help)
