"""The league's pool of opponents: fixed scripted members and frozen snapshots.

=============  ==============================================================================
 kind           meaning
=============  ==============================================================================
 ``scripted``   a bot from the registry (``spec`` is its registered name or ``module:Class``,
                optionally with keyword arguments: ``NaiveMCTS(iterations=20, time_budget=0)``)
 ``bc``         the behaviour-cloning start, frozen (``checkpoint`` is its file)
 ``snapshot``   a frozen copy of a learning role (``main`` or ``exploiter``) at a generation
=============  ==============================================================================

Each member has a unique name (``WorkerRush``, ``bc``, ``main-g3``,
``exploiter-g2``), a policy spec the tournament runner and the vector env can
instantiate (``checkpoint:PATH`` for networks), the role and generation it
came from, its parent (the member its weights started from) and the learner
step count at which it was frozen. Checkpoint paths are stored relative to the
league folder so a folder can be moved.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

from beclone.errors import BecloneError

KINDS = ("scripted", "bc", "snapshot")


class PoolError(BecloneError, ValueError):
    """A pool record that does not make sense (a duplicate name, an unknown kind)."""


@dataclass(frozen=True)
class Member:
    name: str
    kind: str
    spec: str = ""
    checkpoint: str = ""
    role: str = ""
    generation: int = 0
    parent: str = ""
    step: int = 0

    def policy_spec(self, root: Path) -> str:
        """The spec to instantiate this member, with checkpoint paths made absolute under ``root``."""
        if self.checkpoint:
            return f"checkpoint:{(root / self.checkpoint).resolve()}"
        return self.spec

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


class Pool:
    """An ordered set of members, keyed by name."""

    def __init__(self, members: list[Member] | None = None):
        self._members: dict[str, Member] = {}
        for m in members or []:
            self.add(m)

    def add(self, member: Member) -> Member:
        if member.kind not in KINDS:
            raise PoolError(f"pool member {member.name!r}: kind must be one of {', '.join(KINDS)}, got {member.kind!r}")
        if member.name in self._members:
            raise PoolError(f"pool already has a member named {member.name!r}")
        if member.kind == "scripted" and not member.spec:
            raise PoolError(f"pool member {member.name!r}: a scripted member needs a policy spec")
        if member.kind != "scripted" and not member.checkpoint:
            raise PoolError(f"pool member {member.name!r}: a {member.kind} member needs a checkpoint")
        self._members[member.name] = member
        return member

    def replace(self, name: str, **changes: Any) -> Member:
        m = replace(self[name], **changes)
        self._members[name] = m
        return m

    def __getitem__(self, name: str) -> Member:
        try:
            return self._members[name]
        except KeyError:
            raise PoolError(f"the pool has no member {name!r}; members: {', '.join(self._members)}") from None

    def __contains__(self, name: object) -> bool:
        return name in self._members

    def __iter__(self):
        return iter(self._members.values())

    def __len__(self) -> int:
        return len(self._members)

    def names(self) -> list[str]:
        return list(self._members)

    def scripted(self) -> list[Member]:
        return [m for m in self if m.kind == "scripted"]

    def snapshots(self, role: str | None = None) -> list[Member]:
        """Snapshots in the order they were taken, optionally of one role only."""
        return [m for m in self if m.kind == "snapshot" and (role is None or m.role == role)]

    def latest(self, role: str) -> Member | None:
        snaps = self.snapshots(role)
        return snaps[-1] if snaps else None

    def to_list(self) -> list[dict[str, Any]]:
        return [m.to_dict() for m in self]

    @classmethod
    def from_list(cls, items: list[dict[str, Any]], source: str = "pool") -> Pool:
        members = []
        for i, d in enumerate(items):
            try:
                members.append(Member(**d))
            except TypeError as e:
                raise PoolError(f"{source}: member {i} is not a pool record ({e})") from None
        return cls(members)
