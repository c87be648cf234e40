#!/bin/bash
# A design whose mirrors read a response table against the same design
# with the law written as formula forces, side by side:
# data/designs/grating-table.toml (tables/grating.csv, 181 angles, a cubic
# spline) against data/designs/grating.toml, alternating, best of RUNS
# passes each, and the ratio table/formulas.
#
#   benches/table_ratio.sh [SAILSTAB] [RUNS]
#
# Rows:
#   eig            100 `eig` processes in a row (start-up, the table's
#                  reading and the spline included)
#   table k        `table --over k --points 100000` (a linearisation per
#                  point)
#   simulate       one trajectory, x = θ = 0.05 off the equilibrium to
#                  t = 1000 (the process's own time, `--timing
#                  --timing-runs 10`)
# Every table is written to /dev/shm, one thread.
set -euo pipefail
sailstab=${1:-target/release/sailstab}
runs=${2:-5}
export RAYON_NUM_THREADS=1
table=data/designs/grating-table.toml
formulas=data/designs/grating.toml

# shellcheck source=benches/timing.sh
. "$(dirname "$0")/timing.sh"

row() {
    local name=$1
    shift
    local a b
    a=$(mktemp)
    b=$(mktemp)
    for _ in $(seq "$runs"); do
        if [ "$name" = eig ]; then
            seconds eig100 --design "$formulas" >>"$a"
            seconds eig100 --design "$table" >>"$b"
        else
            seconds "$sailstab" table --design "$formulas" "$@" --output /dev/shm/table_ratio.csv >>"$a"
            seconds "$sailstab" table --design "$table" "$@" --output /dev/shm/table_ratio.csv >>"$b"
        fi
    done
    local ta tb
    ta=$(best <"$a")
    tb=$(best <"$b")
    printf '%-10s formulas %8.3f s  table %8.3f s  ratio %6.2f\n' \
        "$name" "$ta" "$tb" "$(echo "$tb / $ta" | bc -l)"
    rm -f "$a" "$b"
}

# The milliseconds `simulate "$@" --timing` reports.
sim_ms() {
    "$sailstab" simulate "$@" --init x=0.05 --init theta=0.05 --t-end 1000 --timing \
        --timing-runs 10 --output /dev/shm/table_ratio.json 2>&1 |
        sed -n 's/.*simulate took \([0-9.]*\) ms.*/\1/p'
}

sim_row() {
    local a b c d
    a=$(sim_ms --design "$formulas")
    b=$(sim_ms --design "$table")
    c=$(sim_ms --design "$formulas")
    d=$(sim_ms --design "$table")
    a=$(printf '%s\n%s\n' "$a" "$c" | best)
    b=$(printf '%s\n%s\n' "$b" "$d" | best)
    printf '%-10s formulas %8.3f ms table %8.3f ms ratio %6.2f\n' \
        simulate "$a" "$b" "$(echo "$b / $a" | bc -l)"
}

echo "# $(date -u +%F) $(git rev-parse --short HEAD) best of $runs, one thread"
row eig
row "table k" --over k --from 0.004 --to 0.1 --points 100000
sim_row
rm -f /dev/shm/table_ratio.csv /dev/shm/table_ratio.json
