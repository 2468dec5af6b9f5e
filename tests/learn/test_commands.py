"""Every learning command end to end through the CLI, with budgets of seconds."""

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
    assert (r / "table3.csv").is_file()
    assert main(["reproduce", "--report-only", "--maps", "4x4", "--out", str(r)]) == 0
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
