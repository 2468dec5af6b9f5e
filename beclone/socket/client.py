"""A bot served over microRTS's socket protocol, as a policy: the ``socket:HOST:PORT`` spec.

:class:`SocketPolicy` is our side of microRTS's ``ai.socket.SocketAI``: it
connects to any server of the protocol (microRTS's ``JSONSocketWrapperAI`` or
``XMLSocketWrapperAI`` serving a Java bot, ``beclone serve``, or someone
else's), and says to it what ``SocketAI`` says, in the same bytes:

- on :meth:`reset`, ``budget TIME ITERATIONS`` and ``utt`` with the game's
  unit-type table (the conflict policy included), each answered by one line;
- on every :meth:`act`, ``getAction PLAYER`` and the state the view shows,
  answered by the player action; own idle units the answer leaves out get
  ``wait(10)``, as ``SocketAI`` gives them.

It connects when it is built, so a server that is not there is a
:class:`~beclone.policy.PolicyError` before any game starts; :meth:`clone`
opens a new connection, as ``SocketAI.clone`` does. An answer that does not
come within ``timeout_s`` seconds, a closed connection or a malformed answer
raise :class:`SocketPolicyError` from ``act``, which the match loop records as
the player's crash.

    beclone play 8x8/basesWorkers8x8.xml --p0 socket:127.0.0.1:9898 --p1 WorkerRush

Nothing here needs Java: whatever answers on the port plays.
"""

from __future__ import annotations

import socket
import weakref

from beclone.engine.actions import UnitAction, wait
from beclone.engine.serialize import (
    LANGUAGES,
    MessageError,
    conflict_policy_of,
    read_actions,
    state_json,
    state_xml,
    utt_json,
    utt_xml,
)
from beclone.engine.view import View
from beclone.errors import BecloneError
from beclone.policy import Policy, PolicyError
from beclone.socket.channel import Channel, ChannelError

__all__ = ["SocketPolicy", "SocketPolicyError", "parse_address"]


class SocketPolicyError(BecloneError, RuntimeError):
    """The server did not answer as the protocol says (closed, timed out, malformed)."""


def parse_address(address: str, spec: str = "") -> tuple[str, int]:
    """``HOST:PORT`` (or ``[IPv6]:PORT``) as (host, port); a PolicyError names the spec otherwise."""
    what = spec or f"socket:{address}"
    host, sep, port = str(address).rpartition(":")
    if host.startswith("[") and host.endswith("]"):
        host = host[1:-1]
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise PolicyError(
            f"policy {what!r}: expected socket:HOST:PORT with a port 1..65535, e.g. socket:127.0.0.1:9898"
        )
    return host, int(port)


class SocketPolicy(Policy):
    """A policy whose decisions come from a server of microRTS's socket protocol."""

    def __init__(
        self,
        address: str = "127.0.0.1:9898",
        language: str = "json",
        time_budget_ms: int = 100,
        iterations_budget: int = -1,
        timeout_s: float = 60.0,
        connect_timeout_s: float = 5.0,
        include_constants: bool = True,
    ):
        super().__init__()
        if language not in LANGUAGES:
            raise PolicyError(
                f"policy 'socket:{address}': language must be one of {', '.join(LANGUAGES)}, not {language!r}"
            )
        self.host, self.port = parse_address(address)
        self.address = address
        self.name = f"socket:{address}"
        self.language = language
        self.time_budget_ms = int(time_budget_ms)
        self.iterations_budget = int(iterations_budget)
        self.timeout_s = float(timeout_s)
        self.connect_timeout_s = float(connect_timeout_s)
        self.include_constants = bool(include_constants)
        self.welcome = ""
        self._channel = self._connect()
        self._finalizer = weakref.finalize(self, self._channel.close)

    # ------------------------------------------------------------ connection
    def _connect(self) -> Channel:
        try:
            sock = socket.create_connection((self.host, self.port), timeout=self.connect_timeout_s)
        except OSError as e:
            reason = e.strerror or type(e).__name__
            raise PolicyError(
                f"policy {self.name!r}: cannot connect to {self.host}:{self.port} ({reason}); "
                "is a server of microRTS's socket protocol listening there?"
            ) from None
        channel = Channel(sock)
        try:
            line = channel.readline(self.connect_timeout_s)
            if line is None:
                raise ConnectionError("it closed the connection")
            channel.drain(self.connect_timeout_s)  # SocketAI skips every welcome line that is waiting
        except (OSError, ChannelError) as e:
            channel.close()
            raise PolicyError(
                f"policy {self.name!r}: {self.host}:{self.port} sent no welcome line ({e}); "
                "is it a server of microRTS's socket protocol?"
            ) from None
        self.welcome = line
        return channel

    def close(self) -> None:
        """Close the connection (the server sees the client go)."""
        self._finalizer()

    def clone(self) -> SocketPolicy:
        return SocketPolicy(
            self.address,
            self.language,
            self.time_budget_ms,
            self.iterations_budget,
            self.timeout_s,
            self.connect_timeout_s,
            self.include_constants,
        )

    def _exchange(self, *lines: str, what: str) -> str:
        try:
            self._channel.send(*lines)
            answer = self._channel.readline(self.timeout_s)
        except TimeoutError:
            raise SocketPolicyError(f"{self.name}: no answer to {what} within {self.timeout_s:g} s") from None
        except (OSError, ChannelError) as e:
            raise SocketPolicyError(f"{self.name}: the connection failed at {what} ({e})") from None
        if answer is None:
            raise SocketPolicyError(f"{self.name}: the server closed the connection at {what}")
        return answer

    # ---------------------------------------------------------------- policy
    def reset(self, player: int, view: View) -> None:
        super().reset(player, view)
        self._exchange(f"budget {self.time_budget_ms} {self.iterations_budget}", what="budget")
        self._channel.drain(self.timeout_s)
        table = utt_json if self.language == "json" else utt_xml
        self._exchange("utt", table(view.utt, conflict_policy_of(view)), what="utt")
        self._channel.drain(self.timeout_s)

    def act(self, view: View) -> list[tuple[int, UnitAction]]:
        state = (state_json if self.language == "json" else state_xml)(view, self.include_constants)
        answer = self._exchange(f"getAction {self.player}", state, what=f"getAction at t={view.time}")
        try:
            actions = read_actions(answer, self.language, view.utt)
        except MessageError as e:
            raise SocketPolicyError(f"{self.name}: {e}") from None
        given = {uid for uid, _ in actions}
        for u in view.my_units():
            if u.id not in given and view.is_idle(u):
                actions.append((u.id, wait(10)))
        return actions
