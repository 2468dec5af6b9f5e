"""List the registered bots: the name ``--p0``/``--p1`` accept and the class it names.

Besides these names, a bot spec may be ``package.module:Class``,
``path/to/file.py:Class`` or ``checkpoint:PATH``. ``--check`` also imports each
class and makes sure it is a policy (has ``reset`` and ``act``).
"""

from __future__ import annotations

import argparse

from beclone.policy import _REGISTRY, check_policy, make_policy, registered


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--check", action="store_true", help="import and instantiate every registered bot")


def _summary(cls: type) -> str:
    doc = (cls.__doc__ or "").strip().splitlines()
    return doc[0] if doc else ""


def run(args: argparse.Namespace) -> int:
    names = registered()
    rows = []
    for name in names:
        target = _REGISTRY[name]
        line = ""
        if args.check:
            from beclone.policy import resolve

            cls = resolve(name)
            check_policy(make_policy(name), name)
            line = _summary(cls)
        rows.append((name, target, line))
    w0 = max(len(r[0]) for r in rows)
    w1 = max(len(r[1]) for r in rows)
    for name, target, line in rows:
        print(f"{name.ljust(w0)}  {target.ljust(w1)}  {line}".rstrip())
    print("\nalso: package.module:Class, path/to/file.py:Class, checkpoint:PATH")
    return 0
