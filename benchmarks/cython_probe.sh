#!/bin/bash
# What compiling the engine, the bots and the match loop as they are would buy: this tree's commit
# checked out twice, one copy's beclone/engine/*.py, agents/*.py and beclone/match.py compiled by
# Cython (no code changed, no types added), and benchmarks/bots.py run on the plain copy and on the
# compiled one, round by round, so both meet the same machine load:
#   bash benchmarks/cython_probe.sh ROUNDS [benchmarks/bots.py options ...]
# e.g. PYTHON=.venv/bin/python bash benchmarks/cython_probe.sh 2 --games 20 --slow-games 3 --rounds 1
# Cython goes into the temporary folder (pip install --target), not into PYTHON's environment; it
# needs a C compiler and Python's headers. Nothing here is part of the package. With CYTHON_PROBE_DIR
# set, the copy is built there once and kept, and later runs that name it reuse it (the build takes
# minutes). Java's jars are looked for where benchmarks/javaref.py looks from this tree.
set -euo pipefail
rounds=$1
shift 1
here=$(git rev-parse --show-toplevel)
py=${PYTHON:-python}
if [ -z "${BECLONE_MICRORTS_JAVA:-}" ] && [ -d "$here/../shared/java" ]; then
    export BECLONE_MICRORTS_JAVA="$(cd "$here/../shared/java" && pwd)"
fi
if [ -n "${CYTHON_PROBE_DIR:-}" ]; then
    base=$CYTHON_PROBE_DIR
    mkdir -p "$base"
else
    base=$(mktemp -d)
    trap 'for t in tree plain; do git -C "$here" worktree remove --force "$base/$t" >/dev/null 2>&1 || true; done; rm -rf "$base"' EXIT
fi
if [ -f "$base/built" ]; then
    echo "# reusing the compiled copy in $base ($(cat "$base/built"))"
else
    rm -rf "$base/tree" "$base/plain"
    git -C "$here" worktree prune
    git -C "$here" worktree add -q --detach "$base/tree" HEAD
    git -C "$here" worktree add -q --detach "$base/plain" HEAD
    "$py" -m pip install -q --target "$base/cython" cython 2>&1 | grep -v '^WARNING: Location' || true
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
    echo "commit $(git -C "$base/tree" rev-parse --short HEAD), Cython $(PYTHONPATH="$base/cython" "$py" -c 'import Cython; print(Cython.__version__)')" >"$base/built"
    echo "# built in $(($(date +%s) - started)) s: $(cat "$base/built")"
fi
for ((r = 1; r <= rounds; r++)); do
    for tree in "$base/plain" "$base/tree"; do
        name=$([ "$tree" = "$base/plain" ] && echo "plain Python" || echo "compiled by Cython")
        echo "## round $r: $name"
        (cd "$tree" && PYTHONPATH="$tree" "$py" -c 'import beclone.engine.game as g, agents.rush as r; print("# modules:", g.__file__.rsplit("/", 1)[1], r.__file__.rsplit("/", 1)[1])')
        (cd "$tree" && PYTHONPATH="$tree" "$py" benchmarks/bots.py "$@")
    done
done
