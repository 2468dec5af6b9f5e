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
    assert "| 1 | A | 4 | 3 | 1 | 0 | 88% |" in md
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
