"""The policy interface every participant implements, and the registry that finds policies.

A policy is any object with two methods::

    reset(player: int, view: View) -> None     called once before each game
    act(view: View) -> list[tuple[int, UnitAction]]   called every cycle

``act`` returns ``(unit_id, action)`` pairs for its own idle units; units it
leaves out keep doing nothing (the engine only runs what it is given). The
view is read-only: nothing a policy does changes the game except through the
actions it returns. :class:`Policy` is an optional base class that adds a
name, cloning and a seeded generator.

Specs the registry understands (:func:`make_policy`):

=====================  =====================================================
 ``WorkerRush``         a registered name (see :func:`registered`)
 ``pkg.module:Class``   a class in an importable module
 ``path/to/bot.py:Cls`` a class in a Python file
 ``checkpoint:PATH``    a trained network checkpoint as a policy
 ``socket:HOST:PORT``   a bot served over microRTS's socket protocol
                        (:mod:`beclone.socket.client`)
=====================  =====================================================

Keyword arguments are passed to the class, either to :func:`make_policy` or in
the spec itself, ``NaiveMCTS(iterations=20, time_budget=0)`` (literal values
only; :func:`split_spec`). Nothing is ``eval``ed; modules are imported only
when a spec names them.

The registry names no policy itself. Names come from the entry points of the
group ``beclone.policies`` (BeClone's own ``pyproject.toml`` lists the bots of
:mod:`agents` and the trained agents of :mod:`beclone.trained`; any installed
distribution may add its own) and from :func:`register`. Spec prefixes such as
``checkpoint:`` and ``socket:`` come from the group ``beclone.spec_prefixes``:
``PREFIX:REST`` builds the class the entry point names with ``REST`` as its
first argument.
"""

from __future__ import annotations

import copy
import importlib
import importlib.metadata
import importlib.util
import inspect
import random
import re
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

from beclone.engine.actions import UnitAction
from beclone.engine.view import View
from beclone.errors import BecloneError


@runtime_checkable
class PolicyLike(Protocol):
    def reset(self, player: int, view: View) -> None: ...

    def act(self, view: View) -> list[tuple[int, UnitAction]]: ...


class Policy:
    """Optional base class: a display name, a seeded ``self.rng`` and ``clone()``.

    ``self.rng`` is re-seeded in :meth:`reset` from the constructor's ``seed``
    if one was given, else from the per-game seed in the view, so the same game
    seed always gives the same game.
    """

    name: str = ""
    #: True when act() only ever commands idle units and keeps no state that
    #: depends on being called in cycles where none of its units is idle; the
    #: match loop may then skip calling it in such cycles.
    acts_only_when_idle: bool = False

    def __init__(self, seed: int | None = None):
        self.seed = seed
        self.rng = random.Random(seed)
        self.player = -1

    def reset(self, player: int, view: View) -> None:
        self.player = player
        self.rng = random.Random(self.seed if self.seed is not None else view.seed)

    def act(self, view: View) -> list[tuple[int, UnitAction]]:
        raise NotImplementedError

    def clone(self) -> Policy:
        return copy.deepcopy(self)

    def __repr__(self) -> str:
        return self.name or type(self).__name__


class PolicyError(BecloneError, ValueError):
    """A policy spec that does not resolve, or a class that is not a policy."""


# Names given to register(): they come before the names the entry points bring.
_REGISTRY: dict[str, str] = {}
# Names the ``beclone.policies`` entry points bring, filled on first use.
_DISCOVERED: dict[str, str] = {}
_discovered = False

#: Entry-point group of policy names: an entry point naming a mapping (``name -> "module:Class"``)
#: is a catalogue of names; one naming a class registers it under the entry point's name.
POLICIES_GROUP = "beclone.policies"
#: Entry-point group of spec prefixes: ``NAME = "module:Class"`` makes ``NAME:REST`` a spec that
#: builds ``Class(REST, **kwargs)``.
PREFIXES_GROUP = "beclone.spec_prefixes"


def register(name: str, target: str | type) -> None:
    """Register a policy class (or a ``module:Class`` string) under ``name``."""
    if isinstance(target, type):
        target = f"{target.__module__}:{target.__qualname__}"
    _REGISTRY[name] = target


def registered() -> list[str]:
    """The registered policy names: those of the entry points and of :func:`register`."""
    _discover()
    return sorted({**_DISCOVERED, **_REGISTRY})


def _checkout_pyproject() -> Path | None:
    """``pyproject.toml`` of the checkout this package runs from, or None for an installed package."""
    root = Path(__file__).resolve().parent.parent
    p = root / "pyproject.toml"
    if not p.is_file() or not (root / "beclone" / "policy.py").is_file():
        return None
    return p


def entry_points(group: str) -> list[importlib.metadata.EntryPoint]:
    """The entry points of ``group``: BeClone's own, then those of other installed distributions.

    Run from a checkout (an editable install, or the source folder on the path),
    BeClone's own come from the checkout's ``pyproject.toml``, so that they are
    never older than the code; an installed BeClone's come from its metadata.
    """
    own, others = _entry_points(group)
    return own + others


def _entry_points(group: str) -> tuple[list[importlib.metadata.EntryPoint], list[importlib.metadata.EntryPoint]]:
    """BeClone's own entry points of ``group`` and those of other distributions (see :func:`entry_points`)."""
    own: list[importlib.metadata.EntryPoint] = []
    pyproject = _checkout_pyproject()
    if pyproject is not None:
        from beclone.config import load_toml

        table = load_toml(pyproject, "project").get("project", {}).get("entry-points", {})
        for name, value in table.get(group, {}).items():
            own.append(importlib.metadata.EntryPoint(name, value, group))
    others = []
    for ep in importlib.metadata.entry_points(group=group):
        dist = getattr(ep, "dist", None)
        is_own = dist is not None and (dist.metadata["Name"] or "").lower() == "beclone"
        if is_own:
            if pyproject is None:
                own.append(ep)
            continue
        others.append(ep)
    return own, others


#: Entry points of other distributions that failed to load: one sentence each (see :func:`plugin_errors`).
_PLUGIN_ERRORS: list[str] = []


def plugin_errors() -> list[str]:
    """Why each policy entry point of another distribution failed to load (its names are then unknown).

    A broken plugin does not stop BeClone's own bots or the other plugins from being found;
    asking for a name that is nowhere found mentions these failures.
    """
    _discover()
    return list(_PLUGIN_ERRORS)


def _discover() -> None:
    global _discovered
    if _discovered:
        return
    _discovered = True
    found: dict[str, str] = {}
    own, others = _entry_points(POLICIES_GROUP)
    for ep in own + others:
        problem = ""
        try:
            obj = ep.load()
        except Exception as e:
            problem = f"failed to load: {type(e).__name__}: {e}"
        else:
            if isinstance(obj, Mapping):
                for name, target in obj.items():
                    found.setdefault(str(name), target if isinstance(target, str) else _target_of(target))
            elif callable(obj):
                found.setdefault(ep.name, _target_of(obj))
            else:
                problem = (
                    f"names a {type(obj).__name__}; expected a policy class or a mapping of names to 'module:Class'"
                )
        if problem:
            where = f"entry point {ep.name!r} of group {POLICIES_GROUP!r} ({ep.value})"
            dist = getattr(getattr(ep, "dist", None), "metadata", None)
            if dist is not None and dist["Name"]:
                where += f" of distribution {dist['Name']!r}"
            if ep in own:
                _discovered = False
                raise PolicyError(f"{where} {problem}")
            _PLUGIN_ERRORS.append(f"{where} {problem}")
    _DISCOVERED.update(found)


def _target_of(obj: Any) -> str:
    return f"{obj.__module__}:{obj.__qualname__}"


#: The spec prefixes found once per process (the scan of every distribution's metadata is slow).
_PREFIXES: dict[str, importlib.metadata.EntryPoint] | None = None


def spec_prefixes() -> dict[str, importlib.metadata.EntryPoint]:
    """The spec prefixes (``checkpoint``, ``socket``, ...) and the entry point of each, not loaded.

    Found once per process, as the policy names are: a distribution installed
    while a process runs is seen by the next process.
    """
    global _PREFIXES
    if _PREFIXES is None:
        out: dict[str, importlib.metadata.EntryPoint] = {}
        for ep in entry_points(PREFIXES_GROUP):
            out.setdefault(ep.name, ep)
        _PREFIXES = out
    return dict(_PREFIXES)


def _split_prefix(spec: str) -> tuple[importlib.metadata.EntryPoint, str] | None:
    head, sep, rest = spec.partition(":")
    if not sep:
        return None
    ep = spec_prefixes().get(head)
    return (ep, rest) if ep is not None else None


def _load_attr(module_name: str, attr: str, spec: str) -> Any:
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as e:
        raise PolicyError(f"policy {spec!r}: cannot import module {module_name!r} ({e})") from None
    obj = module
    for part in attr.split("."):
        if not hasattr(obj, part):
            raise PolicyError(f"policy {spec!r}: module {module_name!r} has no attribute {attr!r}")
        obj = getattr(obj, part)
    return obj


def _load_file(path: str, attr: str, spec: str) -> Any:
    p = Path(path)
    if not p.is_file():
        raise PolicyError(f"policy {spec!r}: no such file {path!r}")
    mod_name = f"beclone_user_{abs(hash(str(p.resolve())))}"
    if mod_name in sys.modules:
        module = sys.modules[mod_name]
    else:
        s = importlib.util.spec_from_file_location(mod_name, p)
        if s is None or s.loader is None:
            raise PolicyError(f"policy {spec!r}: cannot load {path!r} as Python")
        module = importlib.util.module_from_spec(s)
        sys.modules[mod_name] = module
        try:
            s.loader.exec_module(module)
        except Exception as e:
            del sys.modules[mod_name]
            raise PolicyError(f"policy {spec!r}: {path} failed to import: {type(e).__name__}: {e}") from None
    if not hasattr(module, attr):
        raise PolicyError(f"policy {spec!r}: {path} defines no {attr!r}")
    return getattr(module, attr)


# a registered name, package.module:Class or path/to/file.py:Class, then its arguments in parentheses
_CALL_SPEC = re.compile(r"\s*([A-Za-z_][\w.]*(?::[A-Za-z_][\w.]*)?|[^\s()]+\.py:[A-Za-z_][\w.]*)\s*\((.*)\)\s*", re.S)


def split_spec(spec: str) -> tuple[str, dict[str, Any]]:
    """A spec and the keyword arguments it carries: ``"NaiveMCTS(iterations=20, time_budget=0)"`` gives
    ``("NaiveMCTS", {"iterations": 20, "time_budget": 0})``; a spec without arguments, or one with a
    prefix (``checkpoint:PATH``), gives ``(spec, {})``.

    The arguments are keywords with literal values (numbers, strings, lists, ``True``/``False``, ``None``).
    """
    import ast

    found = _CALL_SPEC.fullmatch(spec)
    if found is None or _split_prefix(spec.strip()) is not None:
        return spec, {}
    head, args = found.groups()
    try:
        call = ast.parse(f"f({args})", mode="eval").body
        if not isinstance(call, ast.Call) or call.args:
            raise ValueError("only keyword arguments")
        kwargs = {k.arg: ast.literal_eval(k.value) for k in call.keywords}
        if None in kwargs:
            raise ValueError("only keyword arguments")
    except (SyntaxError, ValueError) as e:
        raise PolicyError(
            f"policy spec {spec!r}: its arguments must be keywords with literal values, e.g. "
            f"NaiveMCTS(iterations=20, time_budget=0) ({e})"
        ) from None
    return head, kwargs


def resolve(spec: str) -> Any:
    """The class (or factory) a spec names, without instantiating it (arguments in the spec are ignored)."""
    if not isinstance(spec, str) or not spec.strip():
        raise PolicyError(f"policy spec must be a non-empty string, got {spec!r}")
    spec = split_spec(spec.strip())[0].strip()
    prefixed = _split_prefix(spec)
    if prefixed is not None:
        ep = prefixed[0]
        module_name, _, attr = ep.value.partition(":")
        return _load_attr(module_name.strip(), attr.strip(), spec)
    if ":" in spec:
        left, attr = spec.rsplit(":", 1)
        if left.endswith(".py") or "/" in left or "\\" in left:
            return _load_file(left, attr, spec)
        return _load_attr(left, attr, spec)
    _discover()
    target = _REGISTRY.get(spec) or _DISCOVERED.get(spec)
    if target is None:
        prefixes = ", ".join(f"{p}:..." for p in sorted(spec_prefixes()))
        broken = f"; not searched, as they failed: {'; '.join(_PLUGIN_ERRORS)}" if _PLUGIN_ERRORS else ""
        raise PolicyError(
            f"unknown policy {spec!r}; known names: {', '.join(registered())} "
            f"(or use module:Class, path/to/file.py:Class{', ' + prefixes if prefixes else ''}){broken}"
        )
    module_name, attr = target.split(":", 1)
    return _load_attr(module_name, attr, spec)


def check_policy(obj: Any, spec: str = "") -> None:
    """Raise PolicyError unless ``obj`` has callable ``reset`` and ``act``."""
    missing = [m for m in ("reset", "act") if not callable(getattr(obj, m, None))]
    if missing:
        raise PolicyError(
            f"policy {spec or type(obj).__name__!r} is not a policy: it lacks {' and '.join(missing)}() "
            "(a policy needs reset(player, view) and act(view))"
        )


def make_policy(spec: str, **kwargs: Any) -> PolicyLike:
    """Instantiate the policy a spec names, with keyword arguments: those given here and those the spec
    carries (``NaiveMCTS(iterations=20)``); one given both ways is an error."""
    base, own = split_spec(spec.strip()) if isinstance(spec, str) else (spec, {})
    target = resolve(base)
    clash = sorted(set(own) & set(kwargs))
    if clash:
        raise PolicyError(f"policy {spec!r}: argument {clash[0]!r} is given both in the spec and as a keyword")
    kwargs = {**own, **kwargs}
    prefixed = _split_prefix(base.strip())
    args = (prefixed[1],) if prefixed is not None else ()
    if inspect.isclass(target) or callable(target):
        try:
            obj = target(*args, **kwargs)
        except TypeError as e:
            raise PolicyError(f"policy {spec!r}: bad arguments {kwargs}: {e}") from None
    else:
        raise PolicyError(f"policy {spec!r} names {target!r}, which is not a class")
    check_policy(obj, spec)
    if isinstance(obj, Policy) and not obj.name:
        obj.name = spec
    return obj


def clone_policy(p: PolicyLike) -> PolicyLike:
    """A fresh copy of a policy for a new game."""
    c = getattr(p, "clone", None)
    return c() if callable(c) else copy.deepcopy(p)


def policy_name(p: Any) -> str:
    return getattr(p, "name", "") or type(p).__name__
