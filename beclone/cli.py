"""The ``beclone`` command: one subcommand per phase, each in ``beclone/commands/``.

Every subcommand module defines ``add_arguments(parser)`` and ``run(args) -> int``
and is imported only when it is used. Bad input (a ``BecloneError``) is printed
as one sentence, without a traceback, and the command exits 2.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import os
import sys

from beclone.errors import BecloneError

# name -> (module under beclone.commands, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "play": ("play", "play one game between two bots"),
    "replay": ("replay", "re-simulate a trace and check every recorded state"),
    "maps": ("maps", "list the shipped maps"),
    "bots": ("bots", "list the registered bots"),
    "tournament": ("tournament", "run round robins and build their reports"),
    "demos": ("demos", "record expert demonstrations"),
    "bc": ("bc", "train a network by behaviour cloning"),
    "a2c": ("a2c", "train with A2C from scratch or from a BC checkpoint"),
    "reproduce": ("reproduce", "reproduce the paper's Table 3"),
    "pipeline": ("pipeline", "demos, BC, A2C and evaluation on the default map"),
    "league": ("league", "run a league of self-play against a growing pool"),
    "serve": ("serve", "serve a bot over microRTS's socket protocol (for Java's SocketAI)"),
}


def _available() -> dict[str, tuple[str, str]]:
    out = {}
    for name, (mod, help_) in COMMANDS.items():
        if importlib.util.find_spec(f"beclone.commands.{mod}") is not None:
            out[name] = (mod, help_)
    return out


def build_parser() -> argparse.ArgumentParser:
    import beclone

    parser = argparse.ArgumentParser(prog="beclone", description=(beclone.__doc__ or "").split("\n\n")[0])
    parser.add_argument("--version", action="version", version=f"beclone {beclone.__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (mod, help_) in _available().items():
        module = importlib.import_module(f"beclone.commands.{mod}")
        p = sub.add_parser(name, help=help_, description=(module.__doc__ or help_).strip())
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "_run", None):
        parser.print_help()
        return 2
    try:
        return int(args._run(args) or 0)
    except BecloneError as e:
        print(f"beclone {args.command}: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"beclone {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader went away (``beclone bots | head``): not an error of ours
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
