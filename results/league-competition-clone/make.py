"""Write the gauntlets of results/league-competition-clone/ for the league's champion, exported as ``BeClone-competition``.

From the templates of results/clone-fit-exact/ (the games every clone of this issue's folders was judged
on), with the exported package's weights, PACKAGE (default
``runs/league/competition-clone/package/BeClone-competition/model.pt``), in the clone's seat. (The
committed games were played when that package was the shipped ``BeClone-competition``, by its name;
the weights are the same, so the games are too.)

* ``gauntlet-exact.toml``, ``gauntlet-exact-20.toml``: the goal's test, greedy (from the maps' exact
  starts; 6 games per bot and map, and 20 per map against the four that draw random numbers);
* ``gauntlet-exact-sampled.toml``, ``gauntlet-exact-20-sampled.toml``: the same games, its actions drawn
  from its policy (seeded by the game's seed);
* ``gauntlet-opened.toml``: 20 cycles of seeded random play open each game, 4 games per bot and map;
* ``gauntlet-unseen.toml``: the opened gauntlet on two maps it never trained on;
* ``gauntlet-exact-float16.toml``, ``gauntlet-exact-20-float16.toml``: the goal's test, greedy, of the
  same member exported with its weights rounded to float16 (the export's default), the checkpoint
  FLOAT16 (default: ``runs/league/competition-clone/float16/BeClone-competition/model.pt``);
* ``gauntlet-exact-s1.toml``, ``gauntlet-exact-20-s1.toml``: the goal's test, greedy, of the BC member
  of the same plan with ``league.seed = 1``, the checkpoint S1 (default:
  ``runs/league/competition-clone-s1/bc/final.pt``).

    python results/league-competition-clone/make.py [PACKAGE [FLOAT16 [S1]]]
"""

import sys
from pathlib import Path

here = Path(__file__).resolve().parent
root = here.parents[1]
AGENT = "BeClone-competition"
UNSEEN = [("8x8/basesWorkers8x8.xml", 3000), ("16x16/basesWorkers16x16A.xml", 4000)]


def body(template: str, greedy: bool, spec: str) -> str:
    src = (root / "results/clone-fit-exact" / f"{template}.toml").read_text()
    text = src[src.index("format = ") :]
    old = '{ name = "Clone", spec = "checkpoint:CKPT", kwargs = { greedy = true } }'
    assert old in text, template
    mode = "true" if greedy else "false"
    return text.replace(old, f'{{ name = "Clone", spec = "{spec}", kwargs = {{ greedy = {mode} }} }}')


def main(package: str, float16: str, s1: str) -> None:
    agent = f"checkpoint:{package}"
    for template in ("gauntlet-exact", "gauntlet-exact-20"):
        for greedy in (True, False):
            name = template + ("" if greedy else "-sampled")
            how = "its likeliest actions" if greedy else "its actions drawn from its policy"
            head = f"# {AGENT}, {how}, in the games of results/clone-fit-exact/{template}.toml.\n"
            head += f'name = "league-competition-clone-{name.removeprefix("gauntlet-")}"\n'
            (here / f"{name}.toml").write_text(head + body(template, greedy, agent))
    opened = body("gauntlet-opened", True, agent)
    head = f"# {AGENT}, its likeliest actions, in the games of results/clone-fit-exact/gauntlet-opened.toml.\n"
    (here / "gauntlet-opened.toml").write_text(head + 'name = "league-competition-clone-opened"\n' + opened)
    maps = "".join(f'\n[[maps]]\npath = "{m}"\nmax_cycles = {c}\n' for m, c in UNSEEN)
    head = f"# {AGENT}, its likeliest actions, on two maps it never trained on, with the bots and settings of\n"
    head += "# results/clone-fit-exact/gauntlet-opened.toml (20 cycles of seeded random play open each game).\n"
    unseen = opened[: opened.index("[[maps]]")].rstrip("\n") + "\n" + maps
    (here / "gauntlet-unseen.toml").write_text(head + 'name = "league-competition-clone-unseen"\n' + unseen)
    others = {
        "float16": (float16, f"{AGENT}'s league member with its weights rounded to float16"),
        "s1": (s1, "the BC member of tournaments/league-competition-clone.toml with league.seed = 1"),
    }
    for label, (path, what) in others.items():
        for template in ("gauntlet-exact", "gauntlet-exact-20"):
            head = f"# {what}, its likeliest actions,\n# in the games of results/clone-fit-exact/{template}.toml.\n"
            head += f'name = "league-competition-clone-{template.removeprefix("gauntlet-")}-{label}"\n'
            (here / f"{template}-{label}.toml").write_text(head + body(template, True, f"checkpoint:{path}"))


if __name__ == "__main__":
    args = sys.argv[1:] + [""] * 3
    main(
        args[0] or "runs/league/competition-clone/package/BeClone-competition/model.pt",
        args[1] or "runs/league/competition-clone/float16/BeClone-competition/model.pt",
        args[2] or "runs/league/competition-clone-s1/bc/final.pt",
    )
