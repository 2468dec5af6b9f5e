import json
import re

import pytest

from beclone.tournament.report import load_run, summarize, write_reports
from beclone.tournament.results import ResultsError, ResultStore


def _rec(mid, p0, p1, winner, mp="m1", cycles=100, reason=None, fault_player=-1, illegal=(0, 0)):
    players = [
        {"name": p0, "illegal": illegal[0], "decisions": 10, "mean_decision_ms": 1.0, "max_decision_ms": 3.0},
        {"name": p1, "illegal": illegal[1], "decisions": 30, "mean_decision_ms": 2.0, "max_decision_ms": 5.0},
    ]
    return {
        "match_id": mid,
        "map": mp,
        "seed": 1,
        "p0": p0,
        "p1": p1,
        "winner": winner,
        "reason": reason or ("elimination" if winner >= 0 else "time_limit"),
        "cycles": cycles,
        "fault_player": fault_player,
        "players": players,
    }


RECORDS = [
    _rec("1", "A", "B", 0),
    _rec("2", "B", "A", 1),
    _rec("3", "A", "C", 0, mp="m2", cycles=300),
    _rec("4", "C", "A", -1, mp="m2"),
    _rec("5", "B", "C", 1, reason="crash", fault_player=0, illegal=(4, 1)),
    _rec("6", "C", "B", 0),
]


def test_summary_counts_from_each_seat_and_map():
    s = summarize(RECORDS)
    assert s.order[0] == "A"
    a = s.stats["A"]
    assert (a.line.w, a.line.d, a.line.l, a.line.score) == (3, 1, 0, 0.875)
    assert s.cross[(None, None)][("A", "C")].wdl() == "1-1-0"
    assert s.cross[(None, 0)][("A", "C")].wdl() == "1-0-0"
    assert s.cross[(None, 1)][("A", "C")].wdl() == "0-1-0"
    assert s.cross[("m2", None)][("C", "A")].wdl() == "0-1-1"
    assert ("m2", None) in s.cross and s.cross[("m1", None)].get(("A", "C")) is None
    b = s.stats["B"]
    assert b.crashes == 1 and b.illegal == 4 and s.stats["C"].illegal == 1
    assert b.mean_decision_ms == pytest.approx((10 * 1.0 + 30 * 2.0 + 10 * 1.0 + 30 * 2.0) / 80)
    assert b.decision_ms_max == 5.0 and a.mean_cycles == pytest.approx(150.0)


def test_reports_from_the_results_file_alone(tmp_path):
    with ResultStore(tmp_path / "results.jsonl") as st:
        for r in RECORDS:
            st.append(r)
    paths = write_reports(tmp_path)
    assert {p.name for p in paths} == {"report.md", "report.html", "crosstable.png"}
    md = (tmp_path / "report.md").read_text()
    for section in ("## Configuration", "## Standings", "## Crosstable", "## Reliability", "## Pairings", "### Map m2"):
        assert section in md
    assert "| 1 | A | 4 | ? | 3 | 1 | 0 | 88% |" in md  # records of an older version: no digests, distinct "?"
    assert "Distinct games: unknown: none of the 6 records has a game digest" in md
    html = (tmp_path / "report.html").read_text()
    assert "data:image/png;base64," in html
    assert not re.search(r"(src|href)=\"(https?:)?//", html)  # self-contained
    assert (tmp_path / "crosstable.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_anchor_and_left_over_results(tmp_path):
    with ResultStore(tmp_path / "results.jsonl") as st:
        for r in RECORDS:
            st.append(r)
    (tmp_path / "config.json").write_text(
        json.dumps(
            {
                "match_ids": ["1", "2", "3", "4"],
                "config": {"name": "t", "participants": [{"name": n, "spec": n} for n in "ABC"], "maps": []},
            }
        )
    )
    meta, recs, left_out = load_run(tmp_path)
    assert len(recs) == 4 and left_out == 2
    write_reports(tmp_path, anchor="B")
    md = (tmp_path / "report.md").read_text()
    assert "anchored at B" in md and "(anchor)" in md and "2 results of games not in this schedule" in md
    with pytest.raises(ResultsError, match="--anchor"):
        write_reports(tmp_path, anchor="Z")


def test_missing_results_file(tmp_path):
    with pytest.raises(ResultsError, match="no results file"):
        write_reports(tmp_path)


def _with_digest(rec: dict, digest) -> dict:
    return dict(rec, digest=digest)


def test_repeated_games_are_counted_once_and_weigh_once_in_the_ratings(tmp_path):
    # A beats B five times from seat 0 and five times from seat 1, but these are two games, repeated
    repeated = [_with_digest(_rec(f"a{i}", "A", "B", 0), "g-seat0") for i in range(5)]
    repeated += [_with_digest(_rec(f"b{i}", "B", "A", 1), "g-seat1") for i in range(5)]
    repeated += [_with_digest(_rec("c0", "A", "C", 1), "g-ac"), _with_digest(_rec("c1", "C", "A", 0), "g-ca")]
    s = summarize(repeated)
    ab = s.cross[(None, None)][("A", "B")]
    assert (ab.n, ab.distinct, ab.unknown, ab.wdl()) == (10, 2, 0, "10-0-0")
    assert s.cross[(None, 0)][("A", "B")].distinct == 1
    assert s.stats["A"].line.distinct == 4 and (s.distinct, s.unknown) == (4, 0)
    once = summarize([repeated[0], repeated[5], *repeated[10:]])
    assert s.ratings.rating == pytest.approx(once.ratings.rating)  # ten records of two games weigh two games
    assert s.ratings.ci95 == pytest.approx(once.ratings.ci95)
    assert s.all_repeats and "Every game of this tournament is a repeat" in s.distinct_note()
    assert not once.all_repeats and "Distinct games: 4 of 4." == once.distinct_note()
    with ResultStore(tmp_path / "results.jsonl") as st:
        for r in repeated:
            st.append(r)
    write_reports(tmp_path)
    md = (tmp_path / "report.md").read_text()
    assert "**Every game of this tournament is a repeat**" in md and "stand on 4 games, not 12" in md
    assert "| A | B | 10 | 2 | 10-0-0 | 100% |" in md  # pairings: games and distinct games
    assert "100% 10-0-0 (2 distinct)" in md
    assert "2 distinct" in (tmp_path / "report.html").read_text()


def test_records_with_and_without_digests_mix(tmp_path):
    mixed = [
        _with_digest(_rec("1", "A", "B", 0), "x"),
        _with_digest(_rec("2", "A", "B", 0), "x"),
        _rec("3", "A", "B", 0),
    ]
    mixed.append(_with_digest(_rec("4", "A", "B", 0), None))  # a game that ended outside the game loop
    s = summarize(mixed)
    ab = s.cross[(None, None)][("A", "B")]
    assert (ab.n, ab.distinct, ab.unknown, ab.distinct_text()) == (4, 1, 2, "1 distinct + 2 unknown")
    assert "Distinct games: 1 of 2, and 2 records without a digest" in s.distinct_note()
    assert not s.all_repeats  # unknown games may differ: no claim that everything repeats
