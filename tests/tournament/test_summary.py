"""Summaries of result records: standings, crosstables by map and seat, distinct games."""

import pytest

from beclone.tournament.summary import summarize
from tests.tournament.test_report import RECORDS, _rec, _with_digest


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
