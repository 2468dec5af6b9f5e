"""End to end with the reference Java microRTS: its SocketAI against `beclone serve`, and our client against its servers.

These run Java (the ``java`` fixture: skipped with the reason where it is missing, a failure under CI).
"""

import gzip
import json

import pytest

from beclone.match import play_match
from beclone.policy import make_policy
from tests.conftest import DATA, GOLDEN

MAP8 = "8x8/basesWorkers8x8.xml"


@pytest.fixture
def jsock(java):
    from benchmarks import javasocket

    return javasocket


def _lines(path):
    opener = gzip.open if str(path).endswith(".gz") else open
    with opener(path, "rt") as fh:
        return [json.loads(line) for line in fh]


def test_java_socket_ai_with_beclone_serve_plays_the_in_process_game(jsock, tmp_path):
    """microRTS's SocketAI as player 0, served by `beclone serve WorkerRush`, against microRTS's WorkerRush:
    the golden in-process game, state for state (player 0 wins at cycle 1365)."""
    log: list[str] = []
    with jsock.beclone_server("WorkerRush", "json", log=log) as port:
        trace = tmp_path / "json.jsonl"
        r = jsock.socket_game(
            jsock.javaref.ROOT / "maps" / MAP8,
            f"socket:127.0.0.1:{port}:json",
            "ai.abstraction.WorkerRush",
            trace=trace,
            pre_game=100,
            timeout=120,
        )
    assert (r["winner"], r["cycles"]) == (0, 1365)
    assert _lines(trace) == _lines(GOLDEN / "WR_vs_WR_8x8.jsonl.gz")
    assert any("connected" in line for line in log) and not any("closed" in line and ":" in line for line in log[2:])


def test_java_socket_ai_with_beclone_serve_in_xml(jsock, tmp_path):
    with jsock.beclone_server("WorkerRush", "xml") as port:
        trace = tmp_path / "xml.jsonl"
        r = jsock.socket_game(
            jsock.javaref.ROOT / "maps" / MAP8,
            f"socket:127.0.0.1:{port}:xml",
            "ai.abstraction.WorkerRush",
            max_cycles=80,
            trace=trace,
            timeout=120,
        )
    assert (r["winner"], r["cycles"]) == (-1, 80)
    assert _lines(trace) == _lines(GOLDEN / "WR_vs_WR_8x8.jsonl.gz")[: 1 + 3 * 80]


def test_javas_json_server_loses_the_in_process_game_and_our_client_plays_its_game(jsock, tmp_path):
    """microRTS's JSONSocketWrapperAI rebuilds its units every cycle: with its SocketAI the game ends at 1430, not
    1365. Through our socket: client the same server plays that same game, state for state."""
    with jsock.java_server("json") as port:
        java_trace = tmp_path / "java.jsonl"
        r = jsock.socket_game(
            jsock.javaref.ROOT / "maps" / MAP8,
            f"socket:127.0.0.1:{port}:json",
            "ai.abstraction.WorkerRush",
            trace=java_trace,
            timeout=120,
        )
        ours = tmp_path / "ours.jsonl"
        p0 = make_policy(f"socket:127.0.0.1:{port}")
        result = play_match(MAP8, p0, make_policy("WorkerRush"), trace=str(ours))
        p0.close()
    assert (r["winner"], r["cycles"]) == (0, 1430)
    assert (result.winner, result.cycles, result.fault) == (0, 1430, "")
    assert _lines(ours) == _lines(java_trace) == _lines(DATA / "socket" / "json_java_WR_vs_WR_8x8.trace.jsonl.gz")


def test_our_client_with_javas_xml_server(jsock, tmp_path):
    with jsock.java_server("xml") as port:
        ours = tmp_path / "ours.jsonl"
        p0 = make_policy(f"socket:127.0.0.1:{port}", language="xml")
        result = play_match(MAP8, p0, make_policy("WorkerRush"), max_cycles=60, trace=str(ours))
        p0.close()
    assert (result.winner, result.cycles, result.fault) == (-1, 60, "")
    recorded = _lines(DATA / "socket" / "xml_java_WR_vs_WR_8x8.trace.jsonl.gz")
    assert _lines(ours) == recorded[: 1 + 3 * 60]
