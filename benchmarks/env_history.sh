#!/bin/bash
# The env benchmark's rows for an earlier commit and for this tree, round by round, so both meet the
# same machine load:
#   bash benchmarks/env_history.sh REV ROUNDS [benchmarks/env.py options ...]
# e.g. bash benchmarks/env_history.sh 6faf923 3 --only parallel-16 parallel-8 selfplay-8 --repr gridnet
# REV is checked out in a temporary worktree and run with its own benchmarks/env.py on its own code.
set -euo pipefail
rev=$1
rounds=$2
shift 2
here=$(git rev-parse --show-toplevel)
py=${PYTHON:-python}
base=$(mktemp -d)
trap 'git -C "$here" worktree remove --force "$base/tree" >/dev/null 2>&1 || true; rm -rf "$base"' EXIT
git -C "$here" worktree add -q --detach "$base/tree" "$rev"
echo "# $rev is $(git -C "$base/tree" rev-parse --short HEAD); this tree is $(git -C "$here" rev-parse --short HEAD)"
for ((r = 1; r <= rounds; r++)); do
    for tree in "$base/tree" "$here"; do
        name=$([ "$tree" = "$here" ] && echo "this tree" || echo "$rev")
        echo "## round $r: $name"
        (cd "$tree" && PYTHONPATH="$tree" "$py" benchmarks/env.py "$@" | grep -v '^load average')
    done
done
