"""The client side of microRTS's socket protocol (the socket:HOST:PORT spec), against recorded Java servers."""

import gzip
import json
import socket
import subprocess
import sys
import threading

import pytest

from beclone.cli import main
from beclone.match import play_match
from beclone.policy import PolicyError, clone_policy, make_policy
from beclone.socket.channel import Channel
from beclone.socket.client import SocketPolicy
from beclone.socket.server import PolicyServer
from beclone.socket.transcript import read_transcript
from tests.conftest import DATA

SOCKET = DATA / "socket"
MAP8 = "8x8/basesWorkers8x8.xml"


class ReplayServer:
    """Plays the server's side of a transcript to one client, checking every client line on the way.

    microRTS's SocketAI says budget and utt twice (from its constructor and from reset()); a policy
    is reset once per game, so the first round is skipped. ``rest`` is what the client never asked.
    """

    def __init__(self, entries, skip_first_round: bool = True):
        self.entries = list(entries)
        if skip_first_round:
            self.entries = self.entries[:1] + self.entries[6:]
        self.mismatches: list[tuple[int, str, str]] = []
        self.rest: list[tuple[str, str]] = []
        self._listener = socket.create_server(("127.0.0.1", 0))
        self.port = self._listener.getsockname()[1]
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self):
        sock, _ = self._listener.accept()
        ch = Channel(sock)
        for i, (side, line) in enumerate(self.entries):
            if side == "server":
                ch.send(line)
                continue
            got = ch.readline(30)
            if got is None:
                self.rest = self.entries[i:]
                break
            if got != line:
                self.mismatches.append((i, line[:80], got[:80]))
                break
        ch.close()
        self._listener.close()

    def join(self):
        self._thread.join(30)


def _trace(path):
    opener = gzip.open if str(path).endswith(".gz") else open
    with opener(path, "rt") as fh:
        return [json.loads(line) for line in fh]


@pytest.mark.parametrize(("language", "cycles", "result"), [("json", 3000, (0, 1430)), ("xml", 300, (-1, 300))])
def test_a_java_server_plays_through_socket_exactly_as_with_javas_socket_ai(tmp_path, language, cycles, result):
    """Against microRTS's recorded JSONSocketWrapperAI / XMLSocketWrapperAI: our client says byte for byte what
    SocketAI said, and the game is the one microRTS played with SocketAI (player 0 wins at 1430 in JSON)."""
    name = f"{language}_java_WR_vs_WR_8x8"
    server = ReplayServer(read_transcript(SOCKET / f"{name}.jsonl.gz"))
    p0 = make_policy(f"socket:127.0.0.1:{server.port}", language=language)
    trace = tmp_path / "t.jsonl"
    r = play_match(MAP8, p0, make_policy("WorkerRush"), max_cycles=cycles, trace=str(trace))
    p0.close()
    server.join()
    assert server.mismatches == []
    assert [line.split()[0] for _, line in server.rest] == ["gameOver", "ack"]  # we never send gameOver
    assert (r.winner, r.cycles, r.fault) == (*result, "")
    assert _trace(trace) == _trace(SOCKET / f"{name}.trace.jsonl.gz")


@pytest.fixture
def beclone_server():
    servers = []

    def start(spec="WorkerRush", language="json"):
        proto = make_policy(spec)
        servers.append(PolicyServer(lambda: clone_policy(proto), "127.0.0.1", 0, language).start())
        return servers[-1].address[1]

    yield start
    for s in servers:
        s.close()


@pytest.mark.parametrize("language", ["json", "xml"])
def test_a_served_bot_plays_the_in_process_game(beclone_server, language):
    port = beclone_server("WorkerRush", language)
    served = play_match(MAP8, make_policy(f"socket:127.0.0.1:{port}", language=language), make_policy("WorkerRush"))
    local = play_match(MAP8, make_policy("WorkerRush"), make_policy("WorkerRush"))
    assert (
        (served.winner, served.cycles, served.players[0].produced) == (local.winner, local.cycles, 25) == (0, 1365, 25)
    )


def test_a_policy_reused_for_another_game_starts_it_afresh(beclone_server, tmp_path):
    p = make_policy(f"socket:127.0.0.1:{beclone_server()}")
    twin = clone_policy(p)
    assert twin is not p and twin.welcome != p.welcome  # a connection of its own: another client number
    traces = []
    for i, policy in enumerate((p, p, twin)):
        traces.append(tmp_path / f"{i}.jsonl")
        play_match(MAP8, policy, make_policy("WorkerRush"), max_cycles=400, trace=str(traces[-1]))
    assert _trace(traces[0]) == _trace(traces[1]) == _trace(traces[2])


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_a_server_that_is_not_there_is_one_clear_error():
    port = _free_port()
    with pytest.raises(PolicyError) as e:
        make_policy(f"socket:127.0.0.1:{port}")
    assert str(e.value) == (
        f"policy 'socket:127.0.0.1:{port}': cannot connect to 127.0.0.1:{port} (Connection refused); "
        "is a server of microRTS's socket protocol listening there?"
    )


@pytest.mark.parametrize(
    "spec", ["socket:", "socket:localhost", "socket:127.0.0.1:0", "socket:127.0.0.1:http", "socket::9"]
)
def test_bad_addresses_are_policy_errors(spec):
    with pytest.raises(PolicyError, match="expected socket:HOST:PORT"):
        make_policy(spec)


def test_a_silent_server_is_an_error_before_the_game():
    with socket.create_server(("127.0.0.1", 0)) as listener:
        port = listener.getsockname()[1]
        with pytest.raises(PolicyError, match="sent no welcome line"):
            SocketPolicy(f"127.0.0.1:{port}", connect_timeout_s=0.3)


class _Scripted:
    """A server that welcomes, acknowledges budget and utt, then answers getAction with ``answer``."""

    def __init__(self, answer):
        self.answer = answer
        self._listener = socket.create_server(("127.0.0.1", 0))
        self.port = self._listener.getsockname()[1]
        threading.Thread(target=self._run, daemon=True).start()

    def _run(self):
        sock, _ = self._listener.accept()
        ch = Channel(sock)
        ch.send("hello")
        while (line := ch.readline()) is not None:
            if line.startswith(("budget", "utt")):
                if line == "utt":
                    ch.readline()
                ch.send("ack")
            elif line.startswith("getAction"):
                ch.readline()
                if self.answer is None:
                    break
                if self.answer != "silence":
                    ch.send(self.answer)
        ch.close()


@pytest.mark.parametrize(
    ("answer", "fault"),
    [
        ("[{oops", "socket:127.0.0.1:{port}: player action message: not JSON"),
        ('[{"unitID":8, "unitAction":{"type":4, "parameter":0}}]', "a produce action (type 4) needs unitType"),
        (None, "socket:127.0.0.1:{port}: the server closed the connection at getAction at t=0"),
        ("silence", "socket:127.0.0.1:{port}: no answer to getAction at t=0 within 0.3 s"),
    ],
)
def test_a_server_that_answers_badly_loses_the_game_with_the_reason(answer, fault):
    server = _Scripted(answer)
    p0 = SocketPolicy(f"127.0.0.1:{server.port}", timeout_s=0.3)
    r = play_match(MAP8, p0, make_policy("WorkerRush"))
    assert (r.winner, r.reason, r.fault_player) == (1, "crash", 0)
    assert fault.format(port=server.port) in r.fault


def test_the_answer_is_completed_with_waits_as_socket_ai_does():
    server = _Scripted('[{"unitID":8, "unitAction":{"type":1, "parameter":3}}]')
    p0 = SocketPolicy(f"127.0.0.1:{server.port}")
    from beclone.engine.maps import load_map
    from beclone.engine.view import View

    gs = load_map(MAP8).new_game()
    view = View(gs, 0)
    p0.reset(0, view)
    assert [(uid, str(a)) for uid, a in p0.act(view)] == [(8, "move(left)"), (6, "wait(10)")]


def test_play_with_an_unreachable_socket_exits_2_with_one_sentence(capsys):
    port = _free_port()
    code = main(["play", MAP8, "--p0", f"socket:127.0.0.1:{port}", "--p1", "WorkerRush"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "\n" not in err and f"cannot connect to 127.0.0.1:{port}" in err


def _tournament(tmp_path, participants):
    lines = ['name = "sock"', "games = 2", "max_cycles = 400", 'maps = ["8x8/basesWorkers8x8.xml"]', "participants = ["]
    lines += [f'  "{p}",' for p in participants] + ["]"]
    path = tmp_path / "t.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_a_tournament_with_an_unreachable_socket_participant_stops_before_any_game(tmp_path, capsys):
    port = _free_port()
    cfg = _tournament(tmp_path, ["WorkerRush", f"socket:127.0.0.1:{port}"])
    out = tmp_path / "out"
    code = main(["tournament", "run", str(cfg), "--out", str(out), "--workers", "0", "--quiet"])
    err = capsys.readouterr().err.strip()
    assert code == 2, err
    assert "\n" not in err and f"cannot connect to 127.0.0.1:{port} (Connection refused)" in err
    assert not (out / "results.jsonl").exists()


def test_a_tournament_plays_a_served_participant(tmp_path, beclone_server, capsys):
    port = beclone_server("WorkerRush")
    cfg = _tournament(tmp_path, ["WorkerRush", f"socket:127.0.0.1:{port}"])
    out = tmp_path / "out"
    assert main(["tournament", "run", str(cfg), "--out", str(out), "--workers", "0", "--quiet"]) == 0
    capsys.readouterr()
    rows = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    local = play_match(MAP8, make_policy("WorkerRush"), make_policy("WorkerRush"), max_cycles=400)
    games = sorted((r["winner"], r["cycles"], r["reason"], r["players"][0]["produced"]) for r in rows)
    assert games == [(local.winner, 400, "time_limit", local.players[0].produced)] * 2


def test_a_vector_env_plays_against_a_served_opponent(beclone_server):
    import numpy as np

    from beclone.env.vector import VecEnv

    port = beclone_server("WorkerRush")
    env = VecEnv(MAP8, num_envs=2, opponent=f"socket:127.0.0.1:{port}", max_cycles=300)
    env.reset()
    idle = np.zeros((2, len(env.representation.action_nvec)), dtype=np.int64)  # the learner does nothing
    done = 0
    for _ in range(250):
        _, _, _, dones, _ = env.step(idle)
        done += int(dones.sum())
    assert done == 2  # both games ended before the cycle limit: the served WorkerRush eliminated the learner


def test_nothing_socket_is_imported_unless_a_socket_spec_is_used():
    code = (
        "import sys; from beclone.policy import make_policy; make_policy('WorkerRush'); "
        "import beclone.cli; beclone.cli.build_parser(); "
        "assert not [m for m in sys.modules if m.startswith('beclone.socket')], sorted(sys.modules)"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


class _FillWithWaits:
    """A policy as microRTS's SocketAI plays it: every own idle unit its answer leaves out waits 10 cycles."""

    def __init__(self, inner):
        self.inner = inner
        self.name = "filled"

    def reset(self, player, view):
        self.player = player
        self.inner.reset(player, view)

    def act(self, view):
        from beclone.engine.actions import wait

        out = list(self.inner.act(view))
        given = {uid for uid, _ in out}
        return out + [(u.id, wait(10)) for u in view.my_units() if u.id not in given and view.is_idle(u)]


def test_a_served_checkpoint_plays_as_in_process_with_socket_ais_waits(tmp_path, beclone_server):
    from beclone.env.global_repr import GlobalRepresentation
    from beclone.learn.checkpoint import save_checkpoint
    from beclone.learn.model import build_network

    rep = GlobalRepresentation(8, 8)
    ckpt = save_checkpoint(
        tmp_path / "c.pt", build_network(rep.observation_shape, rep.action_nvec, "mlp", (16,)), rep.describe()
    )
    port = beclone_server(f"checkpoint:{ckpt}")
    served, local = tmp_path / "served.jsonl", tmp_path / "local.jsonl"
    r = play_match(
        MAP8, make_policy(f"socket:127.0.0.1:{port}"), make_policy("WorkerRush"), max_cycles=500, trace=str(served)
    )
    same = _FillWithWaits(make_policy(f"checkpoint:{ckpt}"))
    play_match(MAP8, same, make_policy("WorkerRush"), max_cycles=500, trace=str(local))
    assert r.fault == "" and r.players[0].decisions == r.cycles
    assert _trace(served) == _trace(local)
