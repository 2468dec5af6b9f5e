import json
import os

import pytest

from beclone.league.state import (
    FolderLock,
    LeagueState,
    LeagueStateError,
    LearnerState,
    copy_atomic,
    load_state,
    write_atomic,
)


def test_state_round_trips(tmp_path):
    s = LeagueState(plan={"league": {}}, identity="abc", stage="train", generation=2)
    s.learners["main"] = LearnerState(checkpoint="learners/main/chunk-000003.pt", steps=300, chunk=3)
    s.save(tmp_path)
    t = load_state(tmp_path)
    assert t.to_dict() == s.to_dict()
    assert isinstance(t.learners["main"], LearnerState) and t.learners["main"].steps == 300


def test_a_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path, monkeypatch):
    target = tmp_path / "league.json"
    write_atomic(target, "old")

    def boom(src, dst):
        raise OSError("disk gone")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError):
        write_atomic(target, "new")
    with pytest.raises(OSError):
        copy_atomic(target, tmp_path / "copy.pt")
    monkeypatch.undo()
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["league.json"]


@pytest.mark.parametrize(
    "content, message",
    [
        ("{not json", "not valid JSON"),
        ("[]", "expected a JSON object"),
        (json.dumps({"format": 99, "stage": "train"}), "field 'format'"),
        (json.dumps({"format": 1, "stage": "dancing"}), "field 'stage'"),
        (json.dumps({"format": 1, "stage": "train", "plan": {}, "identity": "x", "bogus": 1}), "not a league state"),
    ],
)
def test_broken_state_files_are_named(tmp_path, content, message):
    (tmp_path / "league.json").write_text(content)
    with pytest.raises(LeagueStateError, match=message):
        load_state(tmp_path)
    with pytest.raises(LeagueStateError, match="not a league folder"):
        load_state(tmp_path / "elsewhere")


def test_lock_is_exclusive_and_released(tmp_path):
    with FolderLock(tmp_path) as lock:
        assert lock.held and (tmp_path / ".lock").read_text() == str(os.getpid())
    assert not (tmp_path / ".lock").exists()
