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


def test_distinct_games_and_rating_inputs():
    from beclone.tournament.results import digest_of, distinct, distinct_records, games_for_rating

    base = {"map": "m", "seed": 0, "winner": 0, "reason": "elimination", "cycles": 5}
    recs = [
        dict(base, match_id="1", p0="A", p1="B", digest="d1"),
        dict(base, match_id="2", p0="A", p1="B", digest="d1", seed=7),  # another seed, the same game
        dict(base, match_id="3", p0="B", p1="A", digest="d1"),  # the same moves with the seats' players swapped
        dict(base, match_id="4", p0="A", p1="B"),  # an older record: unknown
        dict(base, match_id="5", p0="A", p1="B", digest=None),
        dict(base, match_id="6", p0="A", p1="A", digest="d2"),  # self-play
    ]
    assert distinct(recs) == (3, 2)
    assert [r["match_id"] for r in distinct_records(recs)] == ["1", "3", "4", "5", "6"]
    assert list(games_for_rating(recs)) == [("A", "B", 1.0), ("B", "A", 1.0), ("A", "B", 1.0), ("A", "B", 1.0)]
    assert len(list(games_for_rating(recs, repeats=True))) == 5
    assert digest_of(recs[3]) is None and digest_of(recs[0]) == "d1"


def test_a_digest_that_is_not_a_string_is_an_error(tmp_path):
    p = tmp_path / "r.jsonl"
    rec = {"match_id": "1", "map": "m", "seed": 0, "p0": "A", "p1": "B", "winner": 0, "reason": "elimination"}
    p.write_text(json.dumps(dict(rec, cycles=1, digest=5)) + "\n")
    with pytest.raises(ResultsError, match="line 1: field 'digest'"):
        read_results(p)
