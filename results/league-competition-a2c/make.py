"""Write the goal's test of league members of tournaments/league-competition-a2c.toml.

For each LABEL=CHECKPOINT given, ``gauntlet-exact-LABEL.toml`` and ``gauntlet-exact-20-LABEL.toml``: the
games of results/clone-fit-exact/gauntlet-exact.toml and gauntlet-exact-20.toml (from the maps' exact
starts; 6 games per bot and map, and 20 per map against the four bots that draw random numbers), the
member playing its likeliest actions in the clone's seat.

    python results/league-competition-a2c/make.py [--out DIR] LABEL=CHECKPOINT [LABEL=CHECKPOINT ...]

The files go into DIR (default this folder), their tournaments named after DIR's folder.
"""

import importlib.util
import sys
from pathlib import Path

here = Path(__file__).resolve().parent
# the clone plan's gauntlet writer: the same templates, a checkpoint in the clone's seat
_spec = importlib.util.spec_from_file_location("clone_make", here.parent / "league-competition-clone" / "make.py")
_clone = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_clone)
body = _clone.body


def main(args: list[str]) -> int:
    out = here
    if args[:1] == ["--out"]:
        if len(args) < 2:
            print("make.py: --out needs a folder", file=sys.stderr)
            return 2
        out = Path(args[1]).resolve()
        out.mkdir(parents=True, exist_ok=True)
        args = args[2:]
    for arg in args:
        label, _, checkpoint = arg.partition("=")
        if not label or not checkpoint:
            print(f"make.py: expected LABEL=CHECKPOINT, got {arg!r}", file=sys.stderr)
            return 2
        for template in ("gauntlet-exact", "gauntlet-exact-20"):
            head = (
                f"# {checkpoint}, its likeliest actions,\n# in the games of results/clone-fit-exact/{template}.toml.\n"
            )
            head += f'name = "{out.name}-{template.removeprefix("gauntlet-")}-{label}"\n'
            (out / f"{template}-{label}.toml").write_text(head + body(template, True, f"checkpoint:{checkpoint}"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
