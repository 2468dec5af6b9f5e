"""Serve a policy over microRTS's socket protocol: the server that ``ai.socket.SocketAI`` connects to.

One line per message; after the server's welcome line the client leads and the
server answers each message with one line:

========================================  =====================================
 client                                    server
========================================  =====================================
 (connects)                                a welcome line
 ``budget TIME_MS ITERATIONS``             ``ack``; the next getAction starts a game
 ``utt`` then the unit-type table          ``ack``
 ``preGameAnalysis MS ["DIR"]`` + state    ``ack``
 ``getAction PLAYER`` then the state       the player action
 ``gameOver WINNER``                       ``ack``; the next getAction starts a game
 ``end``                                   closes this connection
========================================  =====================================

Each connection gets its own policy, cloned from the one the server was
started with (one per player, for a client that asks for both), and its own :class:`~beclone.engine.serialize.GameMirror`: the
states of one game update one game state, so units, their pending actions and
issue times keep their identity from cycle to cycle and the policy plays as
it does in-process. The policy is reset at the first ``getAction`` of every
game, with the view seed that ``beclone play --seed`` gives it
(:func:`beclone.match.player_seed`, the one rule of every face).

Failures (a malformed or unknown message, a message before the unit-type
table, a policy that raises or returns something that is not a list of
``(unit_id, UnitAction)`` pairs) are logged as one line on the
``beclone.socket`` logger, and that connection is closed, which is what
microRTS's own wrappers do on an error; the client's ``getAction`` then
fails. A client that goes away mid-game is logged too. Other connections go
on. Actions the policy gives to units that are not its own, or to produce a
type the table lacks, are left out of the reply (microRTS's client would stop
the whole game on them) and logged.

Where microRTS's reference servers differ: ``JSONSocketWrapperAI`` shares one
AI instance between all its clients and reads the unit-type table's
``harvestTime`` from its ``produceTime`` field; both reference servers ignore
unknown messages (the client then waits for ever) and stop the whole process
on ``end``.
"""

from __future__ import annotations

import logging
import socket
import threading
import time
from collections.abc import Callable
from typing import Any

from beclone.engine.actions import PRODUCE, UnitAction
from beclone.engine.serialize import (
    LANGUAGES,
    GameMirror,
    MessageError,
    actions_json,
    actions_xml,
    read_state,
    read_utt,
)
from beclone.match import player_seed
from beclone.policy import PolicyLike, policy_name
from beclone.socket.channel import Channel, ChannelError

log = logging.getLogger("beclone.socket")


class _Failure(Exception):
    """The protocol failed on this connection: log the message, close the connection."""


class _End(Exception):
    """The client asked to end the connection."""


class PolicyServer:
    """A listening socket that serves one policy to every client that connects.

    ``make`` builds the policy for each new connection. ``port=0`` lets the
    system choose a free port; :attr:`address` says which. Use
    :meth:`serve_forever` (blocks) or :meth:`start` (a background thread), and
    :meth:`close` to stop.
    """

    def __init__(
        self,
        make: Callable[[], PolicyLike],
        host: str = "127.0.0.1",
        port: int = 9898,
        language: str = "json",
        seed: int = 0,
        name: str = "",
    ):
        if language not in LANGUAGES:
            raise ValueError(f"language must be one of {', '.join(LANGUAGES)}, not {language!r}")
        self.make = make
        self.language = language
        self.seed = seed
        self.name = name
        self._listener = socket.create_server((host, port))
        self.address: tuple[str, int] = self._listener.getsockname()[:2]
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._sessions: set[_Session] = set()
        self._count = 0
        self._thread: threading.Thread | None = None

    def serve_forever(self) -> None:
        """Accept clients until :meth:`close`; each one is served in its own thread."""
        self._listener.settimeout(0.2)
        while not self._stop.is_set():
            try:
                sock, peer = self._listener.accept()
            except TimeoutError:
                continue
            except OSError:
                if self._stop.is_set():
                    return
                raise
            with self._lock:
                number = self._count
                self._count += 1
                session = _Session(self, sock, peer, number)
                self._sessions.add(session)
            session.start()

    def start(self) -> PolicyServer:
        """Serve in a background thread; returns self."""
        self._thread = threading.Thread(target=self.serve_forever, name="beclone-serve", daemon=True)
        self._thread.start()
        return self

    def close(self) -> None:
        """Stop accepting, close every connection, wait for the threads."""
        self._stop.set()
        self._listener.close()
        if self._thread is not None:
            self._thread.join(5)
        with self._lock:
            sessions = list(self._sessions)
        for s in sessions:
            s.channel.close()
        for s in sessions:
            s.join(5)

    @property
    def clients(self) -> int:
        """How many connections were accepted so far."""
        return self._count

    def _done(self, session: _Session) -> None:
        with self._lock:
            self._sessions.discard(session)

    def __enter__(self) -> PolicyServer:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


class _Session(threading.Thread):
    """One client: its policy, its mirrored game and the protocol's state."""

    def __init__(self, server: PolicyServer, sock: socket.socket, peer: Any, number: int):
        super().__init__(name=f"beclone-serve-client-{number}", daemon=True)
        self.server = server
        self.channel = Channel(sock)
        self.who = f"client #{number} ({peer[0]}:{peer[1]})"
        self.number = number
        self.language = server.language
        self.policies: dict[int, PolicyLike] = {}  # per player asked for (one, with microRTS's SocketAI)
        self.mirror: GameMirror | None = None
        self.budget_ms = 100
        self.started: set[int] = set()  # players whose policy was reset for the current game
        self.in_game = False

    # ------------------------------------------------------------ the loop
    def run(self) -> None:
        try:
            log.info("%s connected", self.who)
            first = self.server.make()
            self.policies[-1] = first  # given to the first player asked for
            self.channel.send(
                f"BeClone serving {self.server.name or policy_name(first)}: you are client #{self.number}"
            )
            while True:
                line = self.channel.readline()
                if line is None:
                    self._gone()
                    return
                self._handle(line)
        except _End:
            log.info("%s sent end; connection closed", self.who)
        except _Failure as f:
            log.error("%s: %s; connection closed", self.who, f)
        except ChannelError as e:
            log.error("%s: sent %s; connection closed", self.who, e)
        except OSError as e:
            if not self.server._stop.is_set():
                log.error("%s: connection failed (%s); connection closed", self.who, e)
        except Exception:
            log.exception("%s: internal error; connection closed", self.who)
        finally:
            self.channel.close()
            self.server._done(self)

    def _gone(self) -> None:
        if self.in_game:
            t = self.mirror.gs.time if self.mirror is not None and self.mirror.gs is not None else 0
            log.warning("%s disconnected mid-game (last state at t=%d); connection closed", self.who, t)
        else:
            log.info("%s disconnected", self.who)

    def _read(self, what: str) -> str:
        line = self.channel.readline()
        if line is None:
            raise _Failure(f"disconnected before sending {what}")
        return line

    def _handle(self, line: str) -> None:
        words = line.split()
        cmd = words[0] if words else ""
        if cmd == "budget":
            t, i = self._ints(words, 2, "budget TIME_MS ITERATIONS", line)
            self.budget_ms = t
            self._new_game()
            self.channel.send("ack")
        elif cmd == "utt":
            text = self._read("the unit-type table after 'utt'")
            utt, policy = self._parse(read_utt, text)
            self.mirror = GameMirror(utt, policy, self.server.seed)
            self._new_game()
            self.channel.send("ack")
        elif cmd == "preGameAnalysis":
            self._ints(words[:2], 1, 'preGameAnalysis MILLISECONDS ["FOLDER"]', line)
            text = self._read("the state after 'preGameAnalysis'")
            self._parse(read_state, text, self._utt("preGameAnalysis"))
            self.channel.send("ack")
        elif cmd == "getAction":
            (player,) = self._ints(words, 1, "getAction PLAYER", line)
            text = self._read("the state after 'getAction'")
            self.channel.send(self._act(player, text))
        elif cmd == "gameOver":
            self._ints(words, 1, "gameOver WINNER", line)
            self._new_game()
            self.channel.send("ack")
        elif cmd == "end":
            raise _End()
        else:
            raise _Failure(
                f"unknown message {line[:60]!r} (expected budget, utt, preGameAnalysis, getAction, gameOver or end)"
            )

    def _new_game(self) -> None:
        """The next getAction starts a game: every player's policy is reset then."""
        self.started.clear()
        self.in_game = False

    def _policy(self, player: int) -> PolicyLike:
        p = self.policies.get(player)
        if p is None:
            p = self.policies.pop(-1, None) or self.server.make()
            self.policies[player] = p
        return p

    # --------------------------------------------------------- messages
    def _ints(self, words: list[str], n: int, form: str, line: str) -> list[int]:
        try:
            if len(words) != n + 1:
                raise ValueError
            return [int(w) for w in words[1:]]
        except ValueError:
            raise _Failure(f"malformed message {line[:60]!r} (expected {form!r})") from None

    def _utt(self, cmd: str):
        if self.mirror is None:
            raise _Failure(f"{cmd} before the unit-type table (a client sends 'utt' first)")
        return self.mirror.utt

    def _parse(self, reader: Callable, text: str, *args: Any) -> Any:
        try:
            return reader(text, self.language, *args)
        except MessageError as e:
            other = {"json": ("<", "xml"), "xml": ("{", "json")}[self.language]
            hint = ""
            if text.lstrip().startswith(other[0]):
                hint = f" (the client speaks {other[1].upper()}: serve with --language {other[1]})"
            raise _Failure(f"{e}{hint}") from None

    def _act(self, player: int, text: str) -> str:
        utt = self._utt("getAction")
        msg = self._parse(read_state, text, utt)
        mirror = self.mirror
        if not (0 <= player < len(msg.resources)):
            raise _Failure(f"getAction for player {player}, but the state has players 0..{len(msg.resources) - 1}")
        try:
            new_game = mirror.update(msg)
        except MessageError as e:
            raise _Failure(str(e)) from None
        seed = self.server.seed
        view = mirror.view(player, player_seed(seed, player))
        if new_game:
            self.started.clear()
        policy = self._policy(player)
        if player not in self.started:
            try:
                policy.reset(player, view)
            except Exception as e:
                raise _Failure(f"the policy's reset() raised {type(e).__name__}: {e}") from None
            self.started.add(player)
            self.in_game = True
        t0 = time.perf_counter()
        try:
            raw = policy.act(view)
        except Exception as e:
            raise _Failure(f"the policy's act() raised {type(e).__name__} at t={msg.time}: {e}") from None
        ms = (time.perf_counter() - t0) * 1000
        if 0 < self.budget_ms < ms:
            log.warning("%s: act() took %.0f ms at t=%d, over the %d ms budget", self.who, ms, msg.time, self.budget_ms)
        pairs = self._checked(raw, player, msg.time)
        return actions_json(pairs) if self.language == "json" else actions_xml(pairs)

    def _checked(self, raw: Any, player: int, t: int) -> list[tuple[int, UnitAction]]:
        if raw is None:
            return []
        if not isinstance(raw, (list, tuple)):
            raise _Failure(f"the policy's act() returned {type(raw).__name__} at t={t}, expected a list of pairs")
        gs = self.mirror.gs
        out = []
        dropped = []
        for item in raw:
            ok = isinstance(item, (list, tuple)) and len(item) == 2
            if ok:
                uid, action = item
                ok = isinstance(uid, int) and not isinstance(uid, bool) and isinstance(action, UnitAction)
            if not ok:
                raise _Failure(f"the policy's act() returned {item!r} at t={t}, expected (unit_id, UnitAction) pairs")
            u = gs.unit(uid)
            if u is None or u.player != player or (action.type == PRODUCE and action.unit_type not in gs.utt):
                dropped.append(f"{uid}:{action}")
                continue
            out.append((uid, action))
        if dropped:
            log.warning(
                "%s: left out %d action(s) at t=%d for units that are not player %d's or for unknown types: %s",
                self.who,
                len(dropped),
                t,
                player,
                ", ".join(dropped[:5]),
            )
        return out
