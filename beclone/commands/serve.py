"""Serve a bot over microRTS's socket protocol, for Java's ``ai.socket.SocketAI`` to play.

    beclone serve SPEC [--host 127.0.0.1] [--port 9898] [--language json|xml]
                  [--arg KEY=VALUE ...] [--seed S] [--threads N] [--quiet]

``SPEC`` is any bot spec ``beclone play`` takes (a registered name,
``package.module:Class``, ``path/to/file.py:Class``, ``checkpoint:PATH``).
Every client that connects gets its own copy of the bot, so a Java tournament
that clones its AIs (one connection per clone) plays each game with a fresh
one. The Java side names the server with ``new SocketAI(100, -1, "127.0.0.1",
9898, SocketAI.LANGUAGE_JSON, utt)`` (``LANGUAGE_XML`` with ``--language
xml``). ``--port 0`` picks a free port. The first line on standard output says
where the server listens; the log of connections and failures goes to standard
error. Ctrl-C (or a plain ``kill``) stops the server.

``--seed`` gives the bot the view seed ``beclone play --seed`` gives it, so a
random bot plays the same game served as in-process (the protocol does not
carry the game's seed: every game served gets this one). ``--threads`` sets
the torch threads of a network bot (default 1, as tournament workers use).
"""

from __future__ import annotations

import argparse
import logging
import signal
import sys

from beclone.engine.serialize import LANGUAGES


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "spec", metavar="SPEC", help="the bot to serve (name, module:Class, file.py:Class, checkpoint:PATH)"
    )
    parser.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    parser.add_argument("--port", type=int, default=9898, help="port to listen on (default 9898, 0: a free one)")
    parser.add_argument("--language", choices=LANGUAGES, default="json", help="message language (default json)")
    parser.add_argument("--arg", action="append", default=[], metavar="KEY=VALUE", help="keyword argument for the bot")
    parser.add_argument(
        "--seed", type=int, default=0, help="seed of the bot's view, as beclone play --seed (default 0)"
    )
    parser.add_argument("--threads", type=int, default=1, help="torch threads of a network bot (default 1)")
    parser.add_argument("--quiet", action="store_true", help="log only failures, not connections")


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def run(args: argparse.Namespace) -> int:
    from beclone.commands.play import PlayError, parse_bot_args
    from beclone.errors import BecloneError
    from beclone.policy import PolicyError, clone_policy, make_policy
    from beclone.socket.server import PolicyServer

    if not 0 <= args.port < 65536:
        raise PlayError(f"--port {args.port}: expected a port number 0..65535")
    kwargs = parse_bot_args(args.arg, "--arg")
    try:
        prototype = make_policy(args.spec, **kwargs)
    except BecloneError:
        raise
    except Exception as e:  # a bot constructor that fails on its own arguments
        raise PolicyError(f"bot {args.spec!r} could not be created: {type(e).__name__}: {e}") from None
    if "torch" in sys.modules and args.threads > 0:  # a network bot: predictable decision times, as tournaments do
        sys.modules["torch"].set_num_threads(args.threads)
    try:
        server = PolicyServer(
            lambda: clone_policy(prototype), args.host, args.port, args.language, args.seed, args.spec
        )
    except OSError as e:
        raise PlayError(f"cannot listen on {args.host}:{args.port} ({e.strerror or e})") from None
    host, port = server.address
    print(f"serving {args.spec} on {host}:{port} ({args.language}); Ctrl-C stops", flush=True)
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(asctime)s beclone serve: %(message)s", "%H:%M:%S"))
    logger = logging.getLogger("beclone.socket")
    level = logger.level
    logger.addHandler(handler)
    logger.setLevel(logging.WARNING if args.quiet else logging.INFO)
    previous = signal.signal(signal.SIGTERM, _interrupt)  # a plain kill stops it as Ctrl-C does
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        signal.signal(signal.SIGTERM, previous)
        server.close()
        logger.removeHandler(handler)
        logger.setLevel(level)
    print(f"stopped after {server.clients} connection(s)", flush=True)
    return 0
