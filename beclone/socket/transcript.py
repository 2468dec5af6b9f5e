"""Recorded conversations of microRTS's socket protocol: a recording proxy, and the files it writes.

A transcript is a JSON-lines file (gzip-compressed when its name ends in
``.gz``), one object per message line, in the order the lines passed::

    {"from": "server", "line": "JSONSocketWrapperAI: you are client #0"}
    {"from": "client", "line": "budget 100 -1"}
    {"from": "server", "line": "ack"}

:class:`RecordingProxy` listens on a port, forwards every connection to the
real server and keeps what each side said, line by line; a line is recorded
before it is passed on, so an answer never comes before its question. Put it
between microRTS's ``SocketAI`` and a server to see (or keep, as test data)
exactly what they say to each other.
"""

from __future__ import annotations

import gzip
import json
import os
import socket
import threading
from pathlib import Path

from beclone.fsutil import write_atomic
from beclone.socket.channel import Channel, ChannelError

SIDES = ("client", "server")


def read_transcript(path: str | os.PathLike) -> list[tuple[str, str]]:
    """The ``(side, line)`` pairs of a transcript file."""
    p = Path(path)
    opener = gzip.open if p.name.endswith(".gz") else open
    out = []
    with opener(p, "rt", encoding="utf-8") as fh:
        for n, raw in enumerate(fh, 1):
            try:
                o = json.loads(raw)
                side, line = o["from"], o["line"]
            except (json.JSONDecodeError, KeyError, TypeError):
                raise ValueError(f"{p}: line {n} is not a transcript entry {{'from': ..., 'line': ...}}") from None
            if side not in SIDES or not isinstance(line, str):
                raise ValueError(f"{p}: line {n}: 'from' must be client or server and 'line' a string")
            out.append((side, line))
    return out


def write_transcript(path: str | os.PathLike, entries: list[tuple[str, str]]) -> None:
    """Write ``(side, line)`` pairs as a transcript file, atomically."""
    text = "".join(json.dumps({"from": s, "line": line}) + "\n" for s, line in entries)
    data = gzip.compress(text.encode("utf-8"), mtime=0) if str(path).endswith(".gz") else text.encode("utf-8")
    write_atomic(path, data)


class RecordingProxy:
    """Forwards connections from ``listen`` to ``upstream`` and records each one.

    :attr:`conversations` holds one list of ``(side, line)`` pairs per
    connection, in the order the connections came.
    """

    def __init__(self, upstream: tuple[str, int], host: str = "127.0.0.1", port: int = 0):
        self.upstream = upstream
        self._listener = socket.create_server((host, port))
        self.address: tuple[str, int] = self._listener.getsockname()[:2]
        self.conversations: list[list[tuple[str, str]]] = []
        self._lock = threading.Lock()
        self._threads: list[threading.Thread] = []
        self._channels: list[Channel] = []
        self._stop = threading.Event()
        self._accept = threading.Thread(target=self._serve, name="recording-proxy", daemon=True)
        self._accept.start()

    def _serve(self) -> None:
        self._listener.settimeout(0.2)
        while not self._stop.is_set():
            try:
                sock, _ = self._listener.accept()
            except TimeoutError:
                continue
            except OSError:
                return
            client = Channel(sock)
            server = Channel(socket.create_connection(self.upstream))
            record: list[tuple[str, str]] = []
            with self._lock:
                self.conversations.append(record)
                self._channels += [client, server]
            for src, dst, side in ((client, server, "client"), (server, client, "server")):
                t = threading.Thread(target=self._pump, args=(src, dst, side, record), daemon=True)
                t.start()
                self._threads.append(t)

    def _pump(self, src: Channel, dst: Channel, side: str, record: list[tuple[str, str]]) -> None:
        try:
            while True:
                line = src.readline()
                if line is None:
                    break
                with self._lock:
                    record.append((side, line))
                dst.send(line)
        except (OSError, ChannelError):
            pass
        finally:
            dst.close()

    def close(self) -> None:
        """Stop accepting, close every forwarded connection, wait for the pumps."""
        self._stop.set()
        self._listener.close()
        self._accept.join(5)
        with self._lock:
            channels = list(self._channels)
        for c in channels:
            c.close()
        for t in self._threads:
            t.join(5)

    def __enter__(self) -> RecordingProxy:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
