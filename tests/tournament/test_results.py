import json

import pytest

from beclone.tournament.results import ResultsError, ResultStore, games_for_rating, read_results


def _rec(mid, winner=0, p0="A", p1="B"):
    return {
        "match_id": mid,
        "map": "m",
        "seed": 1,
        "p0": p0,
        "p1": p1,
        "winner": winner,
        "reason": "elimination",
        "cycles": 10,
    }


def test_append_and_read(tmp_path):
    path = tmp_path / "r" / "results.jsonl"
    with ResultStore(path) as s:
        s.append(_rec("a"))
        s.append(_rec("b", winner=-1))
    with ResultStore(path) as s:
        s.append(_rec("a", winner=1))  # a duplicate id: the first one counts
    recs = read_results(path)
    assert [r["match_id"] for r in recs] == ["a", "b"] and recs[0]["winner"] == 0
    assert list(games_for_rating(recs + [_rec("c", p0="A", p1="A")])) == [("A", "B", 1.0), ("A", "B", 0.5)]


def test_torn_last_line_is_dropped_and_cut_off(tmp_path):
    path = tmp_path / "results.jsonl"
    path.write_text(json.dumps(_rec("a")) + "\n" + '{"match_id": "b", "ma')
    assert [r["match_id"] for r in read_results(path)] == ["a"]
    with ResultStore(path) as s:
        s.append(_rec("c"))
    assert [r["match_id"] for r in read_results(path)] == ["a", "c"]


def test_broken_line_names_file_and_line(tmp_path):
    path = tmp_path / "results.jsonl"
    path.write_text(json.dumps(_rec("a")) + "\nnot json\n" + json.dumps(_rec("b")) + "\n")
    with pytest.raises(ResultsError, match=r"results.jsonl: line 2"):
        read_results(path)
    path.write_text(json.dumps({**_rec("a"), "winner": 2}) + "\n")
    with pytest.raises(ResultsError, match="'winner'"):
        read_results(path)
    path.write_text(json.dumps({"match_id": "x"}) + "\n")
    with pytest.raises(ResultsError, match="missing"):
        read_results(path)


def test_one_writer_at_a_time(tmp_path):
    path = tmp_path / "results.jsonl"
    with ResultStore(path):
        with pytest.raises(ResultsError, match="another run"):
            ResultStore(path).open()
