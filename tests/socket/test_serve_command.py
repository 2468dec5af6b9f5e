"""`beclone serve`: the command a Java tournament's SocketAI connects to."""

import os
import signal
import socket
import subprocess
import sys
import threading

import pytest

from beclone.cli import main
from beclone.engine.maps import load_map
from beclone.engine.serialize import read_actions, state_json, utt_json
from beclone.engine.units import unit_type_table
from beclone.socket.channel import Channel


def _start(*args: str) -> tuple[subprocess.Popen, int]:
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    cmd = [sys.executable, "-m", "beclone.cli", "serve", *args, "--port", "0"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    first: list[str] = []
    t = threading.Thread(target=lambda: first.append(proc.stdout.readline()), daemon=True)
    t.start()
    t.join(60)
    if not first or " on " not in first[0]:
        proc.kill()
        pytest.fail(f"beclone serve did not start: {first}")
    return proc, int(first[0].split(" on ", 1)[1].split()[0].rsplit(":", 1)[1])


def test_serve_answers_a_client_and_stops_cleanly_on_a_kill():
    proc, port = _start("WorkerRush", "--seed", "3")
    try:
        ch = Channel(socket.create_connection(("127.0.0.1", port), timeout=10))
        assert ch.readline(10) == "BeClone serving WorkerRush: you are client #0"
        ch.send("budget 100 -1")
        assert ch.readline(10) == "ack"
        ch.send("utt", utt_json(unit_type_table(2)))
        assert ch.readline(10) == "ack"
        ch.send("getAction 0", state_json(load_map("8x8/basesWorkers8x8.xml").new_game()))
        assert [str(a) for _, a in read_actions(ch.readline(10))] == ["produce(up,Worker)", "move(left)"]
        ch.close()
    finally:
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=20)
    assert proc.returncode == 0, err
    assert out.strip().endswith("stopped after 1 connection(s)")
    assert "client #0 (127.0.0.1:" in err and "connected" in err


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["serve", "NoSuchBot"], "unknown policy 'NoSuchBot'"),
        (["serve", "WorkerRush", "--port", "70000"], "--port 70000: expected a port number 0..65535"),
        (["serve", "WorkerRush", "--arg", "oops"], "--arg 'oops': expected KEY=VALUE"),
        (["serve", "WorkerRush", "--arg", "speed=3"], "bad arguments"),
    ],
)
def test_bad_arguments_exit_2_with_one_sentence(capsys, argv, fragment):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and fragment in err


def test_a_port_in_use_exits_2(capsys):
    with socket.create_server(("127.0.0.1", 0)) as busy:
        port = busy.getsockname()[1]
        assert main(["serve", "WorkerRush", "--port", str(port)]) == 2
    err = capsys.readouterr().err.strip()
    assert f"cannot listen on 127.0.0.1:{port}" in err
