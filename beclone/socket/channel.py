"""Line-oriented messages over a TCP socket, as microRTS's ``BufferedReader.readLine`` and ``PrintWriter`` use them.

A message is one line of UTF-8 text ended by ``\\n`` (a ``\\r\\n`` ending is
accepted). :meth:`Channel.ready` is Java's ``BufferedReader.ready()``: whether
a read would find data without waiting, which microRTS's client uses to skip
the server's extra welcome and acknowledgement lines.
"""

from __future__ import annotations

import select
import socket

#: the longest line accepted (a 128x128 state is about 1 MB)
MAX_LINE = 16 * 1024 * 1024


class ChannelError(ConnectionError):
    """The other side sent something that is not a line of text (too long, not UTF-8)."""


class Channel:
    """One connected socket, read and written a line at a time."""

    def __init__(self, sock: socket.socket, max_line: int = MAX_LINE):
        self.sock = sock
        self.max_line = max_line
        self._buf = bytearray()
        self._eof = False
        try:
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        except OSError:
            pass

    def send(self, *lines: str) -> None:
        """Send lines (each gets its ``\\n``) in one write."""
        self.sock.sendall("".join(line + "\n" for line in lines).encode("utf-8"))

    def readline(self, timeout: float | None = None) -> str | None:
        """The next line without its ending, or None at the end of the stream.

        Raises ``TimeoutError`` when no complete line arrives within ``timeout``
        seconds (None: wait for ever), :class:`ChannelError` on a line that is
        too long or not UTF-8.
        """
        self.sock.settimeout(timeout)
        while True:
            i = self._buf.find(b"\n")
            if i >= 0:
                raw = bytes(self._buf[:i])
                del self._buf[: i + 1]
                return self._decode(raw[:-1] if raw.endswith(b"\r") else raw)
            if len(self._buf) > self.max_line:
                raise ChannelError(f"a line longer than {self.max_line} bytes")
            if self._eof:
                if self._buf:  # a last line without its ending
                    raw = bytes(self._buf)
                    self._buf.clear()
                    return self._decode(raw)
                return None
            try:
                chunk = self.sock.recv(65536)
            except TimeoutError:
                raise TimeoutError(f"no message within {timeout:g} s") from None
            if not chunk:
                self._eof = True
            else:
                self._buf += chunk

    def ready(self) -> bool:
        """Whether data is waiting to be read (Java's ``BufferedReader.ready``)."""
        if self._buf:
            return True
        if self._eof:
            return False
        try:
            readable, _, _ = select.select([self.sock], [], [], 0)
        except (OSError, ValueError):
            return False
        return bool(readable)

    def drain(self, timeout: float | None = None) -> None:
        """Read and drop every line that is already waiting."""
        while self.ready():
            if self.readline(timeout) is None:
                return

    def close(self) -> None:
        try:
            self.sock.shutdown(socket.SHUT_RDWR)
        except OSError:
            pass
        self.sock.close()

    def _decode(self, raw: bytes) -> str:
        try:
            return raw.decode("utf-8")
        except UnicodeDecodeError as e:
            raise ChannelError(f"a line that is not UTF-8 text ({e})") from None
