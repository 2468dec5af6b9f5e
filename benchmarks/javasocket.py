"""Socket-protocol games with the reference Java microRTS: its servers, its SocketAI client, and ``beclone serve``.

- :func:`java_server` runs microRTS's ``JSONSocketWrapperAI`` / ``XMLSocketWrapperAI`` (harness
  ``benchmarks/java/SocketServer.java``) on a free port;
- :func:`beclone_server` runs ``beclone serve`` on a free port;
- :func:`socket_game` plays one Java game (harness ``SocketGame.java``) in which a player may be
  ``socket:HOST:PORT[:json|xml]``, microRTS's ``SocketAI``.

Every process is stopped when its ``with`` block ends, whatever happens inside. Java is needed only
by the functions that start it (through :mod:`benchmarks.javaref`).
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

from benchmarks import javaref

HARNESS = ("SocketGame", "SocketServer", "GameRunner")


def free_port() -> int:
    """A port nobody listens on right now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_listening(port: int, proc: subprocess.Popen, timeout: float = 30.0) -> None:
    """Wait until something accepts connections on ``port`` (one probe connection is made and closed)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"the server exited with code {proc.returncode} before listening on {port}")
        try:
            socket.create_connection(("127.0.0.1", port), timeout=1).close()
            return
        except OSError:
            time.sleep(0.05)
    raise TimeoutError(f"nothing listens on port {port} after {timeout:g} s")


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(5)


@contextlib.contextmanager
def java_server(language: str = "json", ai: str = "ai.abstraction.WorkerRush") -> Iterator[int]:
    """microRTS's reference server for ``language`` serving ``ai``; yields its port."""
    cmd_base = javaref.java_command("SocketServer", harness=HARNESS)
    for attempt in range(3):  # the free port may be taken before Java binds it: try another
        port = free_port()
        proc = subprocess.Popen(
            [*cmd_base, "--port", str(port), "--language", language, "--ai", ai],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        try:
            wait_listening(port, proc)
            break
        except BaseException as e:
            _stop(proc)
            if not isinstance(e, RuntimeError) or attempt == 2:
                raise
    try:
        yield port
    finally:
        _stop(proc)


@contextlib.contextmanager
def beclone_server(spec: str, language: str = "json", *extra: str, log: list[str] | None = None) -> Iterator[int]:
    """``beclone serve SPEC`` on a free port; yields the port. ``log`` (a list) collects its stderr lines."""
    cmd = [sys.executable, "-m", "beclone.cli", "serve", spec, "--port", "0", "--language", language, *extra]
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=javaref.ROOT, env=env)
    reader = None
    try:
        first: list[str] = []
        t = threading.Thread(target=lambda: first.append(proc.stdout.readline()), daemon=True)
        t.start()
        t.join(60)
        if not first or " on " not in first[0]:
            raise RuntimeError(f"beclone serve did not start: {first} {proc.stderr.read() if proc.poll() else ''}")
        port = int(first[0].split(" on ", 1)[1].split()[0].rsplit(":", 1)[1])
        sink = log if log is not None else []
        reader = threading.Thread(target=lambda: sink.extend(proc.stderr), daemon=True)
        reader.start()
        yield port
    finally:
        _stop(proc)
        if reader is not None:
            reader.join(5)


def socket_game(
    map_path: str | Path,
    ai0: str,
    ai1: str,
    *,
    max_cycles: int = 3000,
    trace: str | Path | None = None,
    pre_game: int | None = None,
    timeout: float = 300.0,
) -> dict:
    """One Java game (``SocketGame``); an AI is a class name or ``socket:HOST:PORT[:json|xml]``."""
    args = ["--map", str(map_path), "--ai0", ai0, "--ai1", ai1, "--max-cycles", str(max_cycles)]
    if trace is not None:
        args += ["--trace", str(trace)]
    if pre_game is not None:
        args += ["--pre-game", str(pre_game)]
    cmd = javaref.java_command("SocketGame", *args, harness=HARNESS)
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=javaref.ROOT)
    rows = [json.loads(line) for line in proc.stdout.splitlines() if line.startswith("{")]
    if proc.returncode != 0 or not rows:
        raise RuntimeError(f"SocketGame failed ({proc.returncode}): {proc.stderr[-2000:]}")
    return rows[-1]
