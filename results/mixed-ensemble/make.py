"""Writes this folder's gauntlet files: each ensemble below in the games of the two gauntlets of
results/self-imitation/ (gauntlet-exact and gauntlet-exact-20, the goal's exact starts), and for the
ensembles of EVALUATED the same games sampling its actions (``*-sampled``), the opened starts of
results/clone-fit-exact/gauntlet-opened.toml (``gauntlet-opened-*``) and two maps no member trained
on (``gauntlet-unseen-*``: the opened gauntlet's bots and settings on UNSEEN).

    python results/mixed-ensemble/make.py
"""

from pathlib import Path

here = Path(__file__).resolve().parent
root = here.parents[1]
SEAT = "results/clone-seats/seat-s0.pt"
SEAT_S1 = "results/clone-seats/seat-s1.pt"
SI_T = "results/self-imitation/si-s0-t.pt"
W64_S1 = "results/clone-fit-exact/w64-winners-s1.pt"
W64 = "results/clone-fit-exact/w64-winners.pt"
SI_MIX3 = "results/mixed-ensemble/si-mix3.pt"

#: name: (checkpoints, weights or None for the plain mean)
ENSEMBLES: dict[str, tuple[list[str], list[float] | None]] = {
    "mix2": ([SEAT, W64_S1], None),
    "mix3": ([SEAT, SI_T, W64_S1], None),
    "mix3w": ([SEAT, SI_T, W64_S1], [1.0, 1.0, 2.0]),
    "mix4": ([SEAT, SI_T, W64_S1, W64], None),
    "mix3b": ([SEAT, SI_MIX3, W64_S1], None),
    "mix4b": ([SEAT, SI_MIX3, W64_S1, W64], None),
    # the other training seeds of the recipes of mix2's and mix3's members (si-s0-t has one)
    "mix2-seeds": ([SEAT_S1, W64], None),
    "mix3-seeds": ([SEAT_S1, SI_T, W64], None),
}

#: the ensembles evaluated beyond the goal's greedy gauntlets
EVALUATED = ["mix3"]
#: maps none of the members trained on, with their cycle limits
UNSEEN = [("8x8/basesWorkers8x8.xml", 3000), ("16x16/basesWorkers16x16A.xml", 4000)]


def members_of(paths: list[str], weights: list[float] | None) -> str:
    out = "paths = [\n" + "".join(f'        "{p}",\n' for p in paths) + "    ]"
    if weights is not None:
        out += ", weights = [" + ", ".join(str(w) for w in weights) + "]"
    return out


def write_evaluations(name: str, paths: list[str], weights: list[float] | None) -> None:
    said = ", ".join(paths) + ("" if weights is None else f", weights {weights}")
    spec = (
        '{ name = "Clone", spec = "results/ensemble/ensemble.py:Ensemble", kwargs = { greedy = GREEDY, '
        + members_of(paths, weights)
        + " } }"
    )
    for g in ("gauntlet-exact", "gauntlet-exact-20"):
        greedy = (here / f"{g}-{name}.toml").read_text()
        sampled = greedy.replace("greedy = true", "greedy = false").replace(
            "# as one policy", "# as one policy sampling its actions"
        )
        sampled = sampled.replace(f'-{name}"', f'-{name}-sampled"', 1)
        (here / f"{g}-{name}-sampled.toml").write_text(sampled)
    src = (root / "results/clone-fit-exact/gauntlet-opened.toml").read_text()
    body = src[src.index("format = ") :].replace(
        '{ name = "Clone", spec = "checkpoint:CKPT", kwargs = { greedy = true } }', spec.replace("GREEDY", "true")
    )
    head = f"# {said}\n# as one policy (results/ensemble/ensemble.py), greedy, "
    opened = head + "in the games of results/clone-fit-exact/gauntlet-opened.toml.\n"
    (here / f"gauntlet-opened-{name}.toml").write_text(opened + f'name = "mixed-ensemble-opened-{name}"\n' + body)
    maps = "".join(f'\n[[maps]]\npath = "{m}"\nmax_cycles = {c}\n' for m, c in UNSEEN)
    unseen = head + "on maps none of its networks trained on, the bots and settings of\n"
    unseen += "# results/clone-fit-exact/gauntlet-opened.toml (20 cycles of seeded random play open each game).\n"
    unseen_body = body[: body.index("[[maps]]")].rstrip("\n") + "\n" + maps
    (here / f"gauntlet-unseen-{name}.toml").write_text(
        unseen + f'name = "mixed-ensemble-unseen-{name}"\n' + unseen_body
    )


def write(name: str, paths: list[str], weights: list[float] | None) -> None:
    for g in ("gauntlet-exact", "gauntlet-exact-20"):
        src = (root / "results/self-imitation" / f"{g}-si-ensemble-t.toml").read_text()
        body = src[src.index("format = ") :]
        start = body.index("paths = [")
        end = body.index("]", start) + 1
        body = body[:start] + members_of(paths, weights) + body[end:]
        said = ", ".join(paths) + ("" if weights is None else f", weights {weights}")
        head = (
            f"# {said}\n# as one policy (results/ensemble/ensemble.py: their logits averaged, each network reading\n"
            f"# its own observation), in the games of results/self-imitation/{g}-si-ensemble-t.toml.\n"
            f'name = "mixed-ensemble-{g.removeprefix("gauntlet-")}-{name}"\n'
        )
        (here / f"{g}-{name}.toml").write_text(head + body)


if __name__ == "__main__":
    for name, (paths, weights) in ENSEMBLES.items():
        write(name, paths, weights)
        if name in EVALUATED:
            write_evaluations(name, paths, weights)
