#!/bin/bash
# What compiling the engine, the bots and the match loop as they are would buy: this tree's
# beclone/engine/*.py, agents/*.py and beclone/match.py compiled by Cython (no code changed, no
# types added) in a temporary copy, and benchmarks/bots.py run on the plain tree and on the compiled
# copy, round by round, so both meet the same machine load:
#   bash benchmarks/cython_probe.sh ROUNDS [benchmarks/bots.py options ...]
# e.g. PYTHON=.venv/bin/python bash benchmarks/cython_probe.sh 2 --games 20 --slow-games 3 --rounds 1
# Cython goes into the temporary folder (pip install --target), not into PYTHON's environment; it
# needs a C compiler and Python's headers. Nothing here is part of the package.
set -euo pipefail
rounds=$1
shift 1
here=$(git rev-parse --show-toplevel)
py=${PYTHON:-python}
base=$(mktemp -d)
trap 'git -C "$here" worktree remove --force "$base/tree" >/dev/null 2>&1 || true; rm -rf "$base"' EXIT
git -C "$here" worktree add -q --detach "$base/tree" HEAD
"$py" -m pip install -q --target "$base/cython" cython
cat >"$base/build.py" <<'EOF'
import glob
import sys

from Cython.Build import cythonize
from setuptools import setup

modules = [
    f
    for f in sorted(glob.glob("beclone/engine/*.py") + glob.glob("agents/*.py")) + ["beclone/match.py"]
    if not f.endswith("__init__.py")
]
print(f"# compiling {len(modules)} modules: {' '.join(modules)}", flush=True)
setup(
    ext_modules=cythonize(modules, compiler_directives={"language_level": 3, "binding": True}, quiet=True),
    script_args=["build_ext", "--inplace", "--quiet"],
)
EOF
started=$(date +%s)
(cd "$base/tree" && PYTHONPATH="$base/cython" "$py" "$base/build.py" 2>&1 | grep '^#')
echo "# built in $(($(date +%s) - started)) s; Cython $(PYTHONPATH="$base/cython" "$py" -c 'import Cython; print(Cython.__version__)')"
echo "# this tree is $(git -C "$here" rev-parse --short HEAD)"
for ((r = 1; r <= rounds; r++)); do
    for tree in "$here" "$base/tree"; do
        name=$([ "$tree" = "$here" ] && echo "plain Python" || echo "compiled by Cython")
        echo "## round $r: $name"
        (cd "$tree" && PYTHONPATH="$tree" "$py" -c 'import beclone.engine.game as g, agents.rush as r; print("# modules:", g.__file__.rsplit("/", 1)[1], r.__file__.rsplit("/", 1)[1])')
        (cd "$tree" && PYTHONPATH="$tree" "$py" benchmarks/bots.py "$@")
    done
done
