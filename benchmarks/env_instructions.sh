#!/bin/bash
# CPU instructions per step of the env benchmark's rows, at an earlier commit and here, counted by
# valgrind's cachegrind (a count the machine's load does not move):
#   bash benchmarks/env_instructions.sh REV SHORT LONG CONFIG... [-- env.py options]
# e.g. bash benchmarks/env_instructions.sh 6faf923 100 600 parallel-8 selfplay-8 -- --repr gridnet
# Each row is run for SHORT and for LONG steps; (count at LONG - count at SHORT) / (LONG - SHORT) is
# the count of one step, start-up cancelled. Needs valgrind.
# Each tree is run once before it is counted (Python compiles its modules then, not in a counted run);
# the counted runs fix PYTHONHASHSEED, and glibc is told not to copy or fill with `rep movsb`/`rep stosb`
# (valgrind counts every byte of those as one instruction: one 14 kB copy counted more than two of 7 kB)
# and OpenBLAS to use one thread (its idle threads spin, and valgrind counts the spinning).
set -euo pipefail
rev=$1
short=$2
long=$3
shift 3
configs=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do configs+=("$1"); shift; done
[ $# -gt 0 ] && shift
here=$(git rev-parse --show-toplevel)
py=${PYTHON:-python}
command -v valgrind >/dev/null || { echo "env_instructions.sh: valgrind is not installed" >&2; exit 2; }
base=$(mktemp -d)
trap 'git -C "$here" worktree remove --force "$base/tree" >/dev/null 2>&1 || true; rm -rf "$base"' EXIT
git -C "$here" worktree add -q --detach "$base/tree" "$rev"
echo "# $rev is $(git -C "$base/tree" rev-parse --short HEAD); this tree is $(git -C "$here" rev-parse --short HEAD)"
tunables=glibc.cpu.x86_rep_movsb_threshold=10000000:glibc.cpu.x86_rep_stosb_threshold=10000000
count() {  # tree config steps -> instructions
    (cd "$1" && GLIBC_TUNABLES="$tunables" OPENBLAS_NUM_THREADS=1 PYTHONHASHSEED=0 PYTHONPATH="$1" valgrind --tool=cachegrind --cache-sim=no --cachegrind-out-file=/dev/null \
        "$py" benchmarks/env.py --only "$2" --steps "$3" --repeat 1 "${@:4}" 2>&1 >/dev/null |
        sed -n 's/.*I *refs: *//p' | tr -d ',')
}
printf "%-14s %16s %16s %8s\n" config "$rev instr/step" "here instr/step" "old/new"
for c in "${configs[@]}"; do
    per=()
    for tree in "$base/tree" "$here"; do
        (cd "$tree" && PYTHONPATH="$tree" "$py" benchmarks/env.py --only "$c" --steps 2 --repeat 1 "$@" >/dev/null)
        a=$(count "$tree" "$c" "$short" "$@")
        b=$(count "$tree" "$c" "$long" "$@")
        per+=($(((b - a) / (long - short))))
    done
    printf "%-14s %16d %16d %8s\n" "$c" "${per[0]}" "${per[1]}" "$("$py" -c "print(f'{${per[0]} / ${per[1]}:.3f}')")"
done
