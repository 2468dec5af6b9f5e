#!/usr/bin/env bash
# Every figure of results/teacher-robust/, from the repository root:
#     bash results/teacher-robust/run.sh [WORK]
# tune.py plays CompetitionExpert settings from the goal maps' exact starts against CoacAI and Mayari with
# each command withheld with chance 0.02 (--skip 0: none), as results/teacher-margin/ does; its datasets go
# to WORK/tuneK/ (default runs/tuneK/). The tables go here, one file per step. The committed files were made
# with these commands one by one on the 2-core development machine.
set -euo pipefail
here=results/teacher-robust
w=${1:-runs}
py=${PYTHON:-python}
C=CompetitionExpert
A=8x8/basesWorkers8x8A.xml
F=8x8/FourBasesWorkers8x8.xml
T="$C(alarm=1, hold=True, wave=4, rich=12)"
tune() {  # tune OUTPUT ARGS...: one tune.py run, its command line first
    local out=$1
    shift
    {
        printf '# python %s/tune.py' "$here"
        printf ' %q' "$@"
        echo
        $py "$here/tune.py" "$@"
    } > "$here/$out"
}

# 1. one setting changed at a time, the three maps (the unchanged teacher: results/teacher-margin/, 79/120)
single=()
for a in "harvesters=1" "harvesters=3" "guard=2" "guard=3" "guard=6" "chase=4" "chase=9" "regroup=0" "regroup=2" \
    "alarm=1" "alarm=3" "tech_at=3" "tech_at=6" "spare=0" "spare=4" "max_workers=10" "troop='Light'" "troop='Heavy'" \
    "counter=True" "hold=True" "barracks=0" "barracks=2" "rich=5" "rich=10" "bold=8" "bold=15" "save=0" "save=3" \
    "spare_war=2" "wave=2" "wave=6" "steady=False" "homebound=True" "wall_workers=2" "wall_workers=5" \
    "wall_workers_early=1" "wall_workers_early=3" "wall_room=3"; do
    single+=("$C($a)")
done
tune 1-single.txt "$w/tune1" "${single[@]}"

# 2-3. basesWorkers8x8A alone, 15 games per seat: pairs of changes, on game seeds 6000 and then 7000
two=()
for a in "" "alarm=1" "hold=True" "wave=2" "tech_at=3" "alarm=1, hold=True" "alarm=1, wave=2" "alarm=1, tech_at=3" \
    "hold=True, wave=2" "guard=5" "chase=5" "tech_at=3, hold=True" "max_workers=6" "max_workers=8" "alarm=0" \
    "wave=2, regroup=0" "tech_at=2" "spare=1, tech_at=3"; do
    two+=("$C($a)")
done
tune 2-A-6000.txt --maps $A --games 15 "$w/tune2" "${two[@]}"
three=()
for a in "" "alarm=0, hold=True" "guard=3" "guard=5" "wave=4" "regroup=2" "chase=4" "chase=8" "tech_at=5" "spare=1" \
    "spare=3" "save=0" "save=2" "max_workers=7" "counter=True" "spare_war=1"; do
    three+=("$C(alarm=1, hold=True${a:+, $a})")
done
three[1]="$C(alarm=0, hold=True)"
tune 3-A-7000.txt --maps $A --games 15 --seed 7000 "$w/tune3" "${three[@]}"

# 4-5. with rich (FourBasesWorkers8x8's barracks), the three maps, withheld commands and none
tune 4-rich.txt "$w/tune4" "$C(alarm=1, hold=True, rich=10)" "$C(alarm=0, hold=True, rich=10)" \
    "$C(alarm=1, hold=True, rich=12)" "$C(alarm=1, hold=True, rich=10, tech_at=6)"
tune 5-rich-exact.txt --skip 0 "$w/tune5" "$C(alarm=1, hold=True, rich=12)" "$C(alarm=1, hold=True, rich=10)"

# 6-8. FourBasesWorkers8x8 alone: rich, alarm and hold, without and with withheld commands
tune 6-F-exact.txt --skip 0 --maps $F "$w/tune6" "$C(rich=12)" "$C(alarm=1, rich=12)" "$C(hold=True, rich=12)" "$C(rich=10)"
tune 7-F.txt --maps $F "$w/tune7" "$C(rich=12)" "$C(alarm=1, rich=12)" "$C(hold=True, rich=12)" "$C(rich=10)"
rich=("$C(rich=8)" "$C(rich=9)" "$C(rich=11)" "$C(rich=14)" "$C(rich=20)" "$C(rich=10, bold=15)")
tune 8-F-rich-exact.txt --skip 0 --maps $F "$w/tune8-0" "${rich[@]}"
tune 8-F-rich.txt --maps $F "$w/tune8-0.02" "${rich[@]}"

# the deterministic classic bots, one game per seat and map
{
    echo "# python $here/check.py '$C' '$C(alarm=1, hold=True)' '$T'"
    $py "$here/check.py" "$C" "$C(alarm=1, hold=True)" "$T"
} > "$here/check.txt"

# 9. wave (alarm=1 alone loses to WorkerRush from seat 0 on basesWorkers8x8A; see check.txt)
wave=("$C(alarm=1, hold=True, wave=4)" "$C(alarm=1, hold=True, wave=2)" "$C(alarm=1, hold=True, wave=5)"
      "$C(alarm=1, hold=True, wave=4, regroup=2)")
for s in 6000 7000; do
    tune 9-A-wave-$s.txt --maps $A --games 15 --seed $s "$w/tune9-$s" "${wave[@]}"
done

# 10-11. the chosen setting, the three maps, withheld commands and none
tune 10-chosen.txt "$w/tune10" "$T"
tune 11-chosen-exact.txt --skip 0 --workers 1 "$w/tune11" "$T"
