"""List the registered bots: the names ``--p0``/``--p1`` accept, the class each names and its summary.

Besides these names, a bot spec may be ``package.module:Class``,
``path/to/file.py:Class`` or one of the spec prefixes (``checkpoint:PATH``,
``socket:HOST:PORT``; the ``beclone.spec_prefixes`` entry points). The trained
agents that ship with BeClone (:mod:`beclone.trained`) are listed by name.
``--check`` also creates
every bot once, which makes sure each class takes no required arguments and
has ``reset`` and ``act``.
"""

from __future__ import annotations

import argparse
import sys

from beclone.policy import make_policy, plugin_errors, registered, resolve, spec_prefixes


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--check", action="store_true", help="also create every registered bot once")


def run(args: argparse.Namespace) -> int:
    rows = []
    for name in registered():
        target = resolve(name)
        if args.check:
            make_policy(name)
        doc = (getattr(target, "__doc__", None) or "").strip().splitlines()
        rows.append((name, f"{target.__module__}:{target.__qualname__}", doc[0] if doc else ""))
    w0 = max(len(r[0]) for r in rows)
    w1 = max(len(r[1]) for r in rows)
    for name, target, summary in rows:
        print(f"{name.ljust(w0)}  {target.ljust(w1)}  {summary}".rstrip())
    usage = {"checkpoint": "checkpoint:PATH", "socket": "socket:HOST:PORT"}
    prefixes = [usage.get(p, f"{p}:...") for p in sorted(spec_prefixes())]
    print("\nalso: " + ", ".join(["package.module:Class", "path/to/file.py:Class", *prefixes]))
    for problem in plugin_errors():
        print(f"beclone bots: warning: {problem}; its names are not listed", file=sys.stderr)
    return 0
