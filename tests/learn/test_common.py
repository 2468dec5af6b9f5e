import json

import pytest

from beclone.learn.common import (
    MetricsLog,
    RunFolderError,
    check_folder,
    read_metrics,
    settings_hash,
    settings_of,
    start_run,
)
from beclone.learn.configs import A2CConfig


def test_settings_leave_out_what_does_not_change_the_output():
    a = settings_of(A2CConfig(out="x", progress=True, threads=4))
    b = settings_of(A2CConfig(out="y", force=True))
    assert a == b and settings_hash(a) == settings_hash(b) and "steps" in a and "out" not in a
    assert settings_hash(settings_of(A2CConfig(steps=5))) != settings_hash(a)
    assert settings_of(A2CConfig(), {"init": "abc"})["input:init"] == "abc"


def test_a_folder_of_other_settings_is_refused_naming_the_setting(tmp_path):
    run = tmp_path / "run"
    folder, state = start_run(run, A2CConfig(steps=100), [1], stage="a2c", outputs=("result.json",))
    assert state == "new"
    (run / "result.json").write_text("{}")
    assert start_run(run, A2CConfig(steps=100, progress=True), [1], stage="a2c", outputs=("result.json",))[1] == "same"
    with pytest.raises(
        RunFolderError, match=r"^a2c folder .* other settings: steps 100 there, 200 asked; pass --force"
    ):
        start_run(run, A2CConfig(steps=200), [1], stage="a2c", outputs=("result.json",))
    # the refusal changed nothing: config.json still says what made the folder
    assert json.loads((run / "config.json").read_text())["steps"] == 100 and (run / "result.json").is_file()
    # with force the stage's outputs go and the folder describes the new settings
    (run / "notes.txt").write_text("mine")
    _, state = start_run(run, A2CConfig(steps=200, force=True), [1], stage="a2c", outputs=("result.json",))
    assert state == "redo" and not (run / "result.json").exists() and (run / "notes.txt").read_text() == "mine"
    assert json.loads((run / "config.json").read_text())["steps"] == 200
    assert json.loads((run / "run.json").read_text())["seeds"] == [1]


def test_folders_without_a_record_or_of_another_stage(tmp_path):
    legacy = tmp_path / "legacy"
    legacy.mkdir()
    (legacy / "result.json").write_text("{}")
    with pytest.raises(RunFolderError, match="no settings.json"):
        check_folder(legacy, "a2c", {}, outputs=("result.json",))
    assert check_folder(tmp_path / "fresh", "a2c", {}, outputs=("result.json",)) == "new"
    start_run(tmp_path / "bc", A2CConfig(), [1], stage="bc")
    with pytest.raises(RunFolderError, match="holds a 'bc' stage"):
        check_folder(tmp_path / "bc", "a2c", settings_of(A2CConfig()), force=True)
    (tmp_path / "bc" / "settings.json").write_text("{torn")
    with pytest.raises(RunFolderError, match="not valid JSON"):
        check_folder(tmp_path / "bc", "bc", {})


def test_a_torn_last_metrics_line_is_cut_and_reported(tmp_path, capsys):
    path = tmp_path / "metrics.csv"
    log = MetricsLog(path)
    for step in (100, 200):
        log.log({"step": step, "r": 1.5})
    path.write_text(path.read_text() + "300,2.")
    rows, torn = read_metrics(path)
    assert [r["step"] for r in rows] == ["100", "200"] and "torn" in torn and "'300,2.'" in torn
    resumed = MetricsLog(path, resume=True)
    assert "last line was torn" in capsys.readouterr().err and len(resumed.rows) == 2
    path.write_text("step,r\n100\n200,1\n")
    with pytest.raises(RunFolderError, match="line 2 has 1 cells, expected 2"):
        read_metrics(path)
