"""The server side of microRTS's socket protocol (beclone.socket.server), from recorded Java transcripts."""

import gzip
import json
import logging
import socket
import threading

import pytest

from beclone.engine.actions import parse_action
from beclone.engine.maps import load_map
from beclone.engine.serialize import read_actions, state_json, utt_json
from beclone.engine.units import unit_type_table
from beclone.policy import clone_policy, make_policy
from beclone.socket.channel import Channel
from beclone.socket.server import PolicyServer
from beclone.socket.transcript import read_transcript
from tests.conftest import DATA, GOLDEN

SOCKET = DATA / "socket"
UTT = utt_json(unit_type_table(2), 1)
STATE0 = state_json(load_map("8x8/basesWorkers8x8.xml").new_game())


@pytest.fixture
def serve():
    """Start a PolicyServer on a free port: serve(spec, language) -> server; all are closed afterwards."""
    servers = []

    def start(spec="WorkerRush", language="json", **kwargs):
        proto = make_policy(spec)
        made = []

        def make():
            made.append(clone_policy(proto))
            return made[-1]

        s = PolicyServer(make, "127.0.0.1", 0, language, **kwargs).start()
        s.made = made
        servers.append(s)
        return s

    yield start
    for s in servers:
        s.close()


@pytest.fixture
def log(caplog):
    caplog.set_level(logging.INFO, logger="beclone.socket")
    return caplog


def connect(server) -> Channel:
    ch = Channel(socket.create_connection(server.address, timeout=5))
    welcome = ch.readline(5)
    assert welcome.startswith("BeClone serving")
    return ch


def ask(ch: Channel, *lines: str) -> str | None:
    ch.send(*lines)
    return ch.readline(10)


def closed(ch: Channel) -> bool:
    """True once the server has closed the connection (the end of the stream)."""
    try:
        return ch.readline(10) is None
    except ConnectionResetError:
        return True


def replay(ch: Channel, entries) -> None:
    """Send the client's lines of a transcript; every server line must be what the server answers."""
    for n, (side, line) in enumerate(entries[1:], 2):
        if side == "client":
            ch.send(line)
        else:
            assert ch.readline(10) == line, f"transcript line {n}"


@pytest.mark.parametrize("language", ["json", "xml"])
def test_java_socket_ai_conversation_replays_exactly(serve, language):
    """microRTS's SocketAI, recorded against beclone serve: the same answers, which are the golden game's actions."""
    entries = read_transcript(SOCKET / f"{language}_beclone_WR_vs_WR_8x8.jsonl.gz")
    server = serve("WorkerRush", language)
    ch = connect(server)
    replay(ch, entries)
    ch.close()
    answers = [entries[i + 2][1] for i in range(len(entries) - 2) if entries[i][1].startswith("getAction")]
    with gzip.open(GOLDEN / "WR_vs_WR_8x8.jsonl.gz", "rt") as fh:
        gold = [json.loads(line) for line in fh]
    golden = [[(uid, parse_action(a)) for uid, a in r["actions"]] for r in gold if r.get("issue_player") == 0]
    assert len(answers) == len(golden) == 1365
    for t, (a, g) in enumerate(zip(answers, golden)):
        assert read_actions(a, language) == g, f"t={t}"


def test_javas_reference_server_answers_like_a_bot_that_forgets_every_cycle(serve):
    """JSONSocketWrapperAI rebuilds every unit from each message, so its WorkerRush loses its orders each cycle.

    A client that sends the table again before every state makes ours start afresh each cycle too: then
    its answers are the Java server's, all 1430 of them.
    """
    entries = read_transcript(SOCKET / "json_java_WR_vs_WR_8x8.jsonl.gz")
    ch = connect(serve("WorkerRush"))
    n = 0
    for i in range(len(entries) - 2):
        if entries[i][1].startswith("getAction"):
            assert ask(ch, "utt", UTT) == "ack"
            assert ask(ch, entries[i][1], entries[i + 1][1]) == entries[i + 2][1], f"answer {n}"
            n += 1
    assert n == 1430


def test_several_clients_at_once_each_with_its_own_policy(serve):
    entries = read_transcript(SOCKET / "json_beclone_WR_vs_WR_8x8.jsonl.gz")
    server = serve("WorkerRush")
    chans = [connect(server) for _ in range(3)]
    bad = connect(server)
    errors = []

    def run(ch):
        try:
            replay(ch, entries)
        except BaseException as e:  # reported below
            errors.append(e)

    threads = [threading.Thread(target=run, args=(ch,)) for ch in chans]
    for t in threads:
        t.start()
    assert ask(bad, "getAction 0", STATE0) is None  # one failing client meanwhile: closed, the others go on
    for t in threads:
        t.join(60)
    assert not errors
    assert len(server.made) == 4 and len({id(p) for p in server.made}) == 4


def test_each_game_resets_the_policy_and_the_seed_gives_the_view_seed(serve):
    server = serve("tests.socket.bots:Counter", seed=7)
    ch = connect(server)
    assert ask(ch, "budget 100 -1") == "ack"
    assert ask(ch, "utt", UTT) == "ack"
    first = read_actions(ask(ch, "getAction 1", STATE0))
    assert [str(a) for _, a in first] == ["wait(101)", "wait(101)"]
    again = read_actions(ask(ch, "getAction 1", STATE0.replace('"time":0', '"time":1')))
    assert [str(a) for _, a in again] == ["wait(102)", "wait(102)"]
    assert ask(ch, "gameOver 1") == "ack"
    second = read_actions(ask(ch, "getAction 1", STATE0))
    assert [str(a) for _, a in second] == ["wait(203)", "wait(203)"]
    (policy,) = server.made
    assert policy.player == 1 and policy.rng.random() == __import__("random").Random(7 * 2 + 2).random()


def test_a_client_that_asks_for_both_players_gets_a_policy_for_each(serve):
    server = serve("tests.socket.bots:Counter")
    ch = connect(server)
    assert ask(ch, "utt", UTT) == "ack"

    def waits(player, t):
        answer = ask(ch, f"getAction {player}", STATE0.replace('"time":0', f'"time":{t}'))
        return {str(a) for _, a in read_actions(answer)}

    assert [waits(p, t) for t in (0, 1) for p in (0, 1)] == [{"wait(101)"}, {"wait(101)"}, {"wait(102)"}, {"wait(102)"}]
    assert ask(ch, "gameOver 0") == "ack"
    assert waits(1, 0) == {"wait(203)"}
    assert len(server.made) == 2 and [(q.player, q.resets) for q in server.made] == [(0, 1), (1, 2)]


@pytest.mark.parametrize(
    ("lines", "logged"),
    [
        (["getAction x"], "malformed message 'getAction x' (expected 'getAction PLAYER')"),
        (["budget 100"], "malformed message 'budget 100'"),
        (["hello"], "unknown message 'hello' (expected budget, utt, preGameAnalysis, getAction, gameOver or end)"),
        ([""], "unknown message ''"),
        (["getAction 0", STATE0], "getAction before the unit-type table"),
        (["utt", "{oops"], "unit-type table message: not JSON"),
        (["utt", UTT, "getAction 0", "{}"], "state message: missing field 'pgs'"),
        (["utt", UTT, "getAction 0", "<rts.GameState time='0'/>"], "serve with --language xml"),
        (["utt", UTT, "getAction 5", STATE0], "getAction for player 5, but the state has players 0..1"),
        (["utt", UTT, "getAction 0"], "disconnected before sending the state after 'getAction'"),
        (["utt", UTT, 'preGameAnalysis 100 "dir"', "[]"], "state message: expected a JSON object"),
        (["utt", UTT, "getAction 0", STATE0.replace('"x":2', '"x":20')], "is off the 8x8 map"),
        (["end"], "sent end; connection closed"),
    ],
)
def test_bad_messages_are_logged_and_close_that_connection_only(serve, log, lines, logged):
    server = serve("WorkerRush")
    ch = connect(server)
    for line in lines[:-1]:
        ch.send(line)
        if line in ("utt",) or line.startswith(("getAction", "preGameAnalysis")):
            continue
        assert ch.readline(10) is not None
    ch.send(lines[-1])
    if lines[-1] == "getAction 0" and len(lines) == 3:
        ch.sock.shutdown(socket.SHUT_WR)  # the client goes away in the middle of its message
    assert closed(ch)
    assert any(logged in r.getMessage() for r in log.records), [r.getMessage() for r in log.records]
    other = connect(server)  # the server goes on
    assert ask(other, "utt", UTT) == "ack"
    assert read_actions(ask(other, "getAction 0", STATE0))


def test_a_client_that_disconnects_mid_game_is_logged(serve, log):
    server = serve("WorkerRush")
    ch = connect(server)
    assert ask(ch, "utt", UTT) == "ack"
    assert ask(ch, "getAction 0", STATE0)
    ch.close()
    other = connect(server)
    assert ask(other, "utt", UTT) == "ack"
    other.close()
    server.close()
    msgs = [r.getMessage() for r in log.records]
    assert any("disconnected mid-game (last state at t=0)" in m for m in msgs), msgs


@pytest.mark.parametrize(
    ("spec", "logged"),
    [
        ("tests.socket.bots:CrashAt3", "the policy's act() raised RuntimeError at t=3: boom"),
        ("tests.socket.bots:Garbage", "the policy's act() returned ('not a unit', 'move(left)') at t=3"),
    ],
)
def test_a_policy_that_fails_closes_its_connection(serve, log, spec, logged):
    server = serve(spec)
    ch = connect(server)
    assert ask(ch, "utt", UTT) == "ack"
    for t in range(3 if "Crash" in spec else 0):
        assert ask(ch, "getAction 0", STATE0.replace('"time":0', f'"time":{t}')) == "[]"
    ch.send("getAction 0", STATE0.replace('"time":0', '"time":3'))
    assert closed(ch)
    assert any(logged in r.getMessage() for r in log.records), [r.getMessage() for r in log.records]
    assert ask(connect(server), "budget 100 -1") == "ack"


def test_actions_for_units_not_the_players_are_left_out_and_logged(serve, log):
    ch = connect(serve("tests.socket.bots:Trespasser"))
    assert ask(ch, "utt", UTT) == "ack"
    answer = read_actions(ask(ch, "getAction 0", STATE0))
    assert [(uid, str(a)) for uid, a in answer] == [(6, "wait(7)"), (8, "wait(7)")]
    msgs = [r.getMessage() for r in log.records]
    assert any("left out 4 action(s) at t=0" in m and "12345:move(right)" in m for m in msgs), msgs


def test_a_slow_policy_is_logged_against_the_budget(serve, log, monkeypatch):
    import time

    server = serve("WorkerRush")
    ch = connect(server)
    assert ask(ch, "budget 1 -1") == "ack"
    assert ask(ch, "utt", UTT) == "ack"
    (policy,) = server.made
    act = policy.act
    monkeypatch.setattr(policy, "act", lambda view: time.sleep(0.01) or act(view))
    assert read_actions(ask(ch, "getAction 0", STATE0))
    assert any("over the 1 ms budget" in r.getMessage() for r in log.records)


def test_close_ends_every_connection(serve):
    server = serve("WorkerRush")
    chans = [connect(server) for _ in range(2)]
    server.close()
    assert all(closed(ch) for ch in chans)
    with pytest.raises(OSError):
        socket.create_connection(server.address, timeout=1)
